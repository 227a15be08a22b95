"""The manipulability ellipsoid of the tip's velocity: the image of the unit ball of joint speeds
‖q̇‖ ≤ 1 rad/s under the translational rows J_v of J (m/s per rad/s).

From J_v = U S Vᵀ: semi-axes σ_i along the columns of U. For a planar arm J_v has rank 2 at
most and the third axis (the plane's normal) has σ = 0: the ellipsoid is the in-plane ellipse.
U is made a rotation (det = +1, a column flipped when svd returns a reflection), so that it can
be drawn as an orientation.
"""
from __future__ import annotations

import numpy as np


def velocity_ellipsoid(J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(semi-axes (3,) m/s per rad/s, largest first; rotation (3, 3) whose columns are the axes)
    of the translational rows J[:3] of a world Jacobian J (6 × n)."""
    U, S, _ = np.linalg.svd(np.asarray(J, float)[:3], full_matrices=True)
    axes = np.zeros(3)
    axes[:S.size] = S[:3]
    if np.linalg.det(U) < 0:
        U = U.copy()
        U[:, 2] = -U[:, 2]
    return axes, U

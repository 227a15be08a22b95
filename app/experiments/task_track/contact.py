"""The impedance run against its wall: the contact force along the run, and where the tip comes
to rest.

At rest against the wall, with ĝ exact and no dry friction, the joint torques balance
Jᵀ F = −J_vᵀ F_wall, so the tip's spring pushes into the wall as hard as the wall pushes back:
K (x* − x) = K_e d dᵀ (x − p0) in the position rows (K = diag K_px, d the unit vector A → B, p0
on the wall's face), the linear equation (K + K_e d dᵀ) x = K x* + K_e d dᵀ p0. Along d with
an isotropic K it is two springs in series: F = K K_e/(K + K_e) · δ*, δ* how far x* stands
beyond the wall.
"""
from __future__ import annotations

import numpy as np

from app.physics.contact import Wall, WallDisturbance


def equilibrium(wall: Wall, Kp_x, x_ref: np.ndarray, plane: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """(the tip's rest point, the wall's force there, N) for the tip's spring K = diag(K_px) (its
    position rows: the plane's axes E for a planar arm, world x, y, z for the PUMA) pulling to x*."""
    P = np.eye(3) if plane is None else np.asarray(plane, float)
    K = np.diag(np.asarray(Kp_x, float)[:P.shape[0]])
    n = P @ wall.normal
    C = wall.stiffness * np.outer(n, n)
    x_ref = np.asarray(x_ref, float)
    y = np.linalg.solve(K + C, K @ (P @ x_ref) + C @ (P @ wall.point))
    x = x_ref + P.T @ (y - P @ x_ref)
    depth = float(wall.depth(x))
    if depth <= 0.0:          # x* is not behind the wall: the tip rests at x* and touches nothing
        return x_ref, 0.0
    return x, wall.stiffness * depth


def contact_force(robot, wall: Wall, Q: np.ndarray, Qd: np.ndarray) -> np.ndarray:
    """The wall's normal force (N, ≥ 0) at every step of a run."""
    X, Xd = WallDisturbance(robot, wall).tip(Q, Qd)
    return wall.forces(X, Xd)


def contact_metrics(t: np.ndarray, force: np.ndarray, predicted: float) -> dict:
    """contact_force: peak and final (N) and the equilibrium's prediction; first contact (s or
    None); contacts: how many times the tip touched the wall (1: it stayed on after touching)."""
    touching = force > 0.0
    starts = np.flatnonzero(np.diff(np.concatenate(([False], touching))).astype(bool) & touching)
    return {"contact_force": {"peak": float(force.max()) if force.size else 0.0,
                              "final": float(force[-1]) if force.size else 0.0, "predicted": float(predicted)},
            "first_contact": float(t[starts[0]]) if starts.size else None, "contacts": int(starts.size)}

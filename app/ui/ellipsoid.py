"""The velocity ellipsoid at the end effector, drawn as one icosphere whose scale, orientation and
position follow the arm (app.analysis.kinematics.velocity_ellipsoid): semi-axes K_S · σ_i along
the columns of U. Updating those three properties sends small messages, never geometry; each
assignment costs the server 30–80 µs, so a property is re-sent only when it changed visibly, and
each row of a run is computed once, when the replay first shows it (bench/replay.py measures a
frame).
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from app.analysis.kinematics import velocity_ellipsoid

K_S = 0.15           # s: a semi-axis of σ m/s per rad/s is drawn K_S·σ m long
FLAT = 0.004         # m: the least semi-axis drawn (the planar arm's ellipse, a singular direction)
RGB = (47, 158, 68)
OPACITY = 0.35
_MOVED = 5e-4        # m: scale or position re-sent when an entry changed by more …
_TURNED = 2e-3       # … the orientation (quaternion entries)


def pose_of(robot, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(scale (3,), wxyz (4,), position (3,)) of the ellipsoid at the joint values q."""
    axes, U = velocity_ellipsoid(robot.jacobian(q))
    wxyz = pin.Quaternion(U).coeffs()[[3, 0, 1, 2]]
    return np.maximum(K_S * axes, FLAT), wxyz, np.asarray(robot.ee_position(q), float)


class Ellipsoid:
    """The icosphere of one client's scene; changes(Q, i) is what posing it at row i of Q sends."""

    def __init__(self, scene, robot, name: str = "/armlab/ellipsoid"):
        self.robot = robot
        self.handle = scene.add_icosphere(name, radius=1.0, color=RGB, subdivisions=2, scale=(FLAT,) * 3,
                                          opacity=OPACITY, cast_shadow=False, receive_shadow=False)
        self._Q: np.ndarray | None = None
        self._rows: dict[int, tuple] = {}
        self.sent = {"scale": np.full(3, FLAT), "wxyz": np.array([1.0, 0, 0, 0]), "position": np.zeros(3)}

    def row(self, Q: np.ndarray, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The pose at row i of Q, computed once per row of a track."""
        if Q is not self._Q:
            self._Q, self._rows = Q, {}
        if i not in self._rows:
            self._rows[i] = pose_of(self.robot, Q[i])
        return self._rows[i]

    def changes(self, Q: np.ndarray, i: int) -> list[tuple[object, str, np.ndarray]]:
        """(handle, property, value) for each property that moved (taken as sent)."""
        if not np.all(np.isfinite(Q[i])):
            return []
        out = []
        for prop, value in zip(("scale", "wxyz", "position"), self.row(Q, i)):
            tol = _TURNED if prop == "wxyz" else _MOVED
            if prop == "wxyz" and value @ self.sent[prop] < 0:
                value = -value                       # the same rotation: no re-send for a sign
            if np.max(np.abs(value - self.sent[prop])) > tol:
                self.sent[prop] = value
                out.append((self.handle, prop, tuple(float(x) for x in value)))
        return out

    def remove(self) -> None:
        try:
            self.handle.remove()
        except Exception:  # the client may already be gone
            pass

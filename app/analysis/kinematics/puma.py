"""A PUMA-type 6R arm (the PUMA 560): standard DH geometry read from the pinocchio model, its
closed-form FK and the classic eight-solution IGM (Paul; Craig §4.7), in the DH convention of
robots/make_puma560.py:  T_{i−1,i} = Rz(q_i)·Tz(d_i)·Tx(a_i)·Rx(α_i),  α = (π/2, 0, −π/2, π/2,
−π/2, ·), a1 = 0, a4 = a5 = d5 = 0 (a spherical wrist), any tool frame after joint 6.

The wrist centre p (joints 4–6 meet there) in DH frame 0 is

    p = (c1 r + s1 d3,  s1 r − c1 d3,  d1 + a2 s2 + a3 s23 + d4 c23),  r = a2 c2 + a3 c23 − d4 s23,

so joints 2–3 are a planar 2R arm with links a2 and L3 = √(a3² + d4²) in the vertical plane that
lies d3 from axis 1 (its elbow angle q3 + β, β = atan2(d4, a3)), and joint 1 turns that plane.

Aspects, each a geometric fact of the pose:
- shoulder "right" ⇔ r > 0 (the wrist centre in front of the plane of axes 1 and 2: the PUMA
  at qz), "left" ⇔ r < 0 (it reaches back over its own axis, q1 turned by about π);
- "elbow up" ⇔ the elbow (axis 3) lies above the line from the shoulder (axis 2) to the wrist
  centre, "above" along axis 1; ⇔ sin(q3 + β) and r of opposite signs;
- "no flip" ⇔ q5 > 0, "flip" ⇔ q5 < 0 (the same wrist pose with q4 + π, −q5, q6 + π).
Singular measures: elbow |sin(q3 + β)| (0: arm stretched or folded), shoulder |r|/(a2 + L3)
(0: the wrist centre in the plane of axes 1 and 2 — with the shoulder offset d3 it is never on
axis 1 itself, but d3 from it), wrist |sin q5| (0: axes 4 and 6 aligned).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from app.analysis.kinematics.chain import ee_placement, revolute_axis, wrap
from app.analysis.kinematics.reasons import HOLE, OUTSIDE, KinematicsError

_ALPHA = (math.pi / 2, 0.0, -math.pi / 2, math.pi / 2, -math.pi / 2)
_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class PumaGeometry:
    base: np.ndarray     # 4 × 4: DH frame 0 (joint 1's placement) in the world
    d1: float            # shoulder height above DH frame 0
    a2: float            # upper arm
    d3: float            # shoulder offset along axis 2 (d2 + d3 of the table)
    a3: float            # elbow offset
    d4: float            # forearm
    tool: np.ndarray     # 4 × 4: the end-effector frame in joint 6's frame
    lower: np.ndarray
    upper: np.ndarray
    name: str = "PUMA-type 6R"
    kinds = ("elbow", "shoulder", "wrist")
    task = "all six rows of J (v, ω)"

    @classmethod
    def from_model(cls, model: pin.Model, ee_frame: str, lower, upper,
                   name: str = "PUMA-type 6R") -> PumaGeometry:
        if model.njoints != 7:
            raise KinematicsError(f"not a PUMA-type arm: {model.njoints - 1} joint(s), not 6")
        for j in range(1, 7):
            if not np.allclose(revolute_axis(model, j), (0, 0, 1)):
                raise KinematicsError(f"not a PUMA-type arm: joint {j} does not turn about its "
                                      f"z axis (DH)")
        rows = [_dh(model.jointPlacements[j], j) for j in range(2, 7)]  # (d, a, α)
        (d1, a1, _), (d2, a2, _), (d3, a3, _), (d4, a4, _), (d5, a5, _) = rows
        parent, tool = ee_placement(model, ee_frame)
        shaped = (all(abs(r[2] - al) < 1e-12 for r, al in zip(rows, _ALPHA))
                  and max(abs(a1), abs(a4), abs(a5), abs(d5)) < 1e-12 and parent == 6)
        if not shaped:
            raise KinematicsError("not a PUMA-type arm (α = 90°, 0, −90°, 90°, −90°, "
                                  "a1 = a4 = a5 = d5 = 0, ee_frame after joint 6)")
        return cls(model.jointPlacements[1].homogeneous.copy(), d1, a2, d2 + d3, a3, d4,
                   tool.homogeneous.copy(), np.asarray(lower, float).copy(),
                   np.asarray(upper, float).copy(), name)

    @property
    def beta(self) -> float:
        return math.atan2(self.d4, self.a3)

    @property
    def L3(self) -> float:
        return math.hypot(self.a3, self.d4)

    @property
    def shoulder(self) -> np.ndarray:
        """World point where axes 1 and 2 meet."""
        return (self.base @ np.array([0.0, 0.0, self.d1, 1.0]))[:3]

    def task_jacobian(self, J: np.ndarray) -> np.ndarray:
        return J

    def translational_jacobian(self, J: np.ndarray) -> np.ndarray:
        return J[:3]

    def task_twist(self, u: np.ndarray) -> np.ndarray:
        return np.asarray(u, float)

    def reach(self, q) -> float:
        """r: the wrist centre's signed distance from the plane of axes 1 and 2."""
        q2, q23 = q[1], q[1] + q[2]
        return self.a2 * math.cos(q2) + self.a3 * math.cos(q23) - self.d4 * math.sin(q23)

    def measures(self, q) -> dict[str, float]:
        return {"elbow": abs(math.sin(q[2] + self.beta)),
                "shoulder": abs(self.reach(q)) / (self.a2 + self.L3),
                "wrist": abs(math.sin(q[4]))}

    def links(self) -> list[np.ndarray]:
        """Tz(d)·Tx(a)·Rx(α) after each joint's Rz(q), the last one the tool."""
        d = (self.d1, 0.0, self.d3, self.d4, 0.0)
        a = (0.0, self.a2, self.a3, 0.0, 0.0)
        return [_link(d[i], a[i], _ALPHA[i]) for i in range(5)] + [self.tool]

    def fk(self, q) -> tuple[np.ndarray, np.ndarray]:
        """World (position, rotation) of the end-effector frame."""
        T = self.base.copy()
        for qi, L in zip(q, self.links()):
            T = T @ _rz(qi) @ L
        return T[:3, 3].copy(), T[:3, :3].copy()

    def wrist_frame(self, position, rotation) -> tuple[np.ndarray, np.ndarray]:
        """(wrist centre, rotation) of joint 6's frame in DH frame 0 for an end-effector pose."""
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = rotation, position
        W = np.linalg.inv(self.base) @ T @ np.linalg.inv(self.tool)
        return W[:3, 3], W[:3, :3]

    def solve(self, position, rotation) -> tuple[list[tuple[np.ndarray, str]], str | None]:
        """Every (q, aspect) whose end-effector frame is at (position, rotation), joint limits
        not checked (eight for a generic pose), or ([], the reason it is out of reach)."""
        (px, py, pz), R06 = self.wrist_frame(position, rotation)
        h2, y = px * px + py * py, pz - self.d1
        if h2 + y * y > (self.a2 + self.L3) ** 2 + self.d3**2 + _TOL:
            return [], OUTSIDE
        if h2 < self.d3**2 - _TOL:
            return [], HOLE          # the wrist centre within |d3| of axis 1
        rr = math.sqrt(max(h2 - self.d3**2, 0.0))
        if math.sqrt(rr * rr + y * y) < abs(self.a2 - self.L3) - _TOL:
            return [], HOLE          # nearer the shoulder than the folded arm reaches
        out = []
        for r, arm in ((rr, "right"), (-rr, "left"))[: 2 if rr > 0 else 1]:
            q1 = math.atan2(py, px) + math.atan2(self.d3, r)
            for q2, q3, elbow in self._elbows(r, y):
                R03 = self._arm_rotation(q1, q2, q3)
                for q456, wrist in _wrist(R03.T @ R06):
                    out.append((np.array([wrap(q1), wrap(q2), wrap(q3), *q456]),
                                f"{arm}, {elbow}, {wrist}"))
        return out, None

    def _elbows(self, r: float, y: float) -> list[tuple[float, float, str]]:
        a2, L3 = self.a2, self.L3
        c = min(max((r * r + y * y - a2 * a2 - L3 * L3) / (2 * a2 * L3), -1.0), 1.0)
        s = math.sqrt(1.0 - c * c)
        if s == 0.0:
            signs = [(0.0, "elbow stretched" if c > 0 else "elbow folded")]
        else:
            up = -s if r >= 0 else s          # elbow above the shoulder–wrist line
            signs = [(up, "elbow up"), (-up, "elbow down")]
        return [(math.atan2(y, r) - math.atan2(L3 * sn, a2 + L3 * c),
                 math.atan2(sn, c) - self.beta, label) for sn, label in signs]

    def _arm_rotation(self, q1: float, q2: float, q3: float) -> np.ndarray:
        T = np.eye(4)
        for qi, L in zip((q1, q2, q3), self.links()[:3]):
            T = T @ _rz(qi) @ L
        return T[:3, :3]


def _wrist(M: np.ndarray) -> list[tuple[tuple[float, float, float], str]]:
    """(q4, q5, q6) with Rz(q4)·Ry(−q5)·Rz(q6) = M (what Rx(π/2) Rz(q5) Rx(−π/2) makes of the
    DH wrist), both flips; at q5 = 0 only q4 + q6 is fixed and q4 = 0 is chosen."""
    s5 = math.hypot(M[0, 2], M[1, 2])
    q4 = math.atan2(-M[1, 2], -M[0, 2]) if s5 > 1e-12 else 0.0
    q5 = math.atan2(s5, M[2, 2])
    N = (_rz(q4)[:3, :3] @ _ry(-q5)).T @ M
    q6 = math.atan2(N[1, 0], N[0, 0])
    return [((wrap(q4), q5, wrap(q6)), "no flip"),
            ((wrap(q4 + math.pi), -q5, wrap(q6 + math.pi)), "flip")]


def _dh(M: pin.SE3, j: int) -> tuple[float, float, float]:
    """(d, a, α) of a placement Tz(d)·Tx(a)·Rx(α); KinematicsError if it is not one."""
    x, y, z = M.translation
    R = M.rotation
    alpha = math.atan2(R[2, 1], R[1, 1])
    if abs(y) > 1e-12 or not np.allclose(R, _link(0.0, 0.0, alpha)[:3, :3], atol=1e-12):
        raise KinematicsError(f"not a PUMA-type arm: joint {j}'s placement is not a DH "
                              f"Tz(d)·Tx(a)·Rx(α)")
    return float(z), float(x), alpha


def _link(d: float, a: float, alpha: float) -> np.ndarray:
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1, 0, 0, a], [0, c, -s, 0], [0, s, c, d], [0, 0, 0, 1.0]])


def _rz(q: float) -> np.ndarray:
    c, s = math.cos(q), math.sin(q)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _ry(q: float) -> np.ndarray:
    c, s = math.cos(q), math.sin(q)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

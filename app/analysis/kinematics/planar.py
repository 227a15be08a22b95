"""The planar 2R arm: its geometry read from the pinocchio model, its closed-form FK and IGM.

Both joint axes are parallel (`axis`, through `base`); at q = 0 both links lie along `e1`, and
e2 = axis × e1 completes the plane's axes, so that q1 and q2 turn counter-clockwise about `axis`
(for planar2r: axis = +x, e1 = +y, e2 = +z, q1 the angle of link 1 above the horizontal):

    x = base + (l1 c1 + l2 c12) e1 + (l1 s1 + l2 s12) e2.

Aspects: "elbow up" ⇔ q2 < 0, i.e. the elbow lies on the counter-clockwise side of the line from
the shoulder to the tip (above it when the arm reaches towards +e1); "elbow down" ⇔ q2 > 0. On
the boundary between them (q2 = 0 or ±π) the one solution is "stretched" or "folded".

A model of the arm that differs from the robot (the wrong link length of course II.2.1) is
`geometry.perturbed(l1_error=…)`: every function here takes the geometry, not the robot.
"""
from __future__ import annotations

import functools

import math
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from app.analysis.kinematics.chain import ee_placement, revolute_axis, wrap
from app.analysis.kinematics.reasons import HOLE, OFF_PLANE, OUTSIDE, KinematicsError

_TOL = 1e-9   # m: how far off the plane, or off a boundary, still counts as on it


@dataclass(frozen=True, eq=False)
class Planar2RGeometry:
    l1: float
    l2: float
    base: np.ndarray     # a point of the shoulder axis (world, m)
    axis: np.ndarray     # both joint axes (world, unit)
    e1: np.ndarray       # the links' direction at q = 0 (world, unit, ⊥ axis)
    lower: np.ndarray    # joint limits (rad)
    upper: np.ndarray
    name: str = "planar 2R"
    kinds = ("stretched", "folded")

    @classmethod
    def from_model(cls, model: pin.Model, ee_frame: str, lower, upper,
                   name: str = "planar 2R") -> Planar2RGeometry:
        """Read l1, l2 and the plane from the joint placements; refuse another structure."""
        if model.njoints != 3:
            raise KinematicsError(f"not a planar 2R arm: {model.njoints - 1} joint(s), not 2")
        a1, a2 = revolute_axis(model, 1), revolute_axis(model, 2)
        shoulder, elbow = model.jointPlacements[1], model.jointPlacements[2]
        parent, tip = ee_placement(model, ee_frame)
        if parent != 2:
            raise KinematicsError(f"not a planar 2R arm: ee_frame '{ee_frame}' is not carried "
                                  f"by joint 2")
        t1 = elbow.translation                      # joint 1 frame: elbow at q = 0
        t2 = elbow.rotation @ tip.translation       # joint 1 frame: elbow → tip at q = 0
        l1, l2 = float(np.linalg.norm(t1)), float(np.linalg.norm(t2))
        e1 = t1 / l1 if l1 > 0 else np.zeros(3)
        planar = (np.allclose(elbow.rotation @ a2, a1, atol=1e-12) and l1 > 0 and l2 > 0
                  and abs(e1 @ a1) < 1e-12 and np.allclose(t2, l2 * e1, atol=1e-12))
        if not planar:
            raise KinematicsError("not a planar 2R arm with both links along one line at q = 0 "
                                  "(parallel axes, the tip on the links' line)")
        R = shoulder.rotation
        return cls(l1, l2, shoulder.translation.copy(), R @ a1, R @ e1,
                   np.asarray(lower, float).copy(), np.asarray(upper, float).copy(), name)

    def perturbed(self, l1_error: float = 0.0, l2_error: float = 0.0) -> Planar2RGeometry:
        """The same arm believed to have l1 + l1_error, l2 + l2_error (a model's mistake)."""
        return replace(self, l1=self.l1 + l1_error, l2=self.l2 + l2_error)

    @property
    def shoulder(self) -> np.ndarray:
        return self.base

    @functools.cached_property
    def e2(self) -> np.ndarray:
        return np.cross(self.axis, self.e1)

    @functools.cached_property
    def E(self) -> np.ndarray:
        """[e1ᵀ; e2ᵀ]: world vectors → their in-plane coordinates."""
        return np.vstack([self.e1, self.e2])

    # the rows of J the arm can move: the in-plane translation (for planar2r ẏ, ż)
    task = "in-plane translation (the rows e1·v, e2·v of J; planar2r: y, z)"

    def task_jacobian(self, J: np.ndarray) -> np.ndarray:
        """The 2 × 2 in-plane translational rows [e1ᵀ; e2ᵀ] J_v of the 6 × 2 J."""
        return self.E @ J[:3]

    translational_jacobian = task_jacobian

    def task_twist(self, u: np.ndarray) -> np.ndarray:
        """A direction of the task rows as a world twist [v; ω]."""
        return np.concatenate([u[0] * self.e1 + u[1] * self.e2, np.zeros(3)])

    def measures(self, q) -> dict[str, float]:
        """How far (rad) q2 is from each singular value: 0 (stretched) and ±π (folded)."""
        w = abs(wrap(float(q[1])))
        return {"stretched": w, "folded": math.pi - w}

    def plane_coordinates(self, point) -> tuple[float, float, float]:
        """(u, v, off): the point's coordinates along e1, e2 from the shoulder, and along axis."""
        d = np.asarray(point, float) - self.base
        return float(d @ self.e1), float(d @ self.e2), float(d @ self.axis)

    def fk(self, q) -> np.ndarray:
        """World position of the tip."""
        q1, q2 = float(q[0]), float(q[1])
        u = self.l1 * math.cos(q1) + self.l2 * math.cos(q1 + q2)
        v = self.l1 * math.sin(q1) + self.l2 * math.sin(q1 + q2)
        return self.base + u * self.e1 + v * self.e2

    def radii(self) -> tuple[float, float]:
        """(inner, outer) radius of the reachable annulus under joint 2's limits: the tip's
        distance from the shoulder, √(l1² + l2² + 2 l1 l2 cos q2), over q2 in its range (the
        inner one is |l1 − l2| only if q2 = ±π is allowed)."""
        lo, hi = float(self.lower[1]), float(self.upper[1])
        cos_max = 1.0 if _reaches(lo, hi, 0.0) else max(math.cos(lo), math.cos(hi))
        cos_min = -1.0 if _reaches(lo, hi, math.pi) else min(math.cos(lo), math.cos(hi))
        return self.radius(cos_min), self.radius(cos_max)

    def radius(self, cos_q2: float) -> float:
        return math.sqrt(max(self.l1**2 + self.l2**2 + 2 * self.l1 * self.l2 * cos_q2, 0.0))

    def solve(self, point) -> tuple[list[tuple[np.ndarray, str]], str | None]:
        """Every (q, aspect) whose tip is at `point` (joint limits not checked), and the reason
        the arm cannot reach it (None when it can, or only a joint limit stands in the way;
        "inside the hole" may come with solutions: they are beyond joint 2's limit)."""
        u, v, off = self.plane_coordinates(point)
        if abs(off) > _TOL:
            return [], OFF_PLANE
        r = math.hypot(u, v)
        inner, outer = self.radii()
        if r > self.l1 + self.l2 + _TOL:
            return [], OUTSIDE
        if r < abs(self.l1 - self.l2) - _TOL:
            return [], HOLE
        c2 = min(max((r * r - self.l1**2 - self.l2**2) / (2 * self.l1 * self.l2), -1.0), 1.0)
        s = math.sqrt(1.0 - c2 * c2)
        if s == 0.0:
            branches = [(0.0, "stretched" if c2 > 0 else "folded")]
        else:
            branches = [(-s, "elbow up"), (s, "elbow down")]
        out = []
        for s2, aspect in branches:
            q2 = math.atan2(s2, c2)
            q1 = math.atan2(v, u) - math.atan2(self.l2 * s2, self.l1 + self.l2 * c2)
            out.append((np.array([q1, q2]), aspect))
        reason = OUTSIDE if r > outer + _TOL else HOLE if r < inner - _TOL else None
        return out, reason


def _reaches(lo: float, hi: float, angle: float) -> bool:
    """Whether [lo, hi] holds angle + 2πk for some integer k."""
    k = math.ceil((lo - angle) / (2 * math.pi) - 1e-12)
    return angle + 2 * math.pi * k <= hi + 1e-12

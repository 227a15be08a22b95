"""The inverse geometric model: every solution for a target, its aspect, its limits, its check.

Each solution is checked by the geometry's own FK (a miss above MISS = 1e-9, in m for the
position and rad for the rotation, is flagged, never hidden). Joint angles are taken modulo 2π:
the value given is the one within the joint's limits (the nearest to 0 if several are, as for
the PUMA's ±266° wrist joints), or the value in (−π, π] flagged "beyond a joint limit".
The result's reason is None when some solution is usable, else one of reasons.REASONS.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.analysis.kinematics.planar import Planar2RGeometry
from app.analysis.kinematics.reasons import LIMIT, KinematicsError, past_limit
from app.analysis.kinematics.structure import Geometry, geometry_of

MISS = 1e-9


@dataclass(frozen=True, eq=False)
class Solution:
    q: np.ndarray
    aspect: str
    within_limits: bool
    miss: float            # FK(q) against the target: m (position) or rad (rotation), the larger
    reason: str | None     # why it is not usable: beyond a joint limit (which), or an FK miss

    @property
    def usable(self) -> bool:
        return self.reason is None


@dataclass(frozen=True, eq=False)
class IKResult:
    solutions: tuple[Solution, ...]
    reason: str | None     # None when reachable, else one of reasons.REASONS

    @property
    def reachable(self) -> bool:
        return self.reason is None

    def usable(self) -> tuple[Solution, ...]:
        return tuple(s for s in self.solutions if s.usable)


def inverse(geom: Geometry, position, rotation=None) -> IKResult:
    """All solutions for the end effector at `position` (world, m) — and `rotation` (3 × 3,
    world) for the PUMA; a planar arm's target is a point of its plane (rotation ignored)."""
    position = np.asarray(position, float)
    if isinstance(geom, Planar2RGeometry):
        raw, reason = geom.solve(position)
    else:
        if rotation is None:
            raise KinematicsError(f"{geom.name}: the target needs a rotation as well")
        rotation = np.asarray(rotation, float)
        raw, reason = geom.solve(position, rotation)
    solutions = tuple(_checked(geom, q, aspect, position, rotation) for q, aspect in raw)
    if reason is None and not any(s.usable for s in solutions):
        reason = LIMIT
    return IKResult(solutions, reason)


def inverse_of(robot, q) -> IKResult:
    """Every solution for the pose that q reaches (q itself among them, modulo 2π)."""
    x, R = robot.ee_pose(q)
    return inverse(geometry_of(robot), x, R)


def own_aspect(robot, q) -> str:
    """The aspect label of the joint values q: that of the solution for q's own pose nearest to q
    (angles compared modulo 2π); a boundary pose gets its boundary's label (e.g. "stretched")."""
    q = np.asarray(q, float)
    sols = inverse_of(robot, q).solutions
    return min(sols, key=lambda s: np.max(np.abs(np.remainder(s.q - q + np.pi, 2 * np.pi) - np.pi))).aspect \
        if sols else ""


def _checked(geom, q, aspect, position, rotation) -> Solution:
    q, beyond = _within_limits(q, geom.lower, geom.upper)
    if isinstance(geom, Planar2RGeometry):
        miss = float(np.linalg.norm(geom.fk(q) - position))
    else:
        x, R = geom.fk(q)
        miss = max(float(np.linalg.norm(x - position)),
                   float(np.linalg.norm(R - rotation)) / math.sqrt(2))  # ≈ the angle, rad
    reason = None
    if miss > MISS:
        reason = f"FK misses the target by {miss:.3g}"
    elif beyond:
        reason = f"{LIMIT}: " + ", ".join(beyond)
    return Solution(q, aspect, not beyond, miss, reason)


def _within_limits(q, lower, upper) -> tuple[np.ndarray, list[str]]:
    out, beyond = np.array(q, dtype=float), []
    for j, value in enumerate(out):
        k_lo = math.ceil((lower[j] - 1e-9 - value) / (2 * math.pi))
        k_hi = math.floor((upper[j] + 1e-9 - value) / (2 * math.pi))
        if k_lo <= k_hi:
            out[j] = value + 2 * math.pi * min(range(k_lo, k_hi + 1), key=abs)
        else:
            beyond.append(past_limit(j, value, lower[j], upper[j]))
    return out, beyond

"""The reachable workspace: the planar 2R annulus in closed form, the PUMA's by sampling.

The planar arm reaches the annulus inner ≤ |x − shoulder| ≤ outer of its plane, the radii taken
over joint 2's limits (planar2r: inner 0.1847 m with the ±160° limit, not |l1 − l2| = 0.1 m;
outer l1 + l2 = 0.9 m), every angle around it if joint 1 turns fully. `reachable` answers for
any target, with the inverse geometric model's reason. The PUMA's reachable positions are
described by a cloud of end-effector positions at joint values drawn uniformly in the limits
(deterministic seed) and its spread around the shoulder.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.analysis.kinematics.inverse import inverse
from app.analysis.kinematics.planar import Planar2RGeometry
from app.analysis.kinematics.structure import Geometry, geometry_of


@dataclass(frozen=True)
class Annulus:
    inner: float           # m, under joint 2's limits
    outer: float
    inner_free: float      # |l1 − l2|: the inner radius without joint limits


@dataclass(frozen=True, eq=False)
class SampledWorkspace:
    points: np.ndarray     # (n, 3) end-effector positions, world
    r_min: float           # their distances from the shoulder point
    r_max: float
    z_min: float
    z_max: float


def annulus(geom: Planar2RGeometry) -> Annulus:
    inner, outer = geom.radii()
    return Annulus(inner, outer, abs(geom.l1 - geom.l2))


def reachable(geom: Geometry, position, rotation=None) -> tuple[bool, str | None]:
    """(True, None), or (False, why not: one of reasons.REASONS)."""
    reason = inverse(geom, position, rotation).reason
    return reason is None, reason


def sample_workspace(robot, n: int = 4000, seed: int = 0) -> SampledWorkspace:
    """n end-effector positions at uniform random joint values within the limits, and their
    distances from the shoulder (where axes 1 and 2 meet)."""
    shoulder = geometry_of(robot).shoulder
    rng = np.random.default_rng(seed)
    Q = robot.q_lower + (robot.q_upper - robot.q_lower) * rng.random((n, robot.nq))
    P = np.array([robot.ee_position(q) for q in Q])
    r = np.linalg.norm(P - shoulder, axis=1)
    return SampledWorkspace(P, float(r.min()), float(r.max()), float(P[:, 2].min()),
                            float(P[:, 2].max()))

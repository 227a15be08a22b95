"""Singular poses by kind: where J loses rank, why, and the direction the end effector loses.

Each kind has its own geometric measure (the geometry's `measures`, 0 on that singularity):
planar 2R "stretched" (q2 = 0) and "folded" (q2 = ±π; the planar2r's ±160° limit keeps it
away: the most folded allowed pose is not singular); PUMA "elbow" (arm stretched or folded,
|sin(q3 + β)|), "shoulder" (wrist centre in the plane of axes 1 and 2, |r|/reach) and "wrist"
(q5 = 0, |sin q5|). σ_min of the task rows decides *whether* the pose is singular (below the
threshold); the kind is the one whose measure is smallest, the first in the geometry's order
(elbow, shoulder, wrist: the arm's kinds, which lose a translation, before the wrist's) on a tie,
such as a pose both stretched and with q5 = 0. qr is exactly a wrist singularity and near the
other two: all three measures are returned.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.analysis.kinematics.forward import jacobian
from app.analysis.kinematics.structure import geometry_of

THRESHOLD = 1e-2   # σ_min (m/rad for the planar arm; mixed m/rad, rad/rad for the PUMA)
TIE = 1e-9         # measures this close to the least count as equal (the first kind wins)


@dataclass(frozen=True, eq=False)
class Singularity:
    kind: str
    sigma_min: float
    direction: np.ndarray        # unit twist [v; ω] (world axes) the end effector cannot follow
    measures: dict[str, float]   # every kind's measure at this pose


def singularity(robot, q, threshold: float = THRESHOLD) -> Singularity | None:
    """None when σ_min ≥ threshold, else the kind, σ_min and the lost direction: the left
    singular vector of σ_min, signed so that its largest component is positive."""
    geom = geometry_of(robot)
    U, S, _ = np.linalg.svd(geom.task_jacobian(jacobian(robot, q)))
    if S[-1] >= threshold:
        return None
    direction = geom.task_twist(U[:, len(S) - 1])
    if direction[np.argmax(np.abs(direction))] < 0:
        direction = -direction
    measures = geom.measures(q)
    least = min(measures.values())
    kind = next(k for k in geom.kinds if measures[k] <= least + TIE)
    return Singularity(kind, float(S[-1]), direction, measures)


def singular_pose(robot, kind: str, q=None) -> tuple[np.ndarray, str]:
    """q (default: home) moved onto the singularity `kind` by one joint, within the limits
    where possible, and a note saying what was done (or why the kind cannot be reached)."""
    geom = geometry_of(robot)
    q = np.array(robot.q_home() if q is None else q, dtype=float)
    j, options = _condition(geom, kind, q)
    lo, hi = robot.q_lower[j], robot.q_upper[j]
    for value in options:
        if lo - 1e-12 <= value <= hi + 1e-12:
            q[j] = value
            return q, f"q{j + 1} = {value:.6g} rad"
    q[j] = min(max(options[0], lo), hi)
    return q, (f"q{j + 1} = {options[0]:.6g} rad is beyond the limits [{lo:.6g}, {hi:.6g}]: "
               f"the closest allowed is q{j + 1} = {q[j]:.6g} rad, not singular")


def _condition(geom, kind: str, q: np.ndarray) -> tuple[int, list[float]]:
    """The joint that reaches `kind` from q and the values that do."""
    if kind not in geom.kinds:
        raise ValueError(f"{geom.name}: no singularity '{kind}' (known: {', '.join(geom.kinds)})")
    if kind == "stretched":
        return 1, [0.0]
    if kind == "folded":
        return 1, [math.pi, -math.pi]
    if kind == "elbow":
        return 2, [-geom.beta, math.pi - geom.beta]
    if kind == "wrist":
        return 4, [0.0]
    # shoulder: r = A c2 − B s2 = 0 at fixed q3
    A = geom.a2 + geom.a3 * math.cos(q[2]) - geom.d4 * math.sin(q[2])
    B = geom.a3 * math.sin(q[2]) + geom.d4 * math.cos(q[2])
    q2 = math.atan2(A, B)
    return 1, [q2, q2 - math.copysign(math.pi, q2)]

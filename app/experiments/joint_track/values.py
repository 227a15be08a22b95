"""The values of a joint-track request checked one by one: a value per joint, a pose (by name or
joint values) within the joint limits, the default target pose."""
from __future__ import annotations

import numpy as np

from app.experiments.joint_track.spec import PARAMS
from app.params import ParamError
from app.physics.robot import Robot

DEFAULT_TARGET = {"puma560": "qs"}   # else: the first named pose that differs from home


def per_joint(name: str, value, n: int) -> tuple[float, ...]:
    """One value for every joint, or exactly n of them; each checked against PARAMS[name]."""
    vals = (value,) if np.isscalar(value) else tuple(value)
    if len(vals) not in (1, n):
        raise ParamError(f"{name} needs 1 value or {n} (one per joint), got {len(vals)}")
    return tuple(PARAMS[name].check(float(v)) for v in vals) * (n if len(vals) == 1 else 1)


def pose(robot: Robot, value, what: str) -> tuple[float, ...]:
    """A named pose of the robot file, or joint values (rad), checked against the joint limits."""
    if isinstance(value, str):
        if value not in robot.poses:
            raise ParamError(f"unknown pose {value!r} for {what}; allowed: {', '.join(robot.poses)} "
                             f"or {robot.nq} comma-separated joint values in rad")
        q = robot.poses[value]
    else:
        q = np.asarray(value, float).ravel()
        if q.size != robot.nq:
            raise ParamError(f"{what} has {q.size} joint values; {robot.name} needs {robot.nq}")
    check_limits(robot, q, what)
    return tuple(float(x) for x in q)


def check_limits(robot: Robot, q, what: str) -> None:
    tol = 1e-6   # the files write π to a few digits
    for k, x in enumerate(q):
        lo, hi = robot.q_lower[k], robot.q_upper[k]
        if not (np.isfinite(x) and lo - tol <= x <= hi + tol):
            raise ParamError(f"{what}: joint {k + 1} = {x:g} rad is beyond its limits; allowed {lo:g} … {hi:g} rad")


def default_target(robot: Robot) -> str:
    if robot.name in DEFAULT_TARGET and DEFAULT_TARGET[robot.name] in robot.poses:
        return DEFAULT_TARGET[robot.name]
    home = robot.q_home()
    return next(n for n, q in robot.poses.items() if np.max(np.abs(q - home)) > 1e-9)

"""arm-pose behind the experiment protocol (app.experiments.base): analyse, the still "simulation",
from_lesson, values_of, the quantities.

analyse() checks q against the joint limits and computes, at q: the end effector's position and
rotation, J, its singular values, the manipulability √det(J Jᵀ), the singularity (its kind,
σ_min and the direction the tip cannot move in, or None), the aspect q is in; and for B: the IGM's
solutions (each checked by forward kinematics) or the reason B is out of reach. The PUMA's B is
a position held at the rotation the end effector has at q.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from app.analysis.kinematics import (HOLE, IKResult, Planar2RGeometry, Singularity, ee_pose, geometry_of, inverse,
                                     jacobian, manipulability, own_aspect, singular_values, singularity)
from app.experiments.arm_pose.spec import JOINTS, PARAMS, ArmPose
from app.experiments.base import Quantity
from app.experiments.task_track.design import point     # A, B: a pose name or a point, as task-track reads them
from app.params import ParamError
from app.physics.robot import load_robot


@dataclass(frozen=True, eq=False)
class Analysis:
    exp: ArmPose                     # resolved: q, target as x, y, z
    q: np.ndarray
    x: np.ndarray                    # the end effector's position, m (world)
    R: np.ndarray                    # its rotation
    J: np.ndarray                    # 6 × n, linear rows first, at the end effector, world axes
    sigma: np.ndarray                # singular values of J's task rows, largest first
    manipulability: float
    singular: Singularity | None     # below exp.threshold
    aspect: str                      # of q (the label of its own IGM solution)
    B: np.ndarray
    R_B: np.ndarray | None           # the rotation B holds (PUMA; None for the planar arm)
    ik: IKResult                     # every IGM solution for B (or why B is unreachable)
    shoulder: np.ndarray

    @property
    def sigma_min(self) -> float:
        return float(self.sigma[-1])


@dataclass(frozen=True, eq=False)
class Simulation:
    """Nothing moves: the pose as a one-sample run, for the page's protocol."""

    t: np.ndarray
    q: np.ndarray
    metrics: dict


def resolve(exp: ArmPose) -> ArmPose:
    robot = exp.robot
    q = robot.q_home() if exp.q is None else np.asarray(exp.q, float)
    if q.shape != (robot.nq,) or not np.all(np.isfinite(q)):
        raise ParamError(f"{robot.name} has {robot.nq} joints: q needs {robot.nq} finite values, got {exp.q!r}")
    for k, v in enumerate(q):
        if not robot.q_lower[k] - 1e-9 <= v <= robot.q_upper[k] + 1e-9:
            raise ParamError(f"q{k + 1} = {v:g} rad is beyond joint {k + 1}'s limits "
                             f"{robot.q_lower[k]:g} … {robot.q_upper[k]:g} rad")
    B = robot.ee_position(q) if exp.target is None else point(robot, exp.target, "the target B")[0].copy()
    for k, name in ((0, "target_x"), (1, "target_y"), (2, "target_z")):
        if getattr(exp, name) is not None:
            B[k] = PARAMS[name].check(float(getattr(exp, name)))
    PARAMS["threshold"].check(float(exp.threshold))
    rq = exp.target_rotation_q
    if rq is not None and len(rq) != robot.nq:
        raise ParamError(f"target_rotation_q needs {robot.nq} joint values, got {rq!r}")
    return replace(exp, q=tuple(q.tolist()), target=tuple(B.tolist()), target_x=float(B[0]), target_y=float(B[1]),
                   target_z=float(B[2]))


def analyse(exp: ArmPose) -> Analysis:
    exp = resolve(exp)
    robot, q = exp.robot, np.asarray(exp.q, float)
    x, R = ee_pose(robot, q)
    geom = geometry_of(robot)
    aspect = own_aspect(robot, q)
    B = np.asarray(exp.target, float)
    R_B = None
    if not isinstance(geom, Planar2RGeometry):
        R_B = R if exp.target_rotation_q is None else ee_pose(robot, np.asarray(exp.target_rotation_q, float))[1]
    ik = inverse(geom, B, R_B)
    return Analysis(exp, q, x, R, jacobian(robot, q), singular_values(robot, q), manipulability(robot, q),
                    singularity(robot, q, exp.threshold), aspect, B, R_B, ik, np.asarray(geom.shoulder, float))


def run_job(exp: ArmPose, extra=None) -> tuple:
    """No simulation: the page's protocol gets an empty result."""
    return ()


def simulation(a: Analysis, *raw) -> Simulation:
    return Simulation(np.zeros(1), a.q[None, :], {"stable": True})     # held still: nothing diverges


def from_lesson(lesson, values: dict[str, float]) -> ArmPose:
    """The lesson's request at these slider values (SI): scenario.fixed, then the values; the
    sliders q1 … qn set the joints (the others stay at scenario.start_pose's, else home), the
    scenario's target_pose is B (moved by target_y, target_z)."""
    sc, robot = lesson.scenario, load_robot(lesson.robot)
    given = {**dict(getattr(sc, "fixed", ()) or ()), **values}
    start = getattr(sc, "start_pose", None)
    q = (robot.poses[start].copy() if isinstance(start, str) else
         np.asarray(start, float) if start is not None else robot.q_home())
    kw = {}
    for name, value in given.items():
        if name not in PARAMS:
            raise ParamError(f"unknown parameter {name!r}; allowed: {', '.join(PARAMS)}")
        value = PARAMS[name].check(float(value))
        if name in JOINTS:
            k = int(name[1:]) - 1
            if k >= robot.nq:
                raise ParamError(f"{name}: {robot.name} has {robot.nq} joints")
            q[k] = value
        else:
            kw[name] = value
    if start is not None and robot.nq == 6:      # the PUMA's B holds the tip's rotation at the start
        kw["target_rotation_q"] = tuple(float(v) for v in (robot.poses[start] if isinstance(start, str) else start))
    return ArmPose(robot=robot, q=tuple(q.tolist()), target=getattr(sc, "target_pose", None), **kw)


def values_of(a: Analysis) -> dict[str, float]:
    out = {f"q{k + 1}": float(v) for k, v in enumerate(a.q)}
    out.update(target_x=float(a.B[0]), target_y=float(a.B[1]), target_z=float(a.B[2]),
               threshold=float(a.exp.threshold))
    return out


def warning_q2(robot, threshold: float) -> float | None:
    """The planar arm's |q2| at which σ_min of J rises through `threshold` leaving the stretched
    arm (below it the warning shows, whatever q1): bisection on 0 … π/2, where σ_min grows with
    |q2|. None for another arm, or if σ_min stays below the threshold up to π/2."""
    if not isinstance(geometry_of(robot), Planar2RGeometry):
        return None
    low = lambda v: singular_values(robot, np.array([0.0, v]))[-1] < threshold   # noqa: E731
    lo, hi = 0.0, np.pi / 2
    if low(hi):
        return None
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if low(mid) else (lo, mid)
    return 0.5 * (lo + hi)


def rotation_angle(R: np.ndarray) -> float:
    """The angle of a rotation matrix, rad (0 … π)."""
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


def _usable(a: Analysis) -> tuple:
    return a.ik.usable() if a.ik.reason is None else ()


QUANTITIES: dict[str, Quantity] = {q.name: q for q in (
    Quantity("sigma_min", "σ_min of J (task rows)", "m/rad", "linear", lambda a, s: a.sigma_min),
    Quantity("sigma_max", "σ_max of J (task rows)", "m/rad", "linear", lambda a, s: float(a.sigma[0])),
    Quantity("manipulability", "manipulability √det(J Jᵀ)", "", "linear", lambda a, s: a.manipulability),
    Quantity("singular", "the pose is singular (1) or not (0)", "", "linear",
             lambda a, s: float(a.singular is not None)),
    Quantity("tip_reach", "the tip's distance from the shoulder", "m", "linear",
             lambda a, s: float(np.linalg.norm(a.x - a.shoulder))),
    Quantity("tip_to_target", "the tip's distance from B", "m", "linear", lambda a, s: float(np.linalg.norm(a.x - a.B))),
    *(Quantity(f"singular_{kind}", f"the pose is near the {kind} singularity (1) or not (0)", "", "linear",
               lambda a, s, kind=kind: float(a.singular is not None and a.singular.kind == kind))
      for kind in ("stretched", "elbow", "shoulder", "wrist")),
    Quantity("wrist_flipped", "the wrist is flipped (1) or not (0) (PUMA)", "", "linear",
             lambda a, s: float("flip" in a.aspect.split(", "))),
    Quantity("tip_rotation_error", "the angle from B's rotation to the tip's (PUMA)", "rad", "linear",
             lambda a, s: None if a.R_B is None else rotation_angle(a.R_B.T @ a.R), undefined="the planar arm's tip has none"),
    Quantity("elbow_down", "the arm is elbow down (1) or not (0)", "", "linear",
             lambda a, s: float("elbow down" in a.aspect.split(", "))),
    Quantity("target_solutions", "IGM solutions for B within the joint limits", "", "linear",
             lambda a, s: float(len(_usable(a)))),
    Quantity("target_in_hole", "B is inside the hole of the workspace (1) or not (0)", "", "linear",
             lambda a, s: float(a.ik.reason == HOLE)),
    Quantity("warning_q2", "|q2| below which σ_min is under the threshold (planar arm)", "rad", "linear",
             lambda a, s: warning_q2(a.exp.robot, a.exp.threshold), undefined="the planar arm's only"),
    Quantity("target_reach", "B's distance from the shoulder", "m", "linear",
             lambda a, s: float(np.linalg.norm(a.B - a.shoulder))),
)}

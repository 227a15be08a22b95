"""Resolving a task-track request: the points, the orientation, the aspect, the path, the joint
reference (plan.py) and the joint loops (joint-track's).

Conventions:
- A, B: a pose name of the robot file (its end-effector position) or a point x, y, z in m in the
  world (base) frame; for the planar arm also two values, the point's coordinates along the
  plane's axes (planar2r: world y, z), as `armlab kinematics --x` takes them.
- Orientation (PUMA, held along the whole motion): `orientation` — a pose name (its end-effector
  rotation) or roll, pitch, yaw (rad, R = Rz(yaw)·Ry(pitch)·Rx(roll)); by default the start's:
  the rotation of --from's pose when --from names one, else the home pose's. The planar arm's
  tip has no orientation to hold.
- Aspect: `aspect` names one (planar "elbow up" / "elbow down"; PUMA "right|left, elbow up|down,
  no flip|flip"); by default the aspect of --from's pose when it names one, else the home pose's
  (a boundary pose, e.g. stretched, takes the first aspect it borders). A named --from or --to
  in another aspect than the chosen one is refused: BEGIN and END in different aspects.
- The arm starts at rest under its loops at q*(0) (the controller's IGM of A); the joint loops
  are joint-track's (`joint_law`, `mode`, its default gains), their dynamic model the robot
  file's; l1_error is in the controller's geometric model only (model.py).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from app.analysis.kinematics import Planar2RGeometry, geometry_of, own_aspect
from app.experiments.joint_track.design import JointLoop
from app.experiments.joint_track.design import resolve as resolve_joints
from app.experiments.joint_track.spec import JointTrack
from app.experiments.task_track.feedback import resolve_feedback, wall_of
from app.experiments.task_track.model import controller_robot
from app.experiments.task_track.path import CartesianPath
from app.experiments.task_track.plan import ASPECT, Plan, PlanError, matches, plan
from app.experiments.task_track.spec import ASPECTS, FEEDBACK, JOINT_LAWS, MODES, PARAMS, PATHS, SCHEMES, TaskTrack
from app.params import ParamError
from app.physics.contact import Wall


@dataclass(frozen=True, eq=False)
class Design:
    path: CartesianPath
    plan: Plan                       # q*(t) on the controller's model
    joints: JointTrack               # the joint loops' request (joint-track's, resolved), from q*(0)
    loops: tuple[JointLoop, ...]
    wall: Wall | None = None         # impedance: the wall across the path (feedback.wall_of)


def aspects(robot) -> tuple[str, ...]:
    return ASPECTS[:2] if isinstance(geometry_of(robot), Planar2RGeometry) else ASPECTS[2:]


def aspect_of(robot, q) -> str:
    """The aspect of the joint values q (a boundary pose: the first aspect it borders)."""
    label = own_aspect(robot, q)
    return next(a for a in aspects(robot) if matches(label, a))


def _choice(name: str, value, allowed) -> None:
    if value not in allowed:
        raise ParamError(f"unknown {name} {value!r}; allowed: {', '.join(allowed)}")


def point(robot, value, what: str) -> tuple[np.ndarray, np.ndarray | None]:
    """(the world point, the pose's joint values or None) of a pose name or coordinates."""
    if isinstance(value, str):
        if value not in robot.poses:
            raise ParamError(f"unknown pose {value!r} for {what}; allowed: {', '.join(robot.poses)} "
                             f"or x,y,z in m (world)")
        q = robot.poses[value].copy()
        return robot.ee_position(q), q
    v = np.asarray(value, float).ravel()
    geom = geometry_of(robot)
    if v.size == 2 and isinstance(geom, Planar2RGeometry):
        v = (geom.base @ geom.axis) * geom.axis + v[0] * geom.e1 + v[1] * geom.e2
    if v.size != 3 or not np.all(np.isfinite(v)):
        two = " (or 2 along the arm's plane)" if isinstance(geom, Planar2RGeometry) else ""
        raise ParamError(f"{what} is a pose name or 3 finite coordinates x,y,z in m{two}, got {value!r}")
    return v, None


def rotation(robot, exp: TaskTrack, q_from) -> np.ndarray | None:
    """The PUMA's held orientation (see the module docstring); None for the planar arm."""
    if isinstance(geometry_of(robot), Planar2RGeometry):
        if exp.orientation is not None:
            raise ParamError(f"{robot.name} is a planar arm: its tip has no orientation to hold (drop --orientation)")
        return None
    o = exp.orientation
    if o is None:
        return robot.ee_pose(robot.q_home() if q_from is None else q_from)[1]
    if isinstance(o, str):
        if o not in robot.poses:
            raise ParamError(f"unknown pose {o!r} for the orientation; allowed: {', '.join(robot.poses)} "
                             f"or roll,pitch,yaw in rad")
        return robot.ee_pose(robot.poses[o])[1]
    rpy = np.asarray(o, float).ravel()
    if rpy.size != 3 or not np.all(np.isfinite(rpy)):
        raise ParamError(f"the orientation is a pose name or roll,pitch,yaw in rad, got {o!r}")
    return pin.rpy.rpyToMatrix(*rpy)


def make_path(robot, exp: TaskTrack, A, B) -> CartesianPath:
    if np.linalg.norm(B - A) < 1e-6:
        raise ParamError("A and B are the same point: the path has no length")
    if exp.path == "line":
        return CartesianPath.line(A, B, exp.T_move)
    geom = geometry_of(robot)
    if isinstance(geom, Planar2RGeometry):
        return CartesianPath.circle(A, B, exp.T_move, geom.axis, geom.e1)
    d = B - A
    n = np.cross(d, (0.0, 0.0, 1.0))
    n = n / np.linalg.norm(n) if np.linalg.norm(n) > 1e-9 * np.linalg.norm(d) else np.array([0.0, 1.0, 0.0])
    return CartesianPath.circle(A, B, exp.T_move, n, np.array([1.0, 0.0, 0.0]))


def _same_aspect(robot, q, aspect: str, which: str, name, path: CartesianPath) -> None:
    own = aspect_of(robot, q)
    if not matches(own, aspect):
        s = 0.0 if which == "BEGIN" else 1.0
        raise PlanError(f"BEGIN and END are in different aspects: {which} (pose {name!r}) is in the aspect "
                        f"{own!r}, the IGM runs on {aspect!r}, and no branch of the IGM joins them",
                        ASPECT, s, s * path.T_move, path.A if s == 0 else path.B)


def planned(robot, l1_error: float, path: CartesianPath, aspect: str, R, dt: float, seed) -> Plan:
    """plan() on the controller's model, kept for the requests that share it (a slider of the
    gains, the wall or the scheme moves nothing it depends on; a page's variants share it too)."""
    tup = lambda a: None if a is None else tuple(np.asarray(a, float).ravel().tolist())  # noqa: E731
    return _planned(robot, l1_error, path.kind, tup(path.A), tup(path.B), float(path.T_move), tup(path.w), aspect,
                    tup(R), float(dt), tup(seed))


@functools.lru_cache(maxsize=32)
def _planned(robot, l1_error, kind, A, B, T_move, w, aspect, R, dt, seed) -> Plan:
    path = CartesianPath(kind, np.array(A), np.array(B), T_move, None if w is None else np.array(w))
    rotation = None if R is None else np.array(R).reshape(3, 3)
    return plan(path, controller_robot(robot, l1_error), aspect, rotation, dt,
                seed=None if seed is None else np.array(seed))


def resolve(exp: TaskTrack) -> tuple[TaskTrack, Design]:
    """Every default filled and checked, the path planned on the controller's model (ParamError,
    PlanError for a path the elementary controller cannot follow)."""
    _choice("scheme", exp.scheme, SCHEMES)
    _choice("path", exp.path, PATHS)
    _choice("joint law", exp.joint_law, JOINT_LAWS)
    _choice("mode", exp.mode, MODES)
    robot = exp.robot
    if exp.scheme in FEEDBACK and exp.mode != "torque":
        raise ParamError(f"the {exp.scheme} scheme acts with joint torques at the link: use mode torque "
                         f"(--mode torque)")
    for name in ("T_move", "l1_error", "threshold", "period", "dt", "coulomb"):
        PARAMS[name].check(float(getattr(exp, name)))
    if not 0 < exp.duration <= 60:
        raise ParamError(f"duration = {exp.duration:g} s is out of range: allowed 0 … 60 s")
    if exp.T_move > exp.duration + 1e-12:
        raise ParamError(f"T_move = {exp.T_move:g} s is longer than the run (duration = {exp.duration:g} s)")
    A, q_from = point(robot, exp.x_from, "A (--from)")
    B, q_to = point(robot, exp.x_to, "B (--to)")
    for k, name in ((1, "target_y"), (2, "target_z")):
        if getattr(exp, name) is not None:          # the target moved: B is a point, no named pose
            B[k], q_to = PARAMS[name].check(float(getattr(exp, name))), None
    R = rotation(robot, exp, q_from)
    if exp.aspect is None:
        aspect = aspect_of(robot, robot.q_home() if q_from is None else q_from)
    else:
        _choice("aspect", exp.aspect, aspects(robot))
        aspect = exp.aspect
    path = make_path(robot, exp, A, B)
    for q, which, name in ((q_from, "BEGIN", exp.x_from), (q_to, "END", exp.x_to)):
        if q is not None:
            _same_aspect(robot, q, aspect, which, name, path)
    reference = planned(robot, float(exp.l1_error), path, aspect, R, exp.dt, q_from)
    law = exp.joint_law if exp.scheme == "igm" else "pd"      # inverse-jacobian's joint loops are PDs
    joints = JointTrack(robot=robot, controller=law, mode=exp.mode, q_from=tuple(reference.q[0]),
                        q_to=tuple(reference.q[-1]), duration=exp.duration, Kp=exp.Kp, Kd=exp.Kd, Ki=exp.Ki,
                        T_move=exp.T_move, period=exp.period, dt=exp.dt, coulomb=exp.coulomb)
    joints, loops = resolve_joints(joints)
    exp = replace(exp, x_from=tuple(A.tolist()), x_to=tuple(B.tolist()), aspect=aspect,
                  orientation=None if R is None else tuple(pin.rpy.matrixToRpy(R).tolist()),
                  Kp=joints.Kp, Kd=joints.Kd, Ki=joints.Ki, target_y=float(B[1]), target_z=float(B[2]))
    if exp.scheme in FEEDBACK:
        exp = resolve_feedback(exp, reference.q[0])
    return exp, Design(path, reference, joints, loops, wall_of(exp))

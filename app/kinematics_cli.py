"""`armlab kinematics`: FK, J, σ, manipulability and singularity at q, or every IGM solution.

    armlab kinematics --robot puma560 --q qn --json
    armlab kinematics --robot planar2r --ik-of pi/4,-pi/2
    armlab kinematics --robot planar2r --x 0.6,0.9            # planar: the point's world y, z
    armlab kinematics --robot puma560 --x 0.5,0.2,0.3,0,pi/2,0 # x, y, z, roll, pitch, yaw

Joint values: numbers or multiples of pi as in the robot files ("pi/4", "-3*pi/4"), or a pose
name of the robot file. Orientations: roll, pitch, yaw in rad, R = Rz(yaw)·Ry(pitch)·Rx(roll)
(URDF's rpy). A value starting with '-' needs the '=' form: --q=-pi/2,0.
"""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np
import pinocchio as pin

from app.params import ParamError

HELP = "forward kinematics, Jacobian, singularity, or all inverse geometric solutions"


def add_kinematics_parser(sub) -> argparse.ArgumentParser:
    kin = sub.add_parser("kinematics", help=HELP)
    kin.add_argument("--robot", required=True, help="planar2r or puma560")
    what = kin.add_mutually_exclusive_group(required=True)
    what.add_argument("--q", metavar="Q1,…,QN", help="joint values (rad) or a pose name")
    what.add_argument("--ik-of", metavar="Q1,…,QN",
                      help="every IGM solution for the pose these joint values reach")
    what.add_argument("--x", metavar="X,…",
                      help="every IGM solution for a target: planar y,z (or x,y,z); "
                           "PUMA x,y,z,roll,pitch,yaw (m, rad)")
    kin.add_argument("--threshold", type=float, default=None,
                     help="σ_min below which the pose is singular (default 0.01)")
    kin.add_argument("--json", action="store_true", help="print one JSON object")
    kin.set_defaults(func=cmd_kinematics)
    return kin


def cmd_kinematics(args: argparse.Namespace) -> int:
    from app.analysis.kinematics import KinematicsError
    from app.physics.robot import RobotFileError, list_robots, load_robot

    try:
        if args.robot not in list_robots():
            raise ParamError(f"--robot: unknown robot {args.robot!r}; "
                             f"allowed: {', '.join(list_robots())}")
        robot = load_robot(args.robot)
        out = at_q(robot, args) if args.q is not None else solutions(robot, args)
    except (KinematicsError, RobotFileError) as e:
        raise ParamError(str(e)) from None
    if args.json:
        json.dump(out, sys.stdout, indent=2, allow_nan=False, ensure_ascii=False)
        print()
    else:
        print("\n".join(summary(out)))
    return 0


def at_q(robot, args) -> dict:
    from app.analysis.kinematics import (THRESHOLD, ee_pose, geometry_of, jacobian,
                                         manipulability, singular_values, singularity,
                                         translational_manipulability)

    threshold = THRESHOLD if args.threshold is None else args.threshold
    if not threshold >= 0 or threshold == float("inf"):
        raise ParamError(f"--threshold: must be a finite σ_min >= 0, got {threshold:g}")
    q = joint_values(robot, args.q, "--q")
    x, R = ee_pose(robot, q)
    s = singularity(robot, q, threshold)
    return {"robot": robot.name, "q": q.tolist(), "x": x.tolist(), "R": R.tolist(),
            "rpy": pin.rpy.matrixToRpy(R).tolist(), "J": jacobian(robot, q).tolist(),
            "task_rows": geometry_of(robot).task, "sigma": singular_values(robot, q).tolist(),
            "manipulability": manipulability(robot, q),
            "manipulability_translational": translational_manipulability(robot, q),
            "threshold": threshold,
            "singularity": None if s is None else {
                "kind": s.kind, "sigma_min": s.sigma_min, "direction": s.direction.tolist(),
                "measures": s.measures}}


def solutions(robot, args) -> dict:
    from app.analysis.kinematics import geometry_of, inverse

    geom = geometry_of(robot)
    if args.ik_of is not None:
        field = "--ik-of"
        x, R = robot.ee_pose(joint_values(robot, args.ik_of, field))
    else:
        field = "--x"
        x, R = target(geom, args.x)
    result = inverse(geom, x, R)
    if result.reason is not None:
        shown = ", ".join(f"{v:.6g}" for v in x)
        why = f"{result.reason} ({_distances(geom, x, R)})"
        if result.solutions:
            why += "; " + "; ".join(f"{s.aspect}: {s.reason}" for s in result.solutions)
        raise ParamError(f"{field}: the target at x = ({shown}) m is unreachable: {why}")
    goal = {"x": x.tolist()} if R is None else {"x": x.tolist(), "R": R.tolist()}
    return {"robot": robot.name, "target": goal,
            "solutions": [{"q": s.q.tolist(), "aspect": s.aspect, "within_limits": s.within_limits,
                           "usable": s.usable, "reason": s.reason, "miss": s.miss}
                          for s in result.solutions]}


def _distances(geom, x, R) -> str:
    """Where the target is against the boundaries, in words."""
    from app.analysis.kinematics import Planar2RGeometry

    if isinstance(geom, Planar2RGeometry):
        u, v, off = geom.plane_coordinates(x)
        inner, outer = geom.radii()
        return (f"{np.hypot(u, v):.4g} m from the shoulder, {abs(off):.3g} m off the plane; "
                f"the arm reaches {inner:.4g} … {outer:.4g} m")
    p, _ = geom.wrist_frame(x, R)
    reach = np.hypot(geom.a2 + geom.L3, geom.d3)
    return (f"wrist centre {np.linalg.norm(p - (0, 0, geom.d1)):.4g} m from the shoulder "
            f"(at most {reach:.4g}), {np.hypot(p[0], p[1]):.4g} m from axis 1 "
            f"(at least d3 = {abs(geom.d3):.4g})")


def joint_values(robot, text: str, field: str) -> np.ndarray:
    if text.strip() in robot.poses:
        return robot.poses[text.strip()].copy()
    values = _values(text, field)
    if len(values) != robot.nq:
        raise ParamError(f"{field}: {robot.name} has {robot.nq} joints, got {len(values)} values "
                         f"(or a pose name: {', '.join(robot.poses)})")
    return np.array(values)


def target(geom, text: str) -> tuple[np.ndarray, np.ndarray | None]:
    from app.analysis.kinematics import Planar2RGeometry

    values = _values(text, "--x")
    if isinstance(geom, Planar2RGeometry):
        if len(values) == 2:   # world coordinates along the plane's axes e1, e2
            d = geom.base @ geom.axis
            return d * geom.axis + values[0] * geom.e1 + values[1] * geom.e2, None
        if len(values) == 3:
            return np.array(values), None
        raise ParamError(f"--x: a point of the arm's plane is 2 values (world y, z for planar2r) "
                         f"or 3 (x, y, z), got {len(values)}")
    if len(values) != 6:
        raise ParamError(f"--x: a pose is 6 values x,y,z,roll,pitch,yaw (m, rad), "
                         f"got {len(values)}")
    return np.array(values[:3]), pin.rpy.rpyToMatrix(*values[3:])


def _values(text: str, field: str) -> list[float]:
    from app.physics.robot_file import RobotFileError, parse_angle

    def value(item: str, where: str) -> float:
        try:
            item = float(item)      # then refused by parse_angle if not finite
        except ValueError:
            pass
        return parse_angle(item, where)

    try:
        return [value(v.strip(), f"{field}[{i}]") for i, v in enumerate(text.split(","))]
    except RobotFileError as e:
        raise ParamError(str(e)) from None


def summary(out: dict) -> list[str]:
    """The lines printed without --json."""
    def vec(v):
        return "(" + ", ".join(f"{x:.4g}" for x in v) + ")"

    if "solutions" in out:
        lines = [f"{out['robot']}: {len(out['solutions'])} solutions for x = "
                 f"{vec(out['target']['x'])} m"]
        for s in out["solutions"]:
            lines.append(f"  {s['aspect']:<28} q = {vec(s['q'])} rad"
                         + ("" if s["usable"] else f"  [{s['reason']}]"))
        return lines
    sing = out["singularity"]
    lines = [f"{out['robot']} at q = {vec(out['q'])} rad",
             f"  x = {vec(out['x'])} m   rpy = {vec(out['rpy'])} rad",
             f"  σ = {vec(out['sigma'])}   ({out['task_rows']})",
             f"  manipulability {out['manipulability']:.4g}   translational "
             f"{out['manipulability_translational']:.4g}"]
    if sing is None:
        lines.append(f"  not singular (σ_min ≥ {out['threshold']:g})")
    else:
        lines.append(f"  singular: {sing['kind']}, σ_min = {sing['sigma_min']:.3g}, "
                     f"lost direction [v; ω] = {vec(sing['direction'])}")
    lines.append("  J =")
    lines += ["    " + "  ".join(f"{x:9.4f}" for x in row) for row in out["J"]]
    return lines

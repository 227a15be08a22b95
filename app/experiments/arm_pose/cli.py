"""`armlab run arm-pose …`: the arm held at q, its kinematics there, and the IGM's solutions for B."""
from __future__ import annotations

import argparse

from app.experiments.arm_pose.spec import PARAMS, load
from app.experiments.joint_track.cli import parse_set
from app.params import ParamError

HELP = "the arm held at q: its tip, J's singular values, the singularity, the IGM's solutions for a target B"

UNITS = {"x, target": "m, world (base) frame", "q": "rad", "sigma": "σ of J's task rows (planar m/rad; PUMA "
         "mixed m/rad, rad/rad)", "singularity": "below threshold: kind, σ_min, the twist the tip cannot follow"}


def add_arguments(run: argparse.ArgumentParser) -> None:
    run.add_argument("--robot", default="planar2r")
    run.add_argument("--q", metavar="Q1,…,QN", help="joint values (rad, or multiples of pi) or a pose name "
                                                    "(default: home); a value starting with '-' needs --q=…")
    run.add_argument("--target", metavar="B", help="a pose name (its end-effector position) or x,y,z in m "
                                                   "(default: the tip at q)")
    run.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                     help=f"one of: {', '.join(PARAMS)}")
    run.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> dict:
    from app.experiments.arm_pose.protocol import analyse
    from app.kinematics_cli import _values, joint_values
    from app.physics.robot import list_robots, load_robot

    if args.robot not in list_robots():
        raise ParamError(f"--robot: unknown robot {args.robot!r}; allowed: {', '.join(list_robots())}")
    robot = load_robot(args.robot)
    kw = parse_set(args.set, PARAMS)
    joints = {k: kw.pop(k) for k in list(kw) if k.startswith("q") and k[1:].isdigit()}
    q = joint_values(robot, args.q, "--q") if args.q else robot.q_home()
    for name, v in joints.items():
        q[int(name[1:]) - 1] = v
    target = None
    if args.target:
        target = args.target if args.target in robot.poses else tuple(_values(args.target, "--target"))
    a = analyse(load(args.robot, q=tuple(q.tolist()), target=target, **kw))
    s = a.singular
    return {"experiment": "arm-pose", "robot": robot.name, "units": UNITS, "q": a.q.tolist(), "x": a.x.tolist(),
            "R": a.R.tolist(), "sigma": a.sigma.tolist(), "manipulability": a.manipulability,
            "threshold": a.exp.threshold, "aspect": a.aspect,
            "singularity": None if s is None else {"kind": s.kind, "sigma_min": s.sigma_min,
                                                   "direction": s.direction.tolist()},
            "target": {"x": a.B.tolist(), "reachable": a.ik.reason is None, "reason": a.ik.reason,
                       "solutions": [{"q": x.q.tolist(), "aspect": x.aspect, "usable": x.usable, "reason": x.reason}
                                     for x in a.ik.solutions]}}


def summary(out: dict) -> list[str]:
    def vec(xs):
        return "(" + ", ".join(f"{v:.4g}" for v in xs) + ")"

    s = out["singularity"]
    lines = [f"{out['robot']} at q = {vec(out['q'])} rad: tip x = {vec(out['x'])} m, aspect {out['aspect']}",
             f"σ = {vec(out['sigma'])}, manipulability {out['manipulability']:.4g}; "
             + ("not singular" if s is None else f"near the {s['kind']} singularity: σ_min = {s['sigma_min']:.3g}")]
    t = out["target"]
    if not t["reachable"]:
        lines.append(f"B = {vec(t['x'])} m: out of reach, {t['reason']}")
    for sol in t["solutions"]:
        lines.append(f"B = {vec(t['x'])} m: {sol['aspect']}: q = {vec(sol['q'])} rad"
                     + ("" if sol["usable"] else f" ({sol['reason']})"))
    return lines

"""`armlab run joint-step …`: its options, the run, and the table it prints without --json."""
from __future__ import annotations

import argparse
from dataclasses import replace

from app.experiments.joint_step.design import with_gear
from app.experiments.joint_step.run import run_joint_step
from app.experiments.joint_step.spec import (ANTIWINDUP, CONTROLLERS, JOINT_STEP_PARAMS, OBSERVER_MODELS, PREFILTER,
                                             REFERENCES, load)
from app.params import ParamError, parse_assignments

HELP = "step one joint's motor angle under gravity; the full robot with motors against the linear model"


def add_arguments(run: argparse.ArgumentParser) -> None:
    run.add_argument("--robot", default="pendulum")
    run.add_argument("--joint", type=int, default=1, help="joint number, from 1")
    run.add_argument("--controller", default="tacho", choices=list(CONTROLLERS))
    run.add_argument("--reference", default="step", choices=list(REFERENCES),
                     help="step (default), ramp (slope rate), quintic (the step in T_move seconds) or "
                          "pose (every joint to --pose in T_move seconds)")
    run.add_argument("--pose", help="the named pose of --reference pose (e.g. qr for the PUMA)")
    run.add_argument("--antiwindup", default="none", choices=list(ANTIWINDUP), help="PID only")
    run.add_argument("--prefilter", default="off", choices=list(PREFILTER),
                     help="on: the step θ* through 1/(1 + T_i s), T_i = K_p/K_i (PID, step reference)")
    run.add_argument("--observer-model", default="reduced", choices=list(OBSERVER_MODELS),
                     help="what the observer's model holds (observer only)")
    run.add_argument("--set", action="append", metavar="NAME=VALUE",
                     help=", ".join(JOINT_STEP_PARAMS) + " (motor side, SI)")
    run.add_argument("--duration", type=float, default=2.0, help="seconds after the step")
    run.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> dict:
    """The JSON object of one run (params, metrics, prediction); ParamError when refused."""
    from app.physics.robot import list_robots

    values = parse_assignments(args.set or [], JOINT_STEP_PARAMS)
    if args.robot not in list_robots():
        raise ParamError(f"unknown robot {args.robot!r}; allowed: {', '.join(list_robots())}")
    exp = load(args.robot, joint=args.joint - 1, controller=args.controller, duration=args.duration,
               reference=args.reference, antiwindup=args.antiwindup, prefilter=args.prefilter,
               observer_model=args.observer_model, target_pose=args.pose,
               **{k: v for k, v in values.items() if k != "r"})
    if "r" in values:
        exp = replace(exp, robot=with_gear(exp.robot, exp.joint, values["r"]))
    return run_joint_step(exp).to_dict()


def summary(out: dict) -> list[str]:
    """The lines printed without --json."""
    p, m, pr = out["params"], out["metrics"], out["prediction"]
    lines = [f"joint-step  robot={p['robot']}  joint={p['joint']}  controller={p['controller']}",
             f"  ({p['convention']})"]
    lines += [f"  {k:<16}{p[k]:.6g}" for k in ("Kp", "Kd", "Ki", "r", "J_eff", "B_eff", "Km", "Kb", "R", "L",
                                               "Jm", "Bm", "step", "d0")]
    lines.append("simulated (nonlinear robot + motors):")
    lines += [f"  {k:<16}{v if not isinstance(v, float) else f'{v:.6g}'}" for k, v in m.items()]
    lines.append("predicted (linear single-joint model):")
    lines += [f"  {k:<16}{v}" for k, v in pr.items()]
    return lines

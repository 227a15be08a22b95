"""The whole-arm laws of course I.4 (joint-track), their cost on the PUMA 560:
1. µs per control step of each law (output_sample + commit on a sample in mid-motion), beside one
   call of the pinocchio routines they are built on (rnea, crba, the joint-torque regressor), all
   in the same process;
2. a 2 s joint-track run (qz → qs, T_move 1 s + 1 s, 1 kHz) under each law, against the bare
   pinocchio loop of bench/sim.py over the same number of steps.

    python bench/laws.py [--repeat 5]

Ratios, not absolute times, compare across runs: these machines are noisy.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from app.experiments.joint_track import load, make_law, motion, resolve, robots
from app.physics.law import ControlSample

sys.path.insert(0, str(Path(__file__).parent))
from sim import bare_loop, joint_track  # noqa: E402  (bench/sim.py: the bare loop, a timed joint-track run)

CALLS = 2000
LAWS = (("pd", "torque"), ("pd-gravity", "torque"), ("computed-torque", "torque"),
        ("feedback-linearization", "torque"), ("sliding-mode", "torque"), ("adaptive-slotine-li", "torque"),
        ("adaptive-rls", "torque"), ("gain-scheduled", "voltage"))


def per_call(f, calls: int = CALLS) -> float:
    f()
    t0 = time.perf_counter()
    for _ in range(calls):
        f()
    return (time.perf_counter() - t0) / calls * 1e6


def routines(robot) -> dict[str, float]:
    m, d = robot.model, robot.model.createData()
    q, v, a = robot.q_home() + 0.1, np.full(robot.nq, 0.2), np.full(robot.nq, 0.3)
    return {"rnea": per_call(lambda: pin.rnea(m, d, q, v, a)), "crba": per_call(lambda: pin.crba(m, d, q)),
            "regressor": per_call(lambda: pin.computeJointTorqueRegressor(m, d, q, v, a))}


def law_step(controller: str, mode: str) -> float:
    """µs of one output_sample + commit of the law joint-track builds, at t = 0.5 s of the move."""
    exp, loops = resolve(load("puma560", controller=controller, mode=mode, duration=1.0))
    _, model = robots(exp)
    ref, _, t_end = motion(exp)
    law = make_law(exp, loops, model, ref, t_end)
    law.reset(model.nq)
    r = np.array([a.r for a in model.actuators])
    s = ControlSample(mode, r if mode == "voltage" else np.ones(model.nq))
    s.t, s.k = 0.5, 500
    s.q_ref, s.qd_ref, s.qdd_ref = ref.sample(0.5)
    s.q, s.qd = s.q_ref - 1e-3, s.qd_ref * 0.9
    scale = 1 / r if mode == "voltage" else 1.0
    s.y, s.y_dot, s.y_ref, s.y_ref_dot, s.y_ref_ddot = (x * scale for x in (s.q, s.qd, s.q_ref, s.qd_ref, s.qdd_ref))

    if getattr(law, "uses_sample", False):
        def step():
            law.commit(law.output_sample(s))
    else:                                                       # a chapter I law: error and velocity
        def step():
            law.commit(law.output(s.t, s.y_ref, s.y_ref_dot, s.y, s.y_dot))
    return per_call(step)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    from app.physics.robot import load_robot
    puma = load_robot("puma560")
    base = {k: min(routines(puma)[k] for _ in range(args.repeat)) for k in ("rnea", "crba", "regressor")}
    print("puma560, one call: " + ", ".join(f"{k} {v:.2f} µs" for k, v in base.items()))
    print(f"\n{'law':<24}{'mode':<9}{'µs/step':>9}{'× rnea':>8}{'run (ms)':>10}{'bare (ms)':>11}{'ratio':>7}")
    for controller, mode in LAWS:
        us = min(law_step(controller, mode) for _ in range(args.repeat))
        joint_track(controller, mode=mode)                      # warm up (caches)
        t, steps = min(joint_track(controller, mode=mode) for _ in range(args.repeat))
        b = min(bare_loop(puma, steps) for _ in range(args.repeat))
        print(f"{controller:<24}{mode:<9}{us:>9.1f}{us / base['rnea']:>8.1f}{t * 1e3:>10.1f}{b * 1e3:>11.1f}"
              f"{t / b:>7.2f}")


if __name__ == "__main__":
    main()

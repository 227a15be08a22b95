"""The adaptive laws' cost (app/control/adaptive.py): µs per control sample (output_sample +
commit) of Slotine–Li (three regressor calls) and of RLS + computed torque (two regressor calls
and an r x r covariance update), beside one pinocchio rnea call in the same process; then 2 s of
simulated arm in torque mode (1 kHz) under each law against the same run under a PD.

    python bench/adaptive.py [--repeat 5]

Ratios, not absolute times, compare across runs: these machines are noisy.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

from app.control import PDTacho
from app.control.adaptive import RLSComputedTorque, SlotineLi
from app.physics.law import ControlSample
from app.physics.robot import load_robot
from app.physics.simulator import Simulator
from app.references import Sine

DT = 1e-3
CALLS = 2000


def laws(robot):
    n = robot.nq
    est = robot.variant(mass_scale=0.8)
    return {"slotine-li": lambda: SlotineLi(est, DT, Lambda=10.0, KD=np.full(n, 10.0), Gamma=0.1),
            "rls + computed torque": lambda: RLSComputedTorque(est, DT, Kp=100.0, Kd=20.0, P0=1.0)}


def rnea_loop(robot, calls: int) -> float:
    model, data = robot.model, robot.model.createData()
    q, v, a = robot.q_home(), np.ones(robot.nq), np.ones(robot.nq)
    t0 = time.perf_counter()
    for _ in range(calls):
        pin.rnea(model, data, q, v, a)
    return time.perf_counter() - t0


def law_loop(robot, make, calls: int) -> float:
    law = make()
    law.reset(robot.nq)
    s = ControlSample("torque", np.array([a.r for a in robot.actuators]))
    rng = np.random.default_rng(0)
    s.q, s.qd = robot.q_home(), np.zeros(robot.nq)
    s.q_ref, s.qd_ref, s.qdd_ref = (robot.q_home() + 0.1 * rng.standard_normal(robot.nq),
                                    rng.standard_normal(robot.nq), rng.standard_normal(robot.nq))
    t0 = time.perf_counter()
    for k in range(calls):
        s.t, s.k = k * DT, k
        law.commit(law.output_sample(s))
    return time.perf_counter() - t0


def sim_run(robot, law) -> float:
    ref = Sine(robot.q_home(), amplitude=0.3, frequency=0.5)
    q0, qd0, _ = ref.sample(0.0)
    t0 = time.perf_counter()
    Simulator(robot, mode="torque", dt=DT, coulomb=0).run(law, ref, 2.0, q0=q0, qd0=qd0)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(f"{'robot':<10}{'law':<24}{'rnea µs':>9}{'law µs':>9}{'ratio':>8}{'2 s run / PD':>14}")
    for name in ("planar2r", "puma560"):
        robot = load_robot(name)
        n = robot.nq
        base = min(rnea_loop(robot, CALLS) for _ in range(args.repeat)) / CALLS
        pd = min(sim_run(robot, PDTacho(DT, Kp=np.full(n, 100.0), Kd=np.full(n, 20.0)))
                 for _ in range(args.repeat))
        for label, make in laws(robot).items():
            cost = min(law_loop(robot, make, CALLS) for _ in range(args.repeat)) / CALLS
            run = min(sim_run(robot, make()) for _ in range(args.repeat))
            print(f"{name:<10}{label:<24}{base * 1e6:>9.2f}{cost * 1e6:>9.1f}{cost / base:>8.1f}{run / pd:>14.2f}")


if __name__ == "__main__":
    main()

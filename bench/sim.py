"""Simulator speed: µs per simulated step and wall time of 2 s at 1 kHz (PID, voltage mode),
beside a bare pinocchio loop (PD torque + aba + semi-implicit Euler) run in the same process;
then joint-track on the PUMA 560 (qz → qs, T_move 1 s + 1 s, voltage mode) under PD, computed
torque with Newton–Euler online and computed torque from a 200-point table, against the same
bare loop over the same number of steps.

    python bench/sim.py [--repeat 5]

Prints, per robot, the best-of-N times and the ratio ours / bare; and the PUMA run with its dry
friction (sticking) against the same run without it. Ratios, not absolute times,
are what compare across runs: these machines are noisy.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

from app.control import make_controller
from app.physics.robot import load_robot
from app.physics.simulator import Simulator
from app.references import Step

DT = 1e-3
SECONDS = 2.0


def bare_loop(robot, steps: int) -> float:
    model = robot.model.copy()
    model.armature = np.array([a.armature for a in robot.actuators])
    data = model.createData()
    q = robot.q_home().copy()
    v = np.zeros(robot.nq)
    q_ref = q + 0.1
    t0 = time.perf_counter()
    for _ in range(steps):
        tau = 100.0 * (q_ref - q) - 10.0 * v
        a = pin.aba(model, data, q, v, tau)
        v = v + DT * a
        q = q + DT * v
    return time.perf_counter() - t0


def ours(robot, steps: int, coulomb: float = 1.0) -> float:
    sim = Simulator(robot, mode="voltage", dt=DT, coulomb=coulomb)
    n = robot.nq
    q0 = robot.q_home()
    q1 = q0 + np.array([a.r for a in robot.actuators]) * 5.0
    ctrl = make_controller("pid", DT, Kp=np.full(n, 5.0), Ki=np.full(n, 20.0), Kd=np.full(n, 0.1))
    t0 = time.perf_counter()
    sim.run(ctrl, Step(q0, q1), steps * DT, q0=q0)
    return time.perf_counter() - t0


def joint_track(controller: str, **kw) -> tuple[float, int]:
    """Seconds and steps of one joint-track run on the PUMA (resolved beforehand, not timed)."""
    from app.experiments.joint_track import load, resolve, simulate

    exp, loops = resolve(load("puma560", controller=controller, duration=1.0, **kw))
    t0 = time.perf_counter()
    res, _ = simulate(exp, loops)
    return time.perf_counter() - t0, len(res.t) - 1


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    steps = int(SECONDS / DT)
    print(f"{'robot':<10}{'bare µs/step':>14}{'ours µs/step':>14}{'ratio':>8}{'2 s ours (ms)':>16}")
    for name in ("pendulum", "planar2r", "puma560"):
        robot = load_robot(name)
        bare_loop(robot, 200), ours(robot, 200)  # warm up
        b = min(bare_loop(robot, steps) for _ in range(args.repeat))
        o = min(ours(robot, steps) for _ in range(args.repeat))
        print(f"{name:<10}{b / steps * 1e6:>14.2f}{o / steps * 1e6:>14.2f}{o / b:>8.2f}{o * 1e3:>16.1f}")
    print(f"\ndry friction (sticking, app/physics/friction.py): the same PUMA run with and without it\n"
          f"{'robot':<10}{'no friction µs':>16}{'friction µs':>14}{'ratio':>8}")
    for name in ("puma560",):
        robot = load_robot(name)
        off = min(ours(robot, steps, coulomb=0.0) for _ in range(args.repeat))
        on = min(ours(robot, steps) for _ in range(args.repeat))
        print(f"{name:<10}{off / steps * 1e6:>16.2f}{on / steps * 1e6:>14.2f}{on / off:>8.2f}")
    print(f"\njoint-track, puma560 qz → qs (2 s at 1 kHz, voltage mode)\n"
          f"{'controller':<26}{'bare µs/step':>14}{'ours µs/step':>14}{'ratio':>8}{'run (ms)':>12}")
    puma = load_robot("puma560")
    for label, controller, kw in (("pd", "pd", {}), ("computed torque, online", "computed-torque", {}),
                                  ("computed torque, table 200", "computed-torque", {"lut": 200})):
        joint_track(controller, **kw)  # warm up
        o, steps = min(joint_track(controller, **kw) for _ in range(args.repeat))
        b = min(bare_loop(puma, steps) for _ in range(args.repeat))
        print(f"{label:<26}{b / steps * 1e6:>14.2f}{o / steps * 1e6:>14.2f}{o / b:>8.2f}{o * 1e3:>12.1f}")


if __name__ == "__main__":
    main()

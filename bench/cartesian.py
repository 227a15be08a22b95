"""The Cartesian feedback laws of course II.2.2–II.2.3 (task-track, app.control.cartesian), their
cost on the PUMA 560 and on planar2r:
1. µs per call of the pinocchio and numpy routines they are built on (the end effector's
   computeFrameJacobian, LOCAL_WORLD_ALIGNED; the classical acceleration J̇q̇, TaskFrame.drift;
   crba; rnea; a 6 × 6 or 2 × 2 solve and inverse), and µs per control step of each scheme's law
   (output_sample + commit on a sample in mid-motion, k = 500 … 509 in turn so that CartesianFL
   refreshes its model at its own rate), all in the same process, as multiples of one rnea call;
2. a 2 s task-track run (T_move 1 s + 1 s hold, 1 kHz, torque mode) under each scheme, against the
   bare pinocchio loop of bench/sim.py over the same number of steps. The PUMA goes from the tip
   of its pose qn (held at qn's orientation) to a point 6.7 cm away; qn itself cannot be the
   named start (its q3 = π is past joint 3's limit, so its own aspect has no IGM solution), the
   point is reached in the aspect 'right, elbow down, no flip'. planar2r goes home → (0, 0.2, 1.2).

    python bench/cartesian.py [--repeat 5]

CartesianFL runs with its model refreshed every sample (model_every 1) and every 10 samples
(model_every 10, model_period 10 ms): the course's two rates. The run is task_track.simulate on a
resolved request (resolve and the metrics not timed); "law in run" is the law's own µs per step
inside it (TimedLaw), the same figure as `armlab run task-track`'s controller cost.
Ratios, not absolute times, compare across runs: these machines are noisy.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from app.control.cartesian import TaskFrame
from app.experiments.joint_track.laws import make_law as joint_law
from app.experiments.task_track import load, resolve, simulate
from app.experiments.task_track.cost import mid_motion_sample
from app.experiments.task_track.feedback import make_law, plane
from app.experiments.task_track.model import controller_robot
from app.physics.law import ControlSample

sys.path.insert(0, str(Path(__file__).parent))
from laws import per_call  # noqa: E402  (bench/laws.py: µs per call)
from sim import bare_loop  # noqa: E402  (bench/sim.py: the bare pinocchio loop)

T_MID = 0.5                               # s: the sample of the law steps, mid-motion (T_move = 1 s)
QN_TIP = (0.59630315, -0.15005, 0.65747573)   # the PUMA's tip at qn (robot.ee_position(qn))
CASES = {
    "puma560": dict(x_from=QN_TIP, x_to=(0.55, -0.12, 0.62), orientation="qn"),
    "planar2r": dict(x_from="home", x_to=(0.0, 0.2, 1.2)),
}
SCHEMES = (("igm", "igm (pd)", {}), ("inverse-jacobian", "inverse-jacobian", {}),
           ("transpose-jacobian", "transpose-jacobian", {}), ("cartesian-fl", "cartesian-fl, every 1", {}),
           ("cartesian-fl", "cartesian-fl, every 10", {"model_period": 0.01}), ("impedance", "impedance", {}))


def request(name: str, scheme: str, **kw):
    """The resolved task-track request (exp, design): 2 s, torque mode."""
    return resolve(load(name, scheme=scheme, mode="torque", duration=2.0, **CASES[name], **kw))


def routines(robot, q, qd) -> dict[str, float]:
    """µs of one call of each building block at (q, q̇)."""
    m, d = robot.model, robot.model.createData()
    a = np.full(robot.nq, 0.3)
    frame = TaskFrame(robot, plane(robot))
    fid = m.getFrameId(robot.ee_frame)
    J = frame.jacobian(q)[0]
    A = J @ J.T + np.eye(J.shape[0])
    b = np.ones(J.shape[0])
    return {"jacobian": per_call(lambda: pin.computeFrameJacobian(m, d, q, fid, pin.LOCAL_WORLD_ALIGNED)),
            "drift": per_call(lambda: frame.drift(q, qd)),
            "crba": per_call(lambda: pin.crba(m, d, q)),
            "rnea": per_call(lambda: pin.rnea(m, d, q, qd, a)),
            "solve": per_call(lambda: np.linalg.solve(A, b)),
            "inv": per_call(lambda: np.linalg.inv(J))}


def sample(design) -> ControlSample:
    """A torque-mode sample at T_MID: q*, q̇*, q̈* of the plan, the arm 1 mrad behind, 10 % slow."""
    return mid_motion_sample(design, T_MID)


def law_step(exp, design) -> float:
    """µs of one output_sample + commit of the scheme's law (igm: the joint PD's output + commit),
    the sample index stepping through k0 … k0 + 9 (CartesianFL's model_every = 10 refreshes once)."""
    if exp.scheme == "igm":
        law = joint_law(design.joints, design.loops, exp.robot.variant(), design.plan, exp.T_move)
    else:
        law = make_law(exp, design, controller_robot(exp.robot, float(exp.l1_error)))
    law.reset(exp.robot.nq)
    s = sample(design)
    k0, i = s.k, [0]

    if getattr(law, "uses_sample", False):
        def step():
            s.k = k0 + i[0] % 10
            i[0] += 1
            law.commit(law.output_sample(s))
    else:                                                       # a chapter I law: error and velocity
        def step():
            law.commit(law.output(s.t, s.y_ref, s.y_ref_dot, s.y, s.y_dot))
    return per_call(step)


def run(exp, design) -> tuple[float, int, float]:
    """Seconds, steps and the law's own µs per step of one task-track run (resolved beforehand)."""
    t0 = time.perf_counter()
    res, us = simulate(exp, design)
    return time.perf_counter() - t0, len(res.t) - 1, us


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    for name in CASES:
        cases = [(label, *request(name, scheme, **kw)) for scheme, label, kw in SCHEMES]
        exp, design = cases[0][1:]
        robot = exp.robot
        s = sample(design)
        tries = [routines(robot, s.q, s.qd) for _ in range(args.repeat)]
        base = {k: min(t[k] for t in tries) for k in tries[0]}
        m = 2 if plane(robot) is not None else 6
        A, B = exp.x_from, exp.x_to
        print(f"{name}: {robot.nq} joints, task {m}-D; line ({', '.join(f'{v:.3f}' for v in A)}) → "
              f"({', '.join(f'{v:.3f}' for v in B)}) m, {np.linalg.norm(np.subtract(B, A)) * 100:.1f} cm")
        labels = {"jacobian": "computeFrameJacobian (LWA)", "drift": "J̇q̇ (TaskFrame.drift)", "crba": "crba",
                  "rnea": "rnea", "solve": f"solve {m}×{m}", "inv": f"inv {m}×{m}"}
        print(f"  {'one call':<28}{'µs':>8}{'× rnea':>8}")
        for k, label in labels.items():
            print(f"  {label:<28}{base[k]:>8.2f}{base[k] / base['rnea']:>8.2f}")
        print(f"\n  {'scheme':<24}{'µs/step':>9}{'× rnea':>8}{'law in run':>12}{'run (ms)':>10}{'bare (ms)':>11}"
              f"{'ratio':>7}")
        for label, exp, design in cases:
            us = min(law_step(exp, design) for _ in range(args.repeat))
            run(exp, design)                                    # warm up (caches)
            t, steps, in_run = min(run(exp, design) for _ in range(args.repeat))
            b = min(bare_loop(robot, steps) for _ in range(args.repeat))
            print(f"  {label:<24}{us:>9.1f}{us / base['rnea']:>8.1f}{in_run:>12.1f}{t * 1e3:>10.1f}"
                  f"{b * 1e3:>11.1f}{t / b:>7.2f}")
        print()


if __name__ == "__main__":
    main()

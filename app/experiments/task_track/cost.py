"""What a scheme's law costs per control step, measured here and now: each law called on the same
sample of the page's motion, the schemes interleaved round by round in this one process and the
best round kept, so that the numbers compare with each other (a run's own µs per step comes from
whichever process ran it, at whatever moment, and does not). The course's remark that the
inverse-Jacobian scheme pays for the Jacobian's inversion at every sample, on screen."""
from __future__ import annotations

import dataclasses
import time

import numpy as np

from app.experiments.task_track.design import resolve
from app.experiments.task_track.feedback import make_law
from app.experiments.task_track.model import controller_robot
from app.physics.law import ControlSample

CALLS, ROUNDS = 100, 3


def mid_motion_sample(design, t: float) -> ControlSample:
    """A torque-mode sample at t of q*(t), the arm 1 mrad behind and 10 % slow."""
    n = design.plan.q.shape[1]
    s = ControlSample("torque", np.ones(n))
    s.t, s.k = t, int(round(t / 1e-3))
    s.q_ref, s.qd_ref, s.qdd_ref = (np.array(x, float) for x in design.plan.sample(t))
    s.q, s.qd = s.q_ref - 1e-3, s.qd_ref * 0.9
    s.y, s.y_dot, s.y_ref, s.y_ref_dot, s.y_ref_ddot = s.q, s.qd, s.q_ref, s.qd_ref, s.qdd_ref
    return s


def step_costs(exp, schemes, calls: int = CALLS, rounds: int = ROUNDS) -> dict[str, float]:
    """µs per output_sample + commit of each feedback scheme's law on the request's motion (its
    other values as they are), mid-motion; the best of `rounds` interleaved rounds."""
    laws = {}
    for scheme in schemes:
        e, d = resolve(dataclasses.replace(exp, scheme=scheme))
        law = make_law(e, d, controller_robot(e.robot, float(e.l1_error)))
        law.reset(e.robot.nq)
        laws[scheme] = (law, mid_motion_sample(d, 0.5 * e.T_move))
    best = {scheme: np.inf for scheme in laws}
    for _ in range(rounds):
        for scheme, (law, s) in laws.items():
            t0 = time.perf_counter()
            for _ in range(calls):
                law.commit(law.output_sample(s))
            best[scheme] = min(best[scheme], (time.perf_counter() - t0) / calls * 1e6)
    return best

"""Empirical tuning of the stepped joint (course I.2.3): the ultimate gain and period of its
proportional loop as the robot is simulated (the full motor model under the controller's
sampling, app.analysis.sampled), the Ziegler–Nichols gains they give, and the period of the
oscillation a simulated run shows."""
from __future__ import annotations

import dataclasses
import math

from app.analysis import sampled, settling
from app.analysis import ziegler_nichols as zn
from app.experiments.joint_step.analysis import Analysis, Simulation


def ultimate_of(a: Analysis) -> tuple[float, float] | None:
    """(K_u [V/rad], P_u [s]) of the joint's loop with K_i = K_d = 0: the proportional gain at
    which the sampled loop with L oscillates steadily, and that oscillation's period; None if the
    scan finds no limit."""
    loop = dataclasses.replace(a.loop, Ki=0.0, Kd=0.0, tau=0.0, model="full")
    u = sampled.ultimate(loop, a.exp.period, "Kp", sampled.continuous_limits(loop, "Kp"))
    return None if u is None else (u[0], 2 * math.pi / u[1])


def zn_pid(a: Analysis) -> zn.Tuning | None:
    """The Ziegler–Nichols PID of the joint (from ultimate_of), None without an ultimate gain."""
    u = ultimate_of(a)
    return None if u is None else zn.tunings(*u)["PID"]


def measured_period(s: Simulation) -> float | None:
    """The period of the stepped joint's oscillation over the second half of the run (None when
    it does not oscillate there)."""
    return settling.oscillation_period(s.t, s.theta)

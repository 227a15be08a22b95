"""The stepped joint's dry friction as the page shows it (app.analysis.friction on the analysis
and the run): its static and Coulomb friction scaled as simulated, the dead band of the loop's
proportional action, the break-away voltages, and what the run did (moved, stuck, hunted)."""
from __future__ import annotations

import numpy as np

from app.analysis import friction as fa
from app.experiments.joint_step.analysis import Analysis, Simulation
from app.experiments.joint_step.design import end_load


def joint_friction(a: Analysis) -> fa.JointFriction:
    exp = a.exp
    return fa.JointFriction.of(a.actuator, exp.coulomb, exp.stiction)


def held_load(a: Analysis) -> float:
    """r d: the load the motor holds at rest where the step ends (gravity and d_ext, motor side)."""
    return a.actuator.r * end_load(a.exp)[1]


def dead_band(a: Analysis) -> tuple[float, float] | None:
    """(ε_lo, ε_hi) of the loop's K_p [motor rad]; None without friction or proportional action."""
    fr = joint_friction(a)
    act = a.actuator
    return fa.dead_band(fr, a.loop.Kp, act.R, act.Km, held_load(a)) if fr.any else None


def breakaway_voltages(a: Analysis) -> tuple[float, float] | None:
    fr = joint_friction(a)
    return fa.breakaway_voltages(fr, a.actuator.R, a.actuator.Km, held_load(a)) if fr.any else None


def sliding_voltages(a: Analysis) -> tuple[float, float] | None:
    fr = joint_friction(a)
    return fa.sliding_voltages(fr, a.actuator.R, a.actuator.Km, held_load(a)) if fr.any else None


def stuck(a: Analysis, s: Simulation) -> np.ndarray:
    """Whether static friction held the stepped joint, per sample of the run."""
    st = s.result.stuck
    return np.zeros(len(s.t), bool) if st is None else st[:, a.exp.joint]


def moved(a: Analysis, s: Simulation) -> bool:
    """The stepped joint left its angle at the step (by more than 1e-9 motor rad)."""
    th = s.theta[s.t >= 0]
    return bool(th.size and np.max(np.abs(th - th[0])) > 1e-9)


def hunting_period(a: Analysis, s: Simulation) -> float | None:
    return fa.hunting_period(s.t, stuck(a, s), np.gradient(s.theta))

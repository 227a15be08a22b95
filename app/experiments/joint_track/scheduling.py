"""Gain scheduling (course I.4.4) seen through each joint's reduced loop: along the planned motion
q*(t), the inertia J_eff(q*) = J_m + r² d_kk(q*) the motor sees, and the ω_n and ζ of
    J_eff θ̈ + (B_eff + K_d K_m/R) θ̇ + K_p (K_m/R) θ = K_p (K_m/R) θ*
with the gain-scheduled PD's gains: scheduled, K_p and K_d follow J_eff so that ω_n and ζ stay at
the design values; fixed at the worst case, ω_n and ζ both grow as √(J_worst/J_eff) where the arm
is lighter to turn."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.control.adaptive import GainScheduledPD
from app.experiments.joint_track.trajectory import motion

SAMPLES = 200


@dataclass(frozen=True)
class LoopAlong:
    t: np.ndarray                # (m,) s
    J_eff: np.ndarray            # (m, n) kg·m² motor side, along q*(t)
    wn: dict[str, np.ndarray]    # "scheduled" / "fixed" → (m, n) rad/s
    zeta: dict[str, np.ndarray]  # "scheduled" / "fixed" → (m, n)


def loop_along(exp) -> LoopAlong:
    """ω_n, ζ of every joint's reduced loop along q*(t) under both gain choices (a resolved
    gain-scheduled request)."""
    ref, total, _ = motion(exp)
    model = exp.robot.variant()
    t = np.linspace(0.0, total, SAMPLES)
    Q = ref.sample_many(t)[0]
    acts = model.actuators
    Km_R = np.array([a.Km / a.R for a in acts])
    B = np.array([a.B_eff for a in acts])
    wn, zeta = {}, {}
    laws = {s: GainScheduledPD(model, exp.period, exp.wn, exp.zeta, schedule=s) for s in (True, False)}
    J = np.array([laws[True].j_eff(q) for q in Q])            # the arm's own J_eff along q*(t)
    for name, schedule in (("scheduled", True), ("fixed", False)):
        gains = [laws[schedule].gains(q) for q in Q]
        Kp, Kd = np.array([g[0] for g in gains]), np.array([g[1] for g in gains])
        wn[name] = np.sqrt(Kp * Km_R / J)
        zeta[name] = (B + Kd * Km_R) / (2 * np.sqrt(J * Kp * Km_R))
    return LoopAlong(t, J, wn, zeta)

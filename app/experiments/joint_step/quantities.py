"""The quantities of a joint-step that an exercise can check (and a grader read): name →
Quantity(label, unit, kind, get). kind "linear": from the linear model, known at once; "sim":
from the simulated nonlinear robot (None until it is ready, or where it is not defined)."""
from __future__ import annotations

import math

import numpy as np

from app.analysis import ziegler_nichols as zn
from app.analysis.joint_loop import reduction_check
from app.experiments.base import Quantity
from app.experiments.joint_step.analysis import eps_vel
from app.experiments.joint_step import friction, tuning
from app.experiments.joint_step.designs import loop_models, observer_gap
from app.experiments.joint_step.motion import motion


def _finite(x) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _sim(key: str, f=lambda x: x):
    return lambda a, s: None if s is None or s.metrics.get(key) is None else _finite(f(s.metrics[key]))


def _coupling_peak(a, s) -> float | None:
    if s is None or not s.result.stable:
        return None
    m = motion(a, s)
    return None if m is None else float(np.max(np.abs(m.parts.coupling)))


def _step_voltage(a) -> float | None:
    """K_p θ*: the voltage a loop with the derivative on the measurement (tacho, PID) asks for the
    instant the step is applied, when θ̇ = 0 still — the largest of its linear response (None for
    a derivative on the error, whose kick depends on the sampling and the filter)."""
    lp = a.loop
    return float(lp.Kp * a.exp.step) if lp.structure in ("tacho", "pid") else None


def _ti_td(a) -> float | None:
    lp = a.loop
    return lp.Kp**2 / (lp.Ki * lp.Kd) if lp.Ki > 0 and lp.Kd > 0 and lp.Kp > 0 else None


def _kp_over_ku(a) -> float | None:
    u = tuning.ultimate_of(a)
    return None if u is None else a.loop.Kp / u[0]


def _zn_deviation(a) -> float | None:
    t = tuning.zn_pid(a)
    return None if t is None else zn.deviation(a.loop.Kp, a.loop.Ki, a.loop.Kd, t)


def _band(a, side: int | None) -> float | None:
    """An edge of the dead band of K_p (0: ε_lo, 1: ε_hi; None: the larger in size)."""
    band = friction.dead_band(a)
    if band is None:
        return None
    return max(abs(band[0]), abs(band[1])) if side is None else band[side]


def _step_over_band(a) -> float | None:
    """The step over the edge of the dead band on its side: below 1 the step cannot move the joint."""
    band = friction.dead_band(a)
    if band is None or a.exp.step == 0:
        return None
    edge = band[1] if a.exp.step > 0 else band[0]
    return a.exp.step / edge if edge else None


def _breakaway(a) -> float | None:
    v = friction.breakaway_voltages(a)
    return None if v is None else v[1]


SO_PEAK_TOL = 0.03           # the crossover is "at the phase peak" within 3 %


def _so_a(a) -> float | None:
    """a = √(T_i'/T_1) of a PI (K_d = 0, T_i' = K_p/K_i, T_1 = J_eff/B_eff) whose crossover on the
    reduced model is its phase peak 1/√(T_i' T_1) within SO_PEAK_TOL: the symmetric optimum's a;
    None for any other loop."""
    lp = a.loop
    if lp.Kd != 0 or lp.Ki <= 0 or lp.Kp <= 0 or a.bode is None or not math.isfinite(a.bode.wcp):
        return None
    Ti, T1 = lp.Kp / lp.Ki, lp.J_eff / a.actuator.B_eff
    return math.sqrt(Ti / T1) if abs(a.bode.wcp * math.sqrt(Ti * T1) - 1) <= SO_PEAK_TOL else None


QUANTITIES: dict[str, Quantity] = {q.name: q for q in (
    Quantity("zeta", "ζ of the closed loop (linear model)", "", "linear",
             lambda a, s: a.zeta_wn[0] if a.zeta_wn else None),
    Quantity("wn", "ω_n of the closed loop (linear model)", "rad/s", "linear",
             lambda a, s: a.zeta_wn[1] if a.zeta_wn else None),
    Quantity("eps_pos", "ε_pos predicted by the linear model", "rad", "linear", lambda a, s: a.eps_pos),
    Quantity("overshoot_pct_pred", "overshoot of the linear model", "%", "linear",
             lambda a, s: _finite(a.metrics.overshoot_pct) if a.stable else None),
    Quantity("settling_time_pred", "2 % settling time of the linear model", "s", "linear",
             lambda a, s: _finite(a.metrics.settling_time) if a.stable else None),
    Quantity("phase_margin", "phase margin of the open loop, reduced model (no L)", "deg", "linear",
             lambda a, s: _finite(a.bode.pm) if a.bode else None),
    Quantity("so_a", "a = √(T_i′/T_1) of a PI whose crossover is its phase peak (else none): the "
             "symmetric optimum's a", "", "linear", lambda a, s: _so_a(a)),
    Quantity("phase_margin_full", "phase margin of the open loop with L (full model)", "deg", "linear",
             lambda a, s: loop_models(a).pm_full),
    Quantity("overshoot_pct_pred_full", "overshoot of the linear model with L", "%", "linear",
             lambda a, s: _finite(loop_models(a).overshoot_full)),
    Quantity("observer_gap", "largest gap |θ − θ_sf| of the observer-based step from the measured-state "
             "feedback's, in % of the step", "%", "sim", lambda a, s: None if s is None else observer_gap(a)),
    Quantity("overshoot_pct", "overshoot of the simulated robot", "%", "sim", _sim("overshoot_pct")),
    Quantity("settling_time", "2 % settling time of the simulated robot", "s", "sim", _sim("settling_time")),
    Quantity("final_error", "final error θ* − θ of the simulated robot", "rad", "sim", _sim("final_error")),
    Quantity("abs_final_error", "|θ* − θ| at the end of the simulation", "rad", "sim", _sim("final_error", abs)),
    Quantity("peak_voltage", "largest armature voltage |v| of the simulation", "V", "sim", _sim("peak_voltage")),
    Quantity("step_voltage_pred", "voltage K_p θ* the linear loop asks for at the step", "V", "linear",
             lambda a, s: _step_voltage(a)),
    Quantity("eps_vel", "ε_vel of the course formula on the ramp of slope θ̇₁ (linear model)", "rad", "linear",
             lambda a, s: eps_vel(a)),
    Quantity("reduction_ratio", "(L/R)/(J_eff/B_m): the notes' test L/R ≪ J_m/B_m with the design inertia J_eff", "", "linear",
             lambda a, s: a.actuator.reduction_ratio(a.exp.J_eff)),
    Quantity("pole_ratio", "|mechanical pole| / |electrical pole| of the motor with its load", "", "linear",
             lambda a, s: reduction_check(a.actuator, a.exp.J_eff).pole_ratio),
    Quantity("B_eff", "B_eff = B_m + K_b K_m / R", "N·m·s/rad", "linear", lambda a, s: a.actuator.B_eff),
    Quantity("j_eff_spread", "spread of J_eff(q), (max − min)/mean, over the joint ranges", "", "linear",
             lambda a, s: (a.j_eff.worst - a.j_eff.min) / a.j_eff.mean),
    Quantity("coupling_peak", "peak of the coupling part Σ d_kj q̈_j (j ≠ k) along the motion", "N·m", "sim",
             _coupling_peak),
    Quantity("prefilter_time", "T_i' = K_p/K_i, the time constant of the reference prefilter", "s", "linear",
             lambda a, s: a.loop.Kp / a.loop.Ki if a.loop.Ki > 0 else None),
    Quantity("kp_over_ku", "K_p / K_u, K_u the ultimate gain of the sampled loop with L", "", "linear",
             lambda a, s: _kp_over_ku(a)),
    Quantity("zn_pid_deviation", "largest relative gap of (K_p, K_i, K_d) to the Ziegler–Nichols PID", "", "linear",
             lambda a, s: _zn_deviation(a)),
    Quantity("dead_band_max", "half-width of the dead band of K_p on its wider side, max |ε| at rest",
             "rad", "linear", lambda a, s: _band(a, None)),
    Quantity("dead_band_pos", "upper edge of the dead band of K_p, (r d + T_s+) R/(K_p K_m)", "rad", "linear",
             lambda a, s: _band(a, 1)),
    Quantity("step_over_band", "the step over the dead band's edge on its side", "", "linear",
             lambda a, s: _step_over_band(a)),
    Quantity("breakaway_voltage_pos", "voltage at rest at which the joint breaks away, (r d + T_s+) R/K_m",
             "V", "linear", lambda a, s: _breakaway(a)),
    Quantity("joint_moved", "1 if the stepped joint left its angle in the simulation, else 0", "", "sim",
             lambda a, s: None if s is None else float(friction.moved(a, s))),
    Quantity("hunting", "1 if the simulated joint hunts (sticks and slips again and again), else 0", "", "sim",
             lambda a, s: None if s is None else float(s.metrics.get("verdict") == "hunting")),
    Quantity("hunting_period", "period of the simulated hunting (none when the joint does not hunt)", "s", "sim",
             lambda a, s: None if s is None or s.metrics.get("verdict") != "hunting" else friction.hunting_period(a, s)),
    Quantity("abs_end_error", "|θ* − θ| at the end of the run, settled or not", "rad", "sim",
             _sim("end_error", abs)),
    Quantity("ti_td_ratio", "T_i/T_d of the PID in standard form (a series form needs ≥ 4)", "", "linear",
             lambda a, s: _ti_td(a)),
)}


def quantity(name: str, a, s) -> float | None:
    return QUANTITIES[name].get(a, s)

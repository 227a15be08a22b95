"""The joint-step's analysis and runs as the data the figures draw (app.figures.data): one
short adapter a figure, named after what it draws. The views call these, then the figure."""
from __future__ import annotations

import dataclasses

import numpy as np

from app import figures
from app.analysis import coupling, linear, sampled
from app.analysis.joint_loop import reduction_check
from app.experiments.joint_step import friction
from app.experiments.joint_step import loops as lp
from app.experiments.joint_step.analysis import Analysis, Simulation
from app.experiments.joint_step.design import prefilter_time
from app.experiments.joint_step.designs import Design
from app.experiments.joint_step.motion import motion
from app.experiments.joint_step.motor import final_speed, full_model_loop, motor_comparison, speed_without_back_emf

SWEEP_POINTS = 200           # gear ratios of the sweep, 1/200 … 1


def frame(a: Analysis) -> figures.Frame:
    exp = a.exp
    return figures.Frame(exp.joint, exp.step, exp.duration, a.actuator.v_max, exp.dt, prefilter_time(exp))


def run(a: Analysis, s: Simulation | None) -> figures.Run | None:
    """The stepped joint's signals of s (None stays None)."""
    if s is None:
        return None
    return figures.Run(s.t, s.theta, s.v, s.theta_ref, s.result.saturated[:, a.exp.joint], s.metrics,
                       s.result.reason)


def runs(a: Analysis, sims: dict[str, Simulation]) -> dict[str, figures.Run]:
    return {kind: run(a, s) for kind, s in sims.items()}


def step_plot(a: Analysis, s: Simulation | None = None, stale: bool = False) -> figures.StepPlot:
    return figures.StepPlot(frame(a), a.t, a.theta, a.stable, a.eps_pos, run(a, s), stale)


def readout(a: Analysis, s: Simulation | None = None) -> figures.Readout:
    dominant = (linear.dominant_pole(a.loop).real if a.zeta_wn is None and a.stable and a.poles.size > 2
                else None)
    return figures.Readout(a.zeta_wn, a.poles, a.stable, a.metrics.overshoot_pct, a.metrics.settling_time,
                           a.eps_pos, dominant, a.d0, None if s is None else s.metrics, at_least_inertia(a))


def at_least_inertia(a: Analysis) -> tuple[float, float, float] | None:
    """(J_eff, ζ, ω_n) of the design's gains on the lightest posture, J_eff = the least J_m +
    r² d_kk(q): ζ ∝ 1/√J_eff, so gains set at the worst case damp the light postures more. None
    when the design inertia is already the least (within 1 %) or ζ is not defined there."""
    least = a.j_eff.min
    if not least < 0.99 * a.loop.J_eff:
        return None
    zw = linear.zeta_wn(dataclasses.replace(a.loop, J_eff=least))
    return None if zw is None else (least, *zw)


def locus_plot(a: Analysis, gain: str, hold: dict[str, float] | None = None) -> figures.LocusPlot:
    """The root locus against `gain` of the loop, some gains held (e.g. {"Kd": 0}) if asked."""
    h = lp.held_analysis(a, hold) if hold else a
    loop = h.loop
    others = tuple((g, getattr(loop, g)) for g in ("Kp", "Kd", "Ki")
                   if g != gain and (g != "Ki" or loop.structure in ("pid", "pid_error")))
    return figures.LocusPlot(gain, h.locus(gain), h.poles, h.stable, others, tuple((hold or {}).items()),
                             model_stability(h, "full", gain), h.locus(gain, model="full"),
                             model_stability(h, "sampled", gain))


def model_stability(a: Analysis, model: str, gain: str = "Kp") -> figures.ModelStability:
    """The analysed loop under `model`: "reduced" or "full" (continuous: Routh, and the ranges of
    `gain` over which it is stable), or "sampled" (the full model under the experiment's control
    period, app.analysis.sampled)."""
    act = a.actuator
    if model == "sampled":
        loop = dataclasses.replace(a.loop, model="full")
        around = sampled.continuous_limits(loop, gain)
        T = a.exp.period
        return figures.ModelStability("sampled", act.L, None, None, gain, getattr(loop, gain),
                                      sampled.stable_intervals(loop, T, gain, around), (),
                                      sampled.is_stable(loop, T), T, sampled.searched_top(loop, gain, around))
    loop = dataclasses.replace(a.loop, model=model)
    r = linear.routh(loop)
    return figures.ModelStability(model, act.L, linear.characteristic_polynomial(loop), r, gain, getattr(loop, gain),
                                  linear.stable_intervals(loop, gain), tuple(linear.axis_crossings(loop, gain)),
                                  r.stable)


def stability(a: Analysis, gain: str = "Kp") -> tuple[figures.ModelStability, ...]:
    """figures.stability_panel's argument: the course's reduced model, the full one with L, and the
    full one sampled as the controller is."""
    return tuple(model_stability(a, m, gain) for m in ("reduced", "full", "sampled"))


def structure_compare(a: Analysis, s: Simulation | None, s_other: Simulation | None) -> figures.StructureCompare:
    """The lesson's loop (run s) and the same gains with the derivative moved (run s_other)."""
    here = a.loop
    other = lp.counterpart_loop(here, a.exp.tau)
    curves = tuple(figures.StructureCurve(loop.structure, lp.prediction(a, loop) if linear.is_stable(loop) else None,
                                          run(a, sim)) for loop, sim in ((here, s), (other, s_other)))
    return figures.StructureCompare(frame(a), a.t, here.Kp, here.Kd, lp.zero_of_pd(lp.pd_and_tacho(a)[0]), curves)


def pole_zero(a: Analysis) -> tuple[tuple, float | None]:
    """figures.pole_zero_spec's arguments: Θ/Θ* of velocity feedback and of the error PD, −1/T_d."""
    pd, tacho = lp.pd_and_tacho(a)
    systems = tuple((loop.structure, linear.closed_loop_reference(loop)) for loop in (tacho, pd))
    return systems, lp.zero_of_pd(pd)


def routh(a: Analysis) -> tuple:
    """figures.routh_markdown's arguments: the characteristic polynomial, its Routh test, the model."""
    return linear.characteristic_polynomial(a.loop), linear.routh(a.loop), a.loop.model


def error_vs_gain(a: Analysis, kp_range: tuple[float, float], d0_ramp: float | None,
                  points_pos: list, points_vel: list, current: tuple) -> figures.ErrorVsGain:
    """The course's ε_pos(K_p) (and ε_vel(K_p) on the ramp, whose end load is d0_ramp) at the
    other values as set, with the simulated points."""
    loop, act, exp = a.loop, a.actuator, a.exp
    kp = lp.gain_grid(*kp_range)
    d0 = 0.0 if exp.gravity_ff else a.d0
    vel = None
    if d0_ramp is not None:
        vel = lp.eps_vel_formula(act, kp, loop.Kd, exp.rate, 0.0 if exp.gravity_ff else d0_ramp)
    return figures.ErrorVsGain(kp, lp.eps_pos_formula(act, kp, d0), vel, exp.rate, loop.Kp, loop.Kd, d0,
                               points_pos, points_vel, current)


def pole_map(ds: dict[str, Design]) -> dict[str, figures.DesignPoles]:
    return {kind: figures.DesignPoles(d.K, d.poles, d.observer_poles) for kind, d in ds.items()}


def motor_speed_step(a: Analysis) -> tuple:
    """figures.motor_speed_step_spec's arguments: the two models, the final speed, no back-emf."""
    act, J = a.actuator, a.exp.J_eff
    c = motor_comparison(act, J)
    return c, final_speed(act), speed_without_back_emf(act, J, c.t)


def motor_bode(a: Analysis) -> tuple:
    act, J = a.actuator, a.exp.J_eff
    return motor_comparison(act, J), reduction_check(act, J)


def motor_readout(a: Analysis) -> figures.MotorReadout:
    act, J = a.actuator, a.exp.J_eff
    poles_full, full_stable = full_model_loop(a.loop)
    return figures.MotorReadout(act, J, motor_comparison(act, J), reduction_check(act, J), a.loop.Kp, a.loop.Kd,
                                a.poles, poles_full, full_stable)


def joint_motion(a: Analysis, s: Simulation) -> figures.JointMotion:
    """The stepped joint along the motion of s (its samples None when the run is too short)."""
    m = motion(a, s)
    res = s.result
    head = dict(joint=a.exp.joint, t_end=float(s.t[-1]) if len(s.t) else a.exp.duration, r=a.actuator.r,
                unstable=None if res.stable else (res.reason or ""))
    if m is None:
        return figures.JointMotion(**head)
    return figures.JointMotion(**head, t=m.t, j_eff=m.j_eff, q=m.q, parts=m.parts, own=m.own)


def j_eff_motion(a: Analysis, s: Simulation) -> tuple:
    """figures.j_eff_motion_spec's arguments: the motion, least, mean and worst J_eff."""
    return joint_motion(a, s), a.j_eff.min, a.j_eff.mean, a.j_eff.worst


def gear_sweep(a: Analysis) -> tuple:
    """figures.gear_sweep_spec's arguments: coupling.gear_sweep from 1/200 to 1 with the lesson's
    r among the ratios, that r, the joint."""
    r_now = a.actuator.r
    rs = np.union1d(np.geomspace(1 / 200, 1.0, SWEEP_POINTS), [r_now])
    return coupling.gear_sweep(a.exp.robot, a.exp.joint, rs), r_now, a.exp.joint


def structure(a: Analysis, adjustable: frozenset[str] | set[str] = frozenset()) -> figures.Structure:
    """The structure of the analysed loop, for the block diagram. `adjustable`: the experiment
    fields the page lets the student change (the lesson's sliders and choices); an optional part
    is drawn when it is on or can be switched on, so that dragging its slider through 0 does not
    redraw the diagram."""
    exp = a.exp
    c = exp.controller
    on = lambda name, value: value > 0 or name in adjustable  # noqa: E731
    return figures.Structure(
        controller=c,
        filtered=c in ("pd", "pid_error") and on("tau", exp.tau),
        antiwindup=exp.antiwindup if c.startswith("pid") else "none",
        gravity_ff=on("gravity_ff", exp.gravity_ff),
        noise=on("noise", exp.noise))


def pd_lead(a: Analysis) -> figures.PDLead | None:
    """The loop with K_p alone and with the PD, on the PD's frequencies (reduced model, as the
    course draws it), and the phase of D_PD; None without a proportional gain or derivative."""
    loop = a.loop
    if loop.Kp <= 0 or loop.Kd <= 0:
        return None
    pd = linear.bode_data(loop)
    p_only = linear.bode_data(dataclasses.replace(loop, Kd=0.0, tau=0.0), pd.omega)
    s = 1j * pd.omega
    D = loop.Kp + loop.Kd * s / (1 + loop.tau * s)
    return figures.PDLead(p_only, pd, np.degrees(np.angle(D)), loop.Kp, loop.Kd, loop.tau)


def friction_plot(a: Analysis, s: Simulation | None) -> figures.FrictionPlot:
    """The stepped joint's error, voltage and stuck spells against its friction's band and
    voltages (the waiting chart, without a run, has the lines only)."""
    lp = a.loop
    common = dict(band=friction.dead_band(a), v_static=friction.breakaway_voltages(a) or (0.0, 0.0),
                  v_coulomb=friction.sliding_voltages(a) or (0.0, 0.0), step=a.exp.step, Kp=lp.Kp, Ki=lp.Ki)
    if s is None:
        return figures.FrictionPlot(None, None, None, None, **common)
    after = s.t >= 0
    return figures.FrictionPlot(s.t[after], (s.theta_ref - s.theta)[after], s.v[after], friction.stuck(a, s)[after],
                                verdict=("hunting (stick–slip)" if s.metrics.get("verdict") == "hunting"
                                         else s.metrics.get("verdict_text")),
                                period=friction.hunting_period(a, s) if s.metrics.get("verdict") == "hunting" else None,
                                **common)


def joint_data(a: Analysis) -> figures.JointData:
    exp = a.exp
    fr = friction.joint_friction(a)
    return figures.JointData(exp.joint, exp.robot.title, a.actuator, a.loop.J_eff, friction.held_load(a), exp.period,
                             (fr.tc_pos, fr.tc_neg, fr.ts_pos, fr.ts_neg) if fr.any else None)

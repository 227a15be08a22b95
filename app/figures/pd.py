"""Figures of the PD-law and accuracy views (course I.2.2): pure functions of the page's data
(app.experiments.joint_step) → plotly specs / Markdown, with the helpers of app/figures/common.py.

- the two PD structures at the same gains (error PD, zero at −1/T_d, and velocity feedback),
  their step responses and voltages, and the poles and zeros of their Θ/Θ*;
- a root locus drawn with some gains held (the notes draw the K_p locus at K_d = 0);
- the Routh conditions of the characteristic polynomial;
- the armature voltage with ±v_max and the saturated intervals shaded, optionally over a run
  without the derivative filter;
- the steady errors against K_p: the course's ε_pos and ε_vel with simulated points;
- the tracking error on a ramp.
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from app.analysis.step import step_response
from app.analysis import linear
from app.experiments import joint_step
from app.figures.common import (BLUE, GREEN, GREY, ORANGE, RED, _axis, _bounded, _note, _spec, _thin, fmt,
                                reference_trace)
from app.figures.locus import root_locus_spec
from app.experiments.joint_step import Analysis, Simulation

# the other structure with the same gains: derivative on the error ↔ on the measurement
COUNTERPART = {"tacho": "pd", "pd": "tacho", "pid": "pid_error", "pid_error": "pid"}
ERROR_STRUCTURES = ("pd", "pid_error")            # derivative on the error (τ filters it)
STRUCTURE_NAME = {"pd": "PD on the error", "tacho": "velocity feedback", "pid": "PID, velocity feedback",
                  "pid_error": "PID on the error"}
STRUCTURE_COLOUR = {"pd": ORANGE, "pid_error": ORANGE, "tacho": BLUE, "pid": BLUE}
MAX_SHADED = 40                                    # saturated intervals drawn (the rest merged)


# --- the other structure -----------------------------------------------------------------
def counterpart_controller(controller: str) -> str:
    """The experiment controller with the derivative moved (pd ↔ tacho, pid_error ↔ pid)."""
    if controller not in COUNTERPART:
        raise ValueError(f"controller {controller!r} has no PD/velocity-feedback counterpart")
    return COUNTERPART[controller]


def counterpart_loop(loop: linear.JointLoop, tau: float) -> linear.JointLoop:
    """The same gains with the other structure; τ filters only an error derivative."""
    other = COUNTERPART[loop.structure]
    return dataclasses.replace(loop, structure=other, tau=tau if other in ERROR_STRUCTURES else 0.0)


def prediction(a: Analysis, loop: linear.JointLoop) -> np.ndarray:
    """θ(t) − θ*(0⁻) of `loop` on the analysis' times, as joint_step.analyse predicts its own loop:
    step·y_F(t) − ε_pos (ε_pos does not depend on where the derivative acts). The analysed
    loop's own is a.theta; the other is computed once per setting (linear() and simulated()
    both draw it)."""
    if loop == a.loop:
        return a.theta
    d0 = 0.0 if a.exp.gravity_ff else a.d0
    return _prediction(loop, float(a.exp.step), d0, float(a.t[-1]), int(a.t.size))


@functools.lru_cache(maxsize=64)
def _prediction(loop: linear.JointLoop, step: float, d0: float, t_end: float, n: int) -> np.ndarray:
    t = np.linspace(0.0, t_end, n)
    eps = linear.eps_pos(loop, d0) or 0.0
    y = step * step_response(linear.closed_loop_reference(loop), t) - eps
    y.setflags(write=False)
    return y


def zero_of_pd(loop: linear.JointLoop) -> float | None:
    """−1/T_d of the error-PD numerator, filter included: K_p(1 + τ s) + K_d s = 0 gives
    s = −K_p/(K_p τ + K_d) (= −K_p/K_d = −1/T_d when τ = 0); None when there is no finite zero."""
    tau = loop.tau if loop.structure in ERROR_STRUCTURES else 0.0
    den = loop.Kp * tau + loop.Kd
    return -loop.Kp / den if den > 0 else None


def pd_and_tacho(a: Analysis) -> tuple[linear.JointLoop, linear.JointLoop]:
    """(error-PD loop, velocity-feedback loop) of the analysis, whichever the lesson runs."""
    here = a.loop
    other = counterpart_loop(here, a.exp.tau)
    return (here, other) if here.structure in ERROR_STRUCTURES else (other, here)


def structure_compare_spec(a: Analysis, s: Simulation | None, s_other: Simulation | None) -> dict:
    """θ − θ*(0⁻) of both structures at the same gains (simulated solid, linear dashed) and,
    below, their voltages. s: the lesson's own controller, s_other: the counterpart."""
    exp, act = a.exp, a.actuator
    here = a.loop
    other = counterpart_loop(here, exp.tau)
    bound = 4.0 * max(abs(exp.step), 1e-9)
    data: list[dict] = [reference_trace(exp)]
    notes: list[dict] = []
    pairs = sorted(((here, s), (other, s_other)), key=lambda p: p[0].structure in ERROR_STRUCTURES)
    for loop, sim in pairs:          # velocity feedback first and wider: the PD stays visible on it
        name, colour = STRUCTURE_NAME[loop.structure], STRUCTURE_COLOUR[loop.structure]
        width = 2.0 if loop.structure in ERROR_STRUCTURES else 3.6
        if linear.is_stable(loop):
            tp, yp, _ = _bounded(a.t, prediction(a, loop), bound)
            tp, yp = _thin(tp, yp)
            data.append({"type": "scatter", "x": tp, "y": yp, "mode": "lines", "name": f"{name} · linear",
                         "line": {"color": colour, "width": 1.6, "dash": "dash"}, "xaxis": "x", "yaxis": "y"})
        else:
            notes.append(_note(f"{name}: linear model UNSTABLE", y=0.98 - 0.08 * len(notes)))
        if sim is None or not len(sim.t):
            continue
        ts, ys, _ = _bounded(sim.t, sim.theta, bound)
        ts, ys = _thin(ts, ys)
        tv, vs = _thin(sim.t, sim.v)
        data.append({"type": "scatter", "x": ts, "y": ys, "mode": "lines", "name": f"{name} · simulated",
                     "line": {"color": colour, "width": width}, "xaxis": "x", "yaxis": "y"})
        data.append({"type": "scatter", "x": tv, "y": vs, "mode": "lines", "name": f"v, {name}",
                     "showlegend": False, "line": {"color": colour, "width": 0.6 * width}, "xaxis": "x2", "yaxis": "y2"})
        if not sim.metrics.get("stable", True):
            notes.append(_note(f"{name}, simulated: UNSTABLE", y=0.98 - 0.08 * len(notes)))
    peaks = [float(np.max(np.abs(x.v))) for x in (s, s_other) if x is not None and len(x.t)]
    v_top = 1.25 * min(act.v_max, max(peaks + [0.05 * act.v_max]))
    z = zero_of_pd(pd_and_tacho(a)[0])
    ztext = "zero of F_PD: none (K_d = 0)" if z is None else f"zero of F_PD at {fmt(z, unit='rad/s')}"
    notes.append(_note(ztext, y=0.03, color=ORANGE))
    notes[-1].update(yref="y domain", yanchor="bottom")
    shapes = [{"type": "line", "xref": "x2 domain", "yref": "y2", "x0": 0, "x1": 1, "y0": lim, "y1": lim,
               "line": {"color": RED, "width": 1, "dash": "dot"}} for lim in (act.v_max, -act.v_max)]
    layout = {
        "title": f"Same gains, two structures (K_p = {fmt(here.Kp)}, K_d = {fmt(here.Kd)})",
        "xaxis": _axis("", anchor="y", matches="x2", showticklabels=False, range=[0, exp.duration]),
        "yaxis": _axis("θ − θ*(0⁻) [rad]", domain=[0.38, 1.0]),
        "xaxis2": _axis("t [s]", anchor="y2", range=[0, exp.duration]),
        "yaxis2": _axis("v [V]", domain=[0.0, 0.27], range=[-v_top, v_top], nticks=5),
        "shapes": shapes, "annotations": notes,
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        "margin": {"l": 62, "r": 16, "t": 92, "b": 46},
    }
    return _spec(data, layout)


def _tf_roots(F) -> tuple[np.ndarray, np.ndarray]:
    num, den = np.atleast_1d(F.num[0][0]).astype(float), np.atleast_1d(F.den[0][0]).astype(float)
    num = np.trim_zeros(num, "f")
    zeros = np.roots(num).astype(complex) if num.size > 1 else np.zeros(0, complex)
    return np.roots(den).astype(complex), zeros


def pole_zero_spec(a: Analysis) -> dict:
    """Poles (common to both structures) and zeros of Θ/Θ* for the error PD and for velocity
    feedback, the zero −1/T_d of F_PD = F_TACHO (1 + T_d s) marked."""
    pd, tacho = pd_and_tacho(a)
    data: list[dict] = []
    pts = []
    for loop, symbol, size in ((tacho, "x", 15), (pd, "cross-thin", 13)):
        poles, zeros = _tf_roots(linear.closed_loop_reference(loop))
        name, colour = STRUCTURE_NAME[loop.structure], STRUCTURE_COLOUR[loop.structure]
        data.append({"type": "scatter", "x": poles.real, "y": poles.imag, "mode": "markers",
                     "name": f"poles, {name}", "marker": {"symbol": symbol, "size": size, "color": colour,
                                                          "line": {"width": 2, "color": colour}},
                     "hovertemplate": "s = %{x:.4g} %{y:+.4g}j<extra>pole</extra>"})
        if zeros.size:
            data.append({"type": "scatter", "x": zeros.real, "y": zeros.imag, "mode": "markers",
                         "name": f"zeros, {name}", "marker": {"symbol": "circle-open", "size": 14,
                                                              "color": colour, "line": {"width": 2.5}},
                         "hovertemplate": "s = %{x:.4g}<extra>zero</extra>"})
        pts += [poles, zeros]
    z = zero_of_pd(pd)
    notes = []
    if z is not None:
        notes.append({"text": f"−1/T_d = {fmt(z)} rad/s", "x": z, "y": 0, "xref": "x", "yref": "y",
                      "ax": 0, "ay": -36, "showarrow": True, "arrowcolor": ORANGE,
                      "font": {"size": 12, "color": ORANGE}, "bgcolor": "rgba(255,255,255,0.85)"})
    else:
        notes.append(_note("K_d = 0: no zero, both structures are the same", y=0.98, color=GREY))
    allp = np.concatenate(pts) if pts else np.zeros(1)
    R = 1.3 * max(float(np.max(np.abs(allp))) if allp.size else 1.0, 1e-6)
    layout = {
        "title": "Poles and zeros of Θ/Θ* (same poles, F_PD = F_TACHO (1 + T_d s))",
        "xaxis": _axis("Re s [rad/s]", range=[-R, 0.25 * R]),
        "yaxis": _axis("Im s [rad/s]", range=[-0.6 * R, 0.6 * R], scaleanchor="x", scaleratio=1),
        "shapes": [{"type": "line", "xref": "x", "yref": "paper", "x0": 0, "x1": 0, "y0": 0, "y1": 1,
                    "line": {"color": "#495057", "width": 1.2}},
                   {"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": 0, "y1": 0,
                    "line": {"color": "#ced4da", "width": 1}}],
        "annotations": notes,
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        "margin": {"l": 62, "r": 16, "t": 92, "b": 46},
    }
    return _spec(data, layout)


# --- a root locus with gains held ----------------------------------------------------------
def held_analysis(a: Analysis, hold: dict[str, float]) -> Analysis:
    """The analysis with some gains of the stepped joint's loop replaced (e.g. K_d = 0):
    loop, poles, stability and (ζ, ω_n) of the held loop; the rest unchanged."""
    k = a.exp.joint
    loop = dataclasses.replace(a.loop, **hold)
    loops = a.loops[:k] + (loop,) + a.loops[k + 1:]
    return dataclasses.replace(a, loops=loops, poles=linear.closed_loop_poles(loop),
                               stable=linear.is_stable(loop), zeta_wn=linear.zeta_wn(loop))


def held_root_locus_spec(a: Analysis, gain: str, hold: dict[str, float]) -> dict:
    """figures.root_locus_spec of the held loop; its marked poles are those of the held loop
    (the slider's `gain`, the held gains), named so."""
    if not hold:
        return root_locus_spec(a, gain)
    spec = root_locus_spec(held_analysis(a, hold), gain)
    held = ", ".join(f"{_SYMBOL[g]} = {fmt(v)}" for g, v in hold.items())
    for tr in spec["data"]:
        if tr.get("name") == "current poles":
            tr["name"] = f"poles at {_SYMBOL[gain]} as set, {held}"
    return spec


_SYMBOL = {"Kp": "K_p", "Kd": "K_d", "Ki": "K_i", "tau": "τ"}


# --- Routh ---------------------------------------------------------------------------------
def _poly_text(c: np.ndarray) -> str:
    n = c.size - 1
    terms = []
    for i, x in enumerate(c):
        p = n - i
        s = "" if p == 0 else ("s" if p == 1 else f"s{str(p).translate(str.maketrans('0123456789', '⁰¹²³⁴⁵⁶⁷⁸⁹'))}")
        terms.append(f"{fmt(float(x))} {s}".rstrip())
    return " + ".join(terms).replace("+ −", "− ")


def routh_markdown(a: Analysis) -> str:
    """The characteristic polynomial a_n sⁿ + … + a_0 of the linear model and the Routh
    conditions (linear.routh(loop).conditions), each with its value and whether it holds."""
    loop = a.loop
    c = linear.characteristic_polynomial(loop)
    if c[0] < 0:
        c = -c
    r = linear.routh(loop)
    rows = ["| condition | value | |", "|---|---|---|"]
    for text, value, ok in r.conditions:
        mark = f'<span style="color:{GREEN}">✓</span>' if ok else f'<span style="color:{RED}">✗</span>'
        rows.append(f"| {text.replace('·', ' · ')} | {fmt(value)} | {mark} |")
    verdict = ("**stable**: every condition holds" if r.stable else
               f"**not stable**: {r.rhp_roots} root(s) in the right half plane" if r.rhp_roots else
               "**marginal**: a root on the imaginary axis")
    return "\n".join([f"Characteristic polynomial ({loop.model} model, coefficients a_n … a_0):",
                      "", f"{_poly_text(c)}", "", *rows, "", f"Routh: {verdict}."])


# --- voltage, saturation, derivative filter ----------------------------------------------
def saturated_intervals(t: np.ndarray, sat: np.ndarray, max_n: int = MAX_SHADED) -> list[tuple[float, float]]:
    """[(t_start, t_end)] of the runs where sat is True; when there are more than max_n, the
    closest runs are merged until max_n remain (so noise cannot flood the figure)."""
    sat = np.asarray(sat, bool)
    if not sat.any():
        return []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], sat.astype(int), [0]])))
    starts, ends = edges[0::2], edges[1::2] - 1
    runs = [[float(t[i]), float(t[j])] for i, j in zip(starts, ends)]
    while len(runs) > max_n:
        gaps = [runs[i + 1][0] - runs[i][1] for i in range(len(runs) - 1)]
        i = int(np.argmin(gaps))
        runs[i][1] = runs[i + 1][1]
        del runs[i + 1]
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    return [(a, b + dt) for a, b in runs]


def voltage_spec(a: Analysis, s: Simulation | None, s_plain: Simulation | None = None,
                 plain_label: str = "") -> dict:
    """Armature voltage v(t) of the simulation with the drive's limits ±v_max (dotted) and the
    intervals where the limit clipped the command shaded; s_plain, if given, drawn beneath in
    grey (e.g. the same run without the derivative filter)."""
    act, exp = a.actuator, a.exp
    data: list[dict] = []
    shapes: list[dict] = [{"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": lim,
                           "y1": lim, "line": {"color": RED, "width": 1.2, "dash": "dot"}}
                          for lim in (act.v_max, -act.v_max)]
    notes = [{"text": f"±v_max = ±{act.v_max:g} V", "xref": "paper", "yref": "y", "x": 1.0, "y": act.v_max,
              "xanchor": "right", "yanchor": "bottom", "showarrow": False, "font": {"size": 11, "color": RED}}]
    if s_plain is not None and len(s_plain.t):
        tp, vp = _thin(s_plain.t, s_plain.v, n=800)
        data.append({"type": "scatter", "x": tp, "y": vp, "mode": "lines", "name": plain_label,
                     "line": {"color": "#adb5bd", "width": 1.4}})
    if s is not None and len(s.t):
        ts, vs = _thin(s.t, s.v, n=800)
        label = "v, simulated" + (f" ({_filter_text(exp.tau)})" if s_plain is not None else "")
        data.append({"type": "scatter", "x": ts, "y": vs, "mode": "lines", "name": label,
                     "line": {"color": BLUE, "width": 2}})
        sat = s.result.saturated[:, exp.joint]
        runs = saturated_intervals(s.t, sat)
        for x0, x1 in runs:
            shapes.append({"type": "rect", "xref": "x", "yref": "paper", "x0": x0, "x1": x1, "y0": 0, "y1": 1,
                           "fillcolor": "rgba(214,51,108,0.13)", "line": {"width": 0}, "layer": "below"})
        if runs:
            data.append({"type": "scatter", "x": [None], "y": [None], "mode": "markers", "name": "saturated",
                         "marker": {"symbol": "square", "size": 12, "color": "rgba(214,51,108,0.35)"}})
            notes.append(_note(f"saturated {1000 * float(sat.sum()) * exp.dt:.0f} ms of {1000 * exp.duration:.0f} ms",
                               y=0.02, color=RED))
            notes[-1]["yanchor"] = "bottom"
        if s_plain is not None and len(s_plain.t):
            notes.append(_note(f"rms v: {fmt(_rms(s.v))} V ({_filter_text(exp.tau)}) vs {fmt(_rms(s_plain.v))} V "
                               f"({plain_label})", y=0.98, color="#222", x=0.01, xanchor="left"))
    runs_v = [np.abs(x.v) for x in (s, s_plain) if x is not None and len(x.t)]
    if s_plain is not None and runs_v:
        # the filter's story is the noise: scale on the bulk of the samples, the kick may leave
        typical = max(float(np.percentile(v, 99.0)) for v in runs_v)
        peak = max(float(np.max(v)) for v in runs_v)
        top = 1.3 * max(typical, 1e-3 * act.v_max)
        if peak > top:
            notes.append(_note(f"peak {fmt(peak)} V off scale (the derivative kick)", y=0.02, color=GREY))
            notes[-1]["yanchor"] = "bottom"
        top = min(top, 1.15 * act.v_max)
    else:
        top = 1.15 * act.v_max
    layout = {"title": "Armature voltage" + (" with and without the derivative filter" if s_plain else ""),
              "xaxis": _axis("t [s]", range=[0, exp.duration]), "yaxis": _axis("v [V]", range=[-top, top]),
              "shapes": shapes, "annotations": notes, "margin": {"l": 62, "r": 16, "t": 70, "b": 46}}
    return _spec(data, layout)


def _filter_text(tau: float) -> str:
    return f"τ = {1000 * tau:.3g} ms" if tau > 0 else "τ = 0"


def _rms(v: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(v)))) if len(v) else 0.0


# --- steady errors against K_p -------------------------------------------------------------
def eps_pos_formula(actuator, Kp: np.ndarray, d0: float) -> np.ndarray:
    """The course's ε_pos = r d_0/(K_p K_m/R) [rad, motor side]."""
    return actuator.r * d0 / (np.asarray(Kp, float) * actuator.Km / actuator.R)


def eps_vel_formula(actuator, Kp: np.ndarray, Kd: float, rate: float, d0: float) -> np.ndarray:
    """The course's ε_vel = ((K_d K_m/R + B_eff) θ̇_1 + r d_0)/(K_p K_m/R) (velocity feedback)."""
    k = actuator.Km / actuator.R
    return ((Kd * k + actuator.B_eff) * rate + actuator.r * d0) / (np.asarray(Kp, float) * k)


def gain_grid(lo: float, hi: float, n: int = 120) -> np.ndarray:
    return np.geomspace(max(lo, 1e-6), max(hi, 2 * max(lo, 1e-6)), n)


def error_vs_gain_spec(a: Analysis, kp_range: tuple[float, float], d0_ramp: float | None,
                       points_pos: list[tuple[float, float]], points_vel: list[tuple[float, float]],
                       current: tuple[float | None, float | None]) -> dict:
    """ε_pos(K_p) and (if d0_ramp is given) ε_vel(K_p) from the course's formulas at the other
    values as set, with simulated final errors (K_p, ε) as points and the current run marked."""
    loop, act, exp = a.loop, a.actuator, a.exp
    kp = gain_grid(*kp_range)
    d0 = 0.0 if exp.gravity_ff else a.d0
    data: list[dict] = [{"type": "scatter", "x": kp, "y": eps_pos_formula(act, kp, d0), "mode": "lines",
                         "name": "ε_pos, formula", "line": {"color": BLUE, "width": 2.5}}]
    if d0_ramp is not None:
        d0r = 0.0 if exp.gravity_ff else d0_ramp
        data.append({"type": "scatter", "x": kp, "y": eps_vel_formula(act, kp, loop.Kd, exp.rate, d0r),
                     "mode": "lines", "name": f"ε_vel, formula (θ̇₁ = {fmt(exp.rate)} rad/s)",
                     "line": {"color": ORANGE, "width": 2.5}})
    for pts, colour, name in ((points_pos, BLUE, "ε_pos, simulated"), (points_vel, ORANGE, "ε_vel, simulated")):
        if pts:
            x, y = np.array([p[0] for p in pts]), np.array([p[1] for p in pts])
            data.append({"type": "scatter", "x": x, "y": y, "mode": "markers", "name": name,
                         "marker": {"symbol": "circle", "size": 8, "color": "white",
                                    "line": {"color": colour, "width": 2}}})
    for value, colour in zip(current, (BLUE, ORANGE)):
        if value is not None:
            data.append({"type": "scatter", "x": [loop.Kp], "y": [value], "mode": "markers",
                         "name": "current run", "showlegend": colour == BLUE or current[0] is None,
                         "marker": {"symbol": "diamond", "size": 13, "color": RED}})
    shapes = [{"type": "line", "xref": "x", "yref": "paper", "x0": loop.Kp, "x1": loop.Kp, "y0": 0, "y1": 1,
               "line": {"color": RED, "width": 1, "dash": "dot"}}]
    ys = np.concatenate([np.asarray(d["y"], float) for d in data if d["y"] is not None])
    ys = ys[np.isfinite(ys)]
    lo = min(0.0, float(ys.min())) if ys.size else 0.0
    hi = float(ys.max()) if ys.size else 1.0
    if ys.size and ys.min() > 0:      # both errors fall like 1/K_p: straight lines on log-log axes
        yaxis = _axis("ε at the end [rad, motor side] (log)", type="log",
                      range=[math.log10(ys.min()) - 0.15, math.log10(ys.max()) + 0.15])
    else:
        yaxis = _axis("ε at the end [rad, motor side]", range=[lo - 0.05 * (hi - lo), 1.08 * hi])
    layout = {"title": f"Steady errors against K_p (K_d = {fmt(loop.Kd)}, d₀ = {fmt(d0)} N·m)",
              "xaxis": _axis("K_p [V/rad] (log)", type="log"),
              "yaxis": yaxis,
              "shapes": shapes, "margin": {"l": 70, "r": 16, "t": 92, "b": 46},
              "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}}}
    return _spec(data, layout)


def tracking_error_spec(a: Analysis, s: Simulation | None, eps_formula: float | None, title: str) -> dict:
    """ε(t) = θ*(t) − θ(t) of a simulation [rad, motor side], with the course's steady value."""
    exp = a.exp
    data: list[dict] = []
    notes: list[dict] = []
    if eps_formula is not None:
        data.append({"type": "scatter", "x": np.array([0.0, exp.duration]), "y": np.array([eps_formula] * 2),
                     "mode": "lines", "name": f"course formula: {fmt(eps_formula, unit='rad')}",
                     "line": {"color": ORANGE, "width": 2, "dash": "dash"}})
    else:
        notes.append(_note("linear model unstable: no steady error"))
    if s is not None and len(s.t):
        e = s.theta_ref - s.theta
        bound = 10.0 * max(abs(eps_formula or 0.0), float(np.max(np.abs(e[: max(2, len(e) // 2)]))), 1e-9)
        ts, es, cut = _bounded(s.t, e, bound)
        ts, es = _thin(ts, es)
        data.append({"type": "scatter", "x": ts, "y": es, "mode": "lines",
                     "name": f"simulated: {fmt(float(e[-1]), unit='rad')} at the end",
                     "line": {"color": BLUE, "width": 2.5}})
        if not s.metrics.get("stable", True) or cut:
            notes.append(_note("simulated robot: UNSTABLE", y=0.90))
    layout = {"title": title, "xaxis": _axis("t [s]", range=[0, exp.duration]),
              "yaxis": _axis("ε = θ* − θ [rad, motor side]"), "annotations": notes,
              "margin": {"l": 66, "r": 16, "t": 70, "b": 46}}
    return _spec(data, layout)

"""Figures and tables of the PID and state-space views (course I.2.3–I.2.4): pure functions of
the page's data, plain plotly dicts as in app.figures, and the computations behind them
(kept here, apart from viser, so that the tests check the very numbers that are drawn).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from app.experiments import joint_step
from app.analysis import linear
from app.control.pid_forms import PIDParallel, PIDSeries, PIDStandard, symmetric_optimum
from app.figures.common import (BLUE, GREEN, ORANGE, RED, _axis, _bounded, _complex, _note, _spec, _thin, fmt,
                                reference_trace)
from app.experiments.joint_step import Analysis, Simulation



# --- the three PID forms -----------------------------------------------------------------------
@dataclass(frozen=True)
class PIDForms:
    """The current gains in the three forms. series is None when it does not exist; `refusal`
    then says why (pid_forms' own message). standard is None without integral action."""

    parallel: PIDParallel
    standard: PIDStandard | None
    series: PIDSeries | None
    refusal: str | None


def pid_forms(a: Analysis) -> PIDForms:
    """The loop's C_y = K_p + K_i/s + K_d s (the course's PID law, derivative on θ) as the
    parallel form, converted to the standard and series forms where they exist."""
    loop = a.loop
    par = PIDParallel(Kp=loop.Kp, Ki=loop.Ki, Kd=loop.Kd)
    try:
        std = par.to_standard()
    except ValueError as exc:
        return PIDForms(par, None, None, str(exc))
    try:
        return PIDForms(par, std, std.to_series(), None)
    except ValueError as exc:
        return PIDForms(par, std, None, str(exc))


def frequency_response(form, omega: np.ndarray) -> np.ndarray:
    """D(jω) of a PID form, from its own transfer function's coefficients."""
    tf = form.transfer_function()
    num, den = np.asarray(tf.num[0][0], float), np.asarray(tf.den[0][0], float)
    s = 1j * np.asarray(omega, float)
    return np.polyval(num, s) / np.polyval(den, s)


def same_numbers(std: PIDStandard) -> PIDSeries:
    """The series form read with the standard form's numbers, k' = k, T_i' = T_i, T_d' = T_d: the
    mistake the course warns about (the forms are not the same controller)."""
    return PIDSeries(k=std.k, Ti=std.Ti, Td=std.Td)


def forms_omega(forms: PIDForms) -> np.ndarray:
    z = np.abs(forms.standard.zeros()) if forms.standard else np.array([1.0])
    z = z[np.isfinite(z) & (z > 0)]
    lo, hi = (z.min() / 100, z.max() * 100) if z.size else (1e-1, 1e3)
    return np.geomspace(lo, hi, 300)


def _db_deg(D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return 20 * np.log10(np.abs(D)), np.degrees(np.angle(D))


def pid_forms_spec(a: Analysis) -> dict:
    """|D(jω)| [dB] and arg D(jω) [deg] of the three forms of the current gains (they coincide),
    and of the series form read with the standard form's numbers (it does not)."""
    f = pid_forms(a)
    title = "PID in three forms: Bode diagram of D(jω)"
    if f.standard is None:
        return _spec([], {"title": title, "xaxis": _axis("ω [rad/s]"), "yaxis": _axis("|D| [dB]"),
                          "annotations": [_note("no integral action (K_i = 0): the standard and series "
                                                "forms need a finite T_i", y=0.5, x=0.5, xanchor="center")]})
    w = forms_omega(f)
    curves = [("standard k(1 + 1/(T_i s) + T_d s)", f.standard, {"color": BLUE, "width": 7}, 0.35),
              ("parallel K_p + K_i/s + K_d s", f.parallel, {"color": ORANGE, "width": 3, "dash": "dash"}, 1.0)]
    if f.series is not None:
        curves.append(("series k'(1 + T_i' s)(1 + T_d' s)/(T_i' s)", f.series,
                       {"color": GREEN, "width": 2.5, "dash": "dot"}, 1.0))
    if f.standard.Td > 0:
        curves.append(("series with the standard's numbers (k' = k, T_i' = T_i, T_d' = T_d)",
                       same_numbers(f.standard), {"color": RED, "width": 2, "dash": "dashdot"}, 1.0))
    data = []
    for name, form, line, opacity in curves:
        mag, ph = _db_deg(frequency_response(form, w))
        group = name.split()[0] + str(len(data))
        data.append({"type": "scatter", "x": w, "y": mag, "mode": "lines", "name": name, "legendgroup": group,
                     "line": line, "opacity": opacity, "xaxis": "x", "yaxis": "y"})
        data.append({"type": "scatter", "x": w, "y": ph, "mode": "lines", "name": name, "legendgroup": group,
                     "showlegend": False, "line": line, "opacity": opacity, "xaxis": "x2", "yaxis": "y2"})
    notes, shapes = [], []
    if f.series is None:
        notes.append(_note("no series form: its zeros are real, these are complex (T_i < 4 T_d)",
                           y=1.0, color=RED))
        notes[-1]["yref"] = "y domain"
    if f.standard.Td > 0:
        gap_db, gap_deg = same_numbers_gap(f.standard, w)
        notes.append(_note(f"same numbers, series form: off by up to {fmt(gap_db)} dB and {fmt(gap_deg)}°",
                           y=0.0, color=RED))
        notes[-1].update(yref="y domain", yanchor="bottom")
        # where the corners are (|zeros| of D, blue) and where the parameters suggest them (red)
        corners = [(float(abs(z)), BLUE) for z in f.standard.zeros()]
        corners += [(1 / f.standard.Ti, RED), (1 / f.standard.Td, RED)]
        shapes = [{"type": "line", "xref": ax, "yref": f"{ya} domain", "x0": c, "x1": c, "y0": 0, "y1": 1,
                   "line": {"color": colour, "width": 1, "dash": "dot"}}
                  for c, colour in corners for ax, ya in (("x", "y"), ("x2", "y2"))]
    layout = {
        "title": title,
        "xaxis": _axis("", type="log", anchor="y", matches="x2", showticklabels=False),
        "yaxis": _axis("|D| [dB]", domain=[0.56, 1.0]),
        "xaxis2": _axis("ω [rad/s]", type="log", anchor="y2"),
        "yaxis2": _axis("arg D [deg]", domain=[0.0, 0.44], range=[-100, 100], dtick=45),
        "annotations": notes, "shapes": shapes,
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        "margin": {"l": 62, "r": 16, "t": 110, "b": 46},
    }
    return _spec(data, layout)


def same_numbers_gap(std: PIDStandard, w: np.ndarray) -> tuple[float, float]:
    """Largest |Δ| of |D| [dB] and arg D [deg] between the standard form and the series form
    with the same numbers, over ω."""
    ratio = frequency_response(same_numbers(std), w) / frequency_response(std, w)
    return float(np.max(np.abs(20 * np.log10(np.abs(ratio))))), float(np.max(np.abs(np.degrees(np.angle(ratio)))))


def pid_forms_table(a: Analysis) -> str:
    """Markdown: the current gains in the three forms (or why a form does not exist)."""
    f = pid_forms(a)
    p = f.parallel
    rows = ["| form | gains |", "| --- | --- |",
            f"| parallel | K_p = {fmt(p.Kp)} V/rad, K_i = {fmt(p.Ki)} V/(rad·s), K_d = {fmt(p.Kd)} V·s/rad |"]
    if f.standard is not None:
        s = f.standard
        rows.append(f"| standard | k = {fmt(s.k)} V/rad, T_i = {fmt(s.Ti)} s, T_d = {fmt(s.Td)} s |")
    else:
        rows.append("| standard | — (no integral action) |")
    if f.series is not None:
        s = f.series
        rows.append(f"| series | k' = {fmt(s.k)} V/rad, T_i' = {fmt(s.Ti)} s, T_d' = {fmt(s.Td)} s |")
    else:
        rows.append("| series | — does not exist |")
    out = "\n".join(rows)
    if f.standard is not None:
        out += "\n\nZeros of D(s): " + ", ".join(_complex(z) for z in f.standard.zeros()) + " rad/s."
    if f.standard is not None and f.standard.Td > 0:
        out += (f" The parameters suggest corners at 1/T_i = {fmt(1 / f.standard.Ti)} and 1/T_d = "
                f"{fmt(1 / f.standard.Td)} rad/s: true only of a series controller.")
    if f.refusal:
        out += f"\n\n*Series form refused:* {f.refusal}."
    return out


# --- symmetric optimum -------------------------------------------------------------------------
@dataclass(frozen=True)
class SymmetricOptimum:
    """The PI of the symmetric optimum on the reduced joint Θ/V = K_v/(s(1 + T_1 s)),
    K_v = K_m/(R B_eff), T_1 = J_eff/B_eff; ω_c = 1/(a T_1), predicted margin atan((a²−1)/(2a))."""

    a: float
    Kv: float
    T1: float
    series: PIDSeries
    parallel: PIDParallel
    wc: float
    pm_deg: float


def symmetric_optimum_of(a: Analysis, factor: float) -> SymmetricOptimum:
    act, J = a.actuator, a.loop.J_eff
    Kv, T1 = act.Km / (act.R * act.B_eff), J / act.B_eff
    so = symmetric_optimum(Kv, T1, a=factor)
    pm = math.degrees(math.atan((factor**2 - 1) / (2 * factor)))
    return SymmetricOptimum(factor, Kv, T1, so, so.to_parallel(), 1 / (factor * T1), pm)


def symmetric_optimum_text(a: Analysis, so: SymmetricOptimum) -> str:
    b = a.bode
    now = f"{fmt(b.pm)}° at ω_c = {fmt(b.wcp)} rad/s" if b is not None and math.isfinite(b.pm) else "—"
    return (f"Joint model: K_v = K_m/(R B_eff) = {fmt(so.Kv)} rad/(V·s), T_1 = J_eff/B_eff = "
            f"{fmt(1000 * so.T1)} ms.\n\n"
            f"With a = {fmt(so.a)}: k' = {fmt(so.series.k)} V/rad, T_i' = a² T_1 = {fmt(1000 * so.series.Ti)} ms, "
            f"i.e. K_p = {fmt(so.parallel.Kp)} V/rad, K_i = {fmt(so.parallel.Ki)} V/(rad·s), K_d = 0; "
            f"ω_c = 1/(a T_1) = {fmt(so.wc)} rad/s, phase margin atan((a²−1)/(2a)) = {fmt(so.pm_deg)}°.\n\n"
            f"Phase margin of the current loop: {now}.")


# --- anti-windup ----------------------------------------------------------------------------------
AW_STYLE = {"none": (RED, "solid"), "clamp": (BLUE, "solid"), "backcalc": (GREEN, "dash")}
AW_NAME = {"none": "no anti-windup", "clamp": "clamping (conditional integration)",
           "backcalc": "back-calculation"}


def antiwindup_spec(a: Analysis, runs: dict[str, Simulation]) -> dict:
    """θ − θ*(0⁻) [rad] and v [V] of the same PID under saturation, one run per anti-windup."""
    exp, act = a.exp, a.actuator
    bound = 4.0 * max(abs(exp.step), 1e-9)
    data = [reference_trace(exp)]
    notes = []
    for kind, s in runs.items():
        colour, dash = AW_STYLE[kind]
        m = s.metrics
        if not m.get("stable", True):
            tag = "unstable"
        elif m.get("overshoot_pct") is not None:
            tag = f"overshoot {m['overshoot_pct']:.1f} %"
        else:
            tag = "—"
        name = f"{AW_NAME[kind]}: {tag}" + (" (the lesson's setting)" if kind == exp.antiwindup else "")
        t, y, cut = _bounded(s.t, s.theta, bound)
        t, y = _thin(t, y)
        tv, v = _thin(s.t, s.v)
        data.append({"type": "scatter", "x": t, "y": y, "mode": "lines", "name": name, "legendgroup": kind,
                     "line": {"color": colour, "width": 3 if kind == exp.antiwindup else 2, "dash": dash},
                     "xaxis": "x", "yaxis": "y"})
        data.append({"type": "scatter", "x": tv, "y": v, "mode": "lines", "name": name, "legendgroup": kind,
                     "showlegend": False, "line": {"color": colour, "width": 1.5, "dash": dash},
                     "xaxis": "x2", "yaxis": "y2"})
        if cut:
            notes.append(_note(f"{AW_NAME[kind]}: leaves the plot", y=0.98 - 0.08 * len(notes)))
    return _spec(data, _overlay_layout(f"Anti-windup: the same PID, voltage limited to ±{act.v_max:g} V",
                                       exp.duration, act.v_max, notes))


# --- state-space designs -----------------------------------------------------------------------
DESIGN_NAME = {"state_feedback": "pole placement", "observer": "observer-based", "lqr": "LQR"}
DESIGN_STYLE = {"state_feedback": (BLUE, "solid"), "observer": (ORANGE, "dash"), "lqr": (GREEN, "solid")}


@dataclass(frozen=True)
class Design:
    """One state-space design of the stepped joint on the reduced model x = [θ, θ̇]:
    K = [K₁, K₂], eig(A − B K) and, for the observer, its poles mapped back to s = ln(z)/T."""

    kind: str
    exp: joint_step.JointStep          # resolved
    loops: tuple                        # every joint's linear.JointLoop under this design
    K: np.ndarray
    poles: np.ndarray
    observer_poles: np.ndarray | None


def designs(a: Analysis) -> dict[str, Design]:
    """The three designs (pole placement, observer, LQR) at the page's slider values. The
    lesson's own design is the analysis's; placement and observer share their gains K."""
    out = {}
    resolved: dict[str, tuple] = {a.exp.controller: (a.exp, list(a.loops))}
    for kind in joint_step.STATE_SPACE:
        twin = {"state_feedback": "observer", "observer": "state_feedback"}.get(kind)
        if kind in resolved:
            exp, loops = resolved[kind]
        elif twin in resolved:
            exp, loops = replace(resolved[twin][0], controller=kind), resolved[twin][1]
        else:
            exp, loops = joint_step.resolve(replace(a.exp, controller=kind))
        resolved[kind] = (exp, loops)
        k = exp.joint
        K = np.array([loops[k].Kp, loops[k].Kd])
        obs = None
        if kind == "observer":
            ctrl = joint_step.make_joint_controller(exp, loops)
            z = np.linalg.eigvals(ctrl.Ad[k] - np.outer(ctrl.L[k], ctrl.Cd[k]))
            obs = np.sort_complex(np.log(z.astype(complex)) / exp.period)
        out[kind] = Design(kind, exp, tuple(loops), K, linear.closed_loop_poles(loops[k]), obs)
    return out


def _zw(p: np.ndarray) -> str:
    p = p[np.argmax(p.imag)] if np.any(p.imag != 0) else p[np.argmax(p.real)]
    return f"ζ = {fmt(-p.real / abs(p))}" if abs(p) > 0 else ""


def pole_map_spec(ds: dict[str, Design]) -> dict:
    data = []
    pts = []
    for kind, d in ds.items():
        colour, _ = DESIGN_STYLE[kind]
        z = d.poles
        pts.append(z)
        data.append({"type": "scatter", "x": z.real, "y": z.imag, "mode": "markers",
                     "name": f"{DESIGN_NAME[kind]} (K₁ = {fmt(d.K[0])}, K₂ = {fmt(d.K[1])}): {_zw(z)}",
                     "marker": {"symbol": "x", "size": 14 if kind != "observer" else 11, "color": colour,
                                "line": {"width": 1.5, "color": colour}},
                     "hovertemplate": "s = %{x:.4g} %{y:+.4g}j<extra>" + DESIGN_NAME[kind] + "</extra>"})
        if d.observer_poles is not None:
            o = d.observer_poles
            pts.append(o)
            data.append({"type": "scatter", "x": o.real, "y": o.imag, "mode": "markers",
                         "name": "observer poles ln(z)/T", "marker": {"symbol": "circle-open", "size": 11,
                                                                       "color": colour, "line": {"width": 2}},
                         "hovertemplate": "s = %{x:.4g} %{y:+.4g}j<extra>observer</extra>"})
    allp = np.concatenate(pts)
    R = 1.2 * max(float(np.max(-allp.real)), float(np.max(np.abs(allp.imag))), 1e-6)
    I = max(1.25 * float(np.max(np.abs(allp.imag))), 0.15 * R)
    layout = {
        "title": "Closed-loop poles of the three designs",
        "xaxis": _axis("Re s [rad/s]", range=[-R, 0.15 * R]),
        "yaxis": _axis("Im s [rad/s]", range=[-I, I]),
        "shapes": [{"type": "line", "xref": "x", "yref": "paper", "x0": 0, "x1": 0, "y0": 0, "y1": 1,
                    "line": {"color": "#495057", "width": 1.2}},
                   {"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": 0, "y1": 0,
                    "line": {"color": "#ced4da", "width": 1}}],
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        "margin": {"l": 62, "r": 16, "t": 110, "b": 46},
    }
    return _spec(data, layout)


def state_space_spec(a: Analysis, ds: dict[str, Design], runs: dict[str, Simulation]) -> dict:
    """θ − θ*(0⁻) [rad] and v [V] of the simulated robot under each design."""
    exp, act = a.exp, a.actuator
    bound = 4.0 * max(abs(exp.step), 1e-9)
    data = [reference_trace(exp)]
    notes = []
    for kind, s in runs.items():
        colour, dash = DESIGN_STYLE[kind]
        m = s.metrics
        tag = "unstable" if not m.get("stable", True) else (
            f"overshoot {m['overshoot_pct']:.1f} %" if m.get("overshoot_pct") is not None else "—")
        name = f"{DESIGN_NAME[kind]}: {tag}" + (" (the lesson's controller)" if kind == exp.controller else "")
        t, y, cut = _bounded(s.t, s.theta, bound)
        t, y = _thin(t, y)
        tv, v = _thin(s.t, s.v)
        data.append({"type": "scatter", "x": t, "y": y, "mode": "lines", "name": name, "legendgroup": kind,
                     "line": {"color": colour, "width": 2.5, "dash": dash}, "xaxis": "x", "yaxis": "y"})
        data.append({"type": "scatter", "x": tv, "y": v, "mode": "lines", "name": name, "legendgroup": kind,
                     "showlegend": False, "line": {"color": colour, "width": 1.5, "dash": dash},
                     "xaxis": "x2", "yaxis": "y2"})
        if cut or not m.get("stable", True):
            notes.append(_note(f"{DESIGN_NAME[kind]}: UNSTABLE", y=0.98 - 0.08 * len(notes)))
    return _spec(data, _overlay_layout(f"Three state-space designs, step of joint {exp.joint + 1}",
                                       exp.duration, act.v_max, notes))


def _overlay_layout(title: str, duration: float, v_max: float, notes: list) -> dict:
    """Responses on top, voltages below with the ±v_max limits dotted: the overlay charts."""
    shapes = [{"type": "line", "xref": "x2 domain", "yref": "y2", "x0": 0, "x1": 1, "y0": lim, "y1": lim,
               "line": {"color": RED, "width": 1, "dash": "dot"}} for lim in (v_max, -v_max)]
    return {
        "title": title,
        "xaxis": _axis("", anchor="y", matches="x2", showticklabels=False, range=[0, duration]),
        "yaxis": _axis("θ − θ*(0⁻) [rad]", domain=[0.36, 1.0]),
        "xaxis2": _axis("t [s]", anchor="y2", range=[0, duration]),
        "yaxis2": _axis("v [V]", domain=[0.0, 0.26], range=[-1.25 * v_max, 1.25 * v_max], nticks=5),
        "shapes": shapes, "annotations": notes,
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        "margin": {"l": 62, "r": 16, "t": 118, "b": 46},
    }

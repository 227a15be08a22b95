"""Figures and tables of the page: pure functions of the page's data (app.ui.model) → plotly
figures / Markdown. No viser here.

Figures are built as plain dicts and wrapped without plotly's validation
(go.Figure(spec, _validate=False): ~0.5 ms instead of ~8 ms a figure, the same JSON); the unit
tests validate every figure once with plotly's own checks. Every axis says its quantity and
unit. Nothing undefined is drawn as NaN: an unstable loop is said so in words on the figure,
and a diverging curve is cut where it leaves the plot.
"""
from __future__ import annotations

import base64
import json
import math

import numpy as np
import plotly.graph_objects as go

from app.analysis import linear
from app.lessons import QUANTITIES, Lesson, markdown_with_mathml
from app.ui.model import Analysis, Simulation, given_unmet, quantity

BLUE, ORANGE, GREY, RED, GREEN = "#1f5fbf", "#e8590c", "#868e96", "#d6336c", "#2b8a3e"
FONT = {"family": "Inter, Segoe UI, Helvetica, Arial, sans-serif", "size": 13, "color": "#222"}
_TEMPLATE = {"layout": {"colorway": [BLUE, ORANGE, GREEN, RED, GREY], "hovermode": "closest"}}
_AXIS = {"showgrid": True, "gridcolor": "#e9ecef", "zeroline": False, "linecolor": "#adb5bd",
         "showline": True, "ticks": "outside", "tickcolor": "#adb5bd", "automargin": True}
MAX_POINTS = 500      # samples per drawn curve (the JSON travels on every update)


def _spec(data: list[dict], layout: dict) -> dict:
    base = {"template": _TEMPLATE, "font": FONT, "paper_bgcolor": "white", "plot_bgcolor": "white",
            "margin": {"l": 60, "r": 16, "t": 48, "b": 48},
            "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 12},
                       "bgcolor": "rgba(255,255,255,0.8)"}}
    base.update(layout)
    base["title"] = {"text": layout.get("title", ""), "x": 0.0, "xanchor": "left", "y": 0.985,
                     "yanchor": "top", "font": {"size": 15}}
    return {"data": data, "layout": base}


def figure(spec: dict) -> go.Figure:
    """A plotly Figure of a spec (not validated: the tests validate every kind once)."""
    return go.Figure(spec, _validate=False)


def _encode(o):
    if isinstance(o, np.ndarray):
        if o.dtype.kind in "fiu":
            return {"dtype": "f8", "bdata": base64.b64encode(np.ascontiguousarray(o, dtype="<f8")).decode()}
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"cannot encode {type(o).__name__}")


def to_json(spec: dict) -> str:
    """The JSON plotly.js draws (arrays as base64 typed arrays, as plotly.py writes them), an
    order of magnitude faster than go.Figure(...).to_json(). NaN or ∞ raise ValueError."""
    return json.dumps(spec, default=_encode, separators=(",", ":"), allow_nan=False, ensure_ascii=False)


def _axis(title: str, **kw) -> dict:
    return {**_AXIS, "title": {"text": title, "standoff": 6}, **kw}


def _note(text: str, y: float = 0.98, color: str = RED, x: float = 0.99, xanchor: str = "right") -> dict:
    return {"text": text, "xref": "paper", "yref": "paper", "x": x, "y": y, "xanchor": xanchor,
            "yanchor": "top", "showarrow": False, "font": {"size": 13, "color": color},
            "bgcolor": "rgba(255,255,255,0.85)"}


def _thin(x: np.ndarray, *ys: np.ndarray, n: int = MAX_POINTS) -> list[np.ndarray]:
    """[x, *ys] at the samples worth drawing: all of them when there are at most n; else, in
    each of n / (2 len(ys)) runs of consecutive samples, the one where each y is smallest and
    the one where it is largest, and the first and last samples. Every point drawn is a
    computed sample and every peak, overshoot and spike is drawn exactly (a stride would step
    over a one-sample spike); a run spans ~2 px of a chart, so the line looks the same as with
    every sample."""
    m = len(x)
    if m <= n:
        return [x, *ys]
    runs = max(1, n // (2 * max(1, len(ys))))
    size = math.ceil(m / runs)
    starts = np.arange(runs) * size
    picked = [np.array([0, m - 1])]
    for y in ys or (x,):
        blocks = np.pad(np.asarray(y, dtype=float), (0, runs * size - m), mode="edge").reshape(runs, size)
        picked += [starts + blocks.argmin(axis=1), starts + blocks.argmax(axis=1)]
    idx = np.unique(np.minimum(np.concatenate(picked), m - 1))
    return [np.asarray(a)[idx] for a in (x, *ys)]


def reference_trace(exp) -> dict:
    """The step θ* − θ*(0⁻) over the run, dotted grey, on the first axes."""
    return {"type": "scatter", "x": np.array([0.0, 0.0, exp.duration]), "y": np.array([0.0, exp.step, exp.step]),
            "mode": "lines", "name": "reference θ*", "line": {"color": GREY, "width": 1.5, "dash": "dot"},
            "xaxis": "x", "yaxis": "y"}


def _bounded(t: np.ndarray, y: np.ndarray, bound: float) -> tuple[np.ndarray, np.ndarray, bool]:
    """The prefix of (t, y) that is finite and within ±bound; True if something was cut."""
    bad = ~np.isfinite(y) | (np.abs(y) > bound)
    if not bad.any():
        return t, y, False
    k = int(np.argmax(bad))
    return t[:k], y[:k], True


def fmt(x: float | None, digits: int = 3, unit: str = "") -> str:
    """3 significant digits; None → "—", ∞ → "not reached"."""
    if x is None:
        return "—"
    if isinstance(x, float) and math.isinf(x):
        return "not reached"
    s = f"{x:.{digits}g}"
    if "e" in s:
        mant, exp = s.split("e")
        s = f"{mant}×10{str(int(exp)).translate(_SUPERSCRIPT)}"
    return f"{s} {unit}".rstrip().replace("-", "−")


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _complex(p: complex) -> str:
    if abs(p.imag) < 1e-9 * max(1.0, abs(p)):
        return fmt(p.real)
    return f"{fmt(p.real)} {'+' if p.imag > 0 else '−'} {fmt(abs(p.imag))}j"


# --- step response ---------------------------------------------------------------------------
def step_response_spec(a: Analysis, s: Simulation | None, stale: bool = False) -> dict:
    """θ − θ*(0⁻) of the stepped joint [rad, motor side] against t [s]: the simulated robot
    (solid) over the linear model's prediction (dashed) and the reference; below, the
    armature voltage with the drive's limit. stale=True: s belongs to earlier slider values
    (drawn in grey while the new simulation runs)."""
    exp, act = a.exp, a.actuator
    k = exp.joint
    step = exp.step
    bound = 4.0 * max(abs(step), abs(a.eps_pos or 0.0), 1e-9)
    data: list[dict] = []
    notes: list[dict] = []
    data.append(reference_trace(exp))
    tp, yp, cut = _bounded(a.t, a.theta, bound)
    tp, yp = _thin(tp, yp)
    data.append({"type": "scatter", "x": tp, "y": yp, "mode": "lines", "name": "linear model",
                 "line": {"color": ORANGE, "width": 2.5, "dash": "dash"}, "xaxis": "x", "yaxis": "y"})
    if not a.stable:
        notes.append(_note("linear model: UNSTABLE (Routh)" + (" — it diverges" if cut else "")))
    if s is not None and len(s.t):
        ts, ys, cut_s = _bounded(s.t, s.theta, bound)
        ts_v, vs = _thin(s.t, s.v)
        ts, ys = _thin(ts, ys)
        colour = "#adb5bd" if stale else BLUE
        name = "simulated robot (previous values)" if stale else "simulated robot"
        data.append({"type": "scatter", "x": ts, "y": ys, "mode": "lines", "name": name,
                     "line": {"color": colour, "width": 2.5}, "xaxis": "x", "yaxis": "y"})
        data.append({"type": "scatter", "x": ts_v, "y": vs, "mode": "lines", "name": "voltage v",
                     "showlegend": False, "line": {"color": colour, "width": 1.8}, "xaxis": "x2", "yaxis": "y2"})
        if not stale:
            m = s.metrics
            if not m.get("stable", True):
                notes.append(_note("simulated robot: UNSTABLE — " + (s.result.reason or "it diverges"),
                                   y=0.90 if notes else 0.98))
            elif m.get("saturated"):
                notes.append(_note(f"the drive saturated for {1000 * m['saturated_time']:.0f} ms: "
                                   f"the linear model does not hold there", y=0.90 if notes else 0.98,
                                   color=ORANGE))
    elif s is not None:
        notes.append(_note("simulated robot: UNSTABLE before the step — " + (s.result.reason or ""),
                           y=0.90 if notes else 0.98))
    if a.eps_pos and abs(a.eps_pos) > 0.005 * abs(step):
        notes.append(_note(f"ε_pos (linear) = {fmt(a.eps_pos, unit='rad')}", y=0.03, color=ORANGE,
                           x=0.99))
        notes[-1]["yanchor"] = "bottom"
        notes[-1]["yref"] = "y domain"
    shapes = [
        {"type": "line", "xref": "x2 domain", "yref": "y2", "x0": 0, "x1": 1, "y0": lim, "y1": lim,
         "line": {"color": RED, "width": 1, "dash": "dot"}} for lim in (act.v_max, -act.v_max)]
    notes.append({"text": f"±v_max = {act.v_max:g} V", "xref": "x2 domain", "yref": "y2", "x": 1.0,
                  "y": act.v_max, "xanchor": "right", "yanchor": "bottom", "showarrow": False,
                  "font": {"size": 11, "color": RED}})
    layout = {
        "title": f"Step response of joint {k + 1} (motor side)",
        "xaxis": _axis("", anchor="y", matches="x2", showticklabels=False, range=[0, exp.duration]),
        "yaxis": _axis("θ − θ*(0⁻) [rad]", domain=[0.36, 1.0]),
        "xaxis2": _axis("t [s]", anchor="y2", range=[0, exp.duration]),
        "yaxis2": _axis("v [V]", domain=[0.0, 0.26],
                        range=[-1.25 * act.v_max, 1.25 * act.v_max], nticks=5),
        "shapes": shapes, "annotations": notes,
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 12}},
        "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    return _spec(data, layout)


# --- root locus ------------------------------------------------------------------------------
_GAIN_TEXT = {"Kp": ("K_p", "V/rad"), "Kd": ("K_d", "V·s/rad"), "Ki": ("K_i", "V/(rad·s)")}


def root_locus_spec(a: Analysis, gain: str) -> dict:
    """Closed-loop poles as `gain` goes from 0 to ∞ (the other gains as set), the current poles
    (= linear.closed_loop_poles) marked with red crosses, the jω axis, its crossings."""
    rl = a.locus(gain)
    loop = a.loop
    data: list[dict] = []
    for j in range(rl.loci.shape[1]):
        z = rl.loci[:, j]
        data.append({"type": "scatter", "x": z.real, "y": z.imag, "mode": "lines", "name": "locus",
                     "legendgroup": "locus", "showlegend": j == 0, "line": {"color": BLUE, "width": 2},
                     "customdata": rl.gains, "hovertemplate": f"{_GAIN_TEXT[gain][0]} = %{{customdata:.3g}}"
                                                              "<br>s = %{x:.3g} %{y:+.3g}j<extra></extra>"})
    data.append({"type": "scatter", "x": rl.start.real, "y": rl.start.imag, "mode": "markers",
                 "name": f"{_GAIN_TEXT[gain][0]} = 0", "marker": {"symbol": "x-thin", "size": 11,
                                                                   "color": GREY, "line": {"width": 2, "color": GREY}}})
    if rl.ends.size:
        data.append({"type": "scatter", "x": rl.ends.real, "y": rl.ends.imag, "mode": "markers",
                     "name": "zeros (ends)", "marker": {"symbol": "circle-open", "size": 10, "color": GREY,
                                                        "line": {"width": 2}}})
    cross = [(k, w) for k, w in rl.crossings if w > 0]
    if cross:
        data.append({"type": "scatter", "x": np.zeros(2 * len(cross)),
                     "y": np.array([s * w for _, w in cross for s in (1, -1)]), "mode": "markers",
                     "name": "jω crossing", "marker": {"symbol": "diamond", "size": 9, "color": RED},
                     "customdata": np.array([k for k, _ in cross for _ in (1, 2)]),
                     "hovertemplate": f"{_GAIN_TEXT[gain][0]} = %{{customdata:.3g}}<extra>stability limit</extra>"})
    poles = a.poles
    data.append({"type": "scatter", "x": poles.real, "y": poles.imag, "mode": "markers",
                 "name": "current poles", "marker": {"symbol": "x", "size": 14, "color": RED,
                                                     "line": {"width": 1.5, "color": "white"}},
                 "hovertemplate": "s = %{x:.4g} %{y:+.4g}j<extra>current pole</extra>"})
    pts = np.concatenate([poles, rl.start, rl.ends, [1j * w for _, w in cross]])
    R = 1.35 * max(float(np.max(np.abs(pts))) if pts.size else 1.0, 1e-6)
    notes = []
    if not a.stable:
        notes.append(_note("current setting: UNSTABLE (a pole in the right half plane)"))
    others = ", ".join(f"{_GAIN_TEXT[g][0]} = {fmt(getattr(loop, g))}" for g in ("Kp", "Kd", "Ki")
                       if g != gain and (g != "Ki" or loop.structure in ("pid", "pid_error")))
    layout = {
        "title": f"Root locus against {_GAIN_TEXT[gain][0]} ({others})",
        "xaxis": _axis("Re s [rad/s]", range=[-R, 0.3 * R], zeroline=False),
        "yaxis": _axis("Im s [rad/s]", range=[-0.75 * R, 0.75 * R], scaleanchor="x", scaleratio=1),
        "shapes": [
            {"type": "rect", "xref": "x", "yref": "paper", "x0": 0, "x1": 10 * R, "y0": 0, "y1": 1,
             "fillcolor": "rgba(214,51,108,0.06)", "line": {"width": 0}, "layer": "below"},
            {"type": "line", "xref": "x", "yref": "paper", "x0": 0, "x1": 0, "y0": 0, "y1": 1,
             "line": {"color": "#495057", "width": 1.2}},
            {"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": 0, "y1": 0,
             "line": {"color": "#ced4da", "width": 1}},
        ],
        "annotations": notes + [_note("jω axis · right: unstable", y=0.02, color=GREY, x=0.99)],
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 12}},
        "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    layout["annotations"][-1]["yanchor"] = "bottom"
    return _spec(data, layout)


# --- Bode ------------------------------------------------------------------------------------
def bode_spec(a: Analysis) -> dict:
    """|L(jω)| [dB] and arg L(jω) [deg] of the open loop L = C_y P (broken at the plant
    input), with the gain and phase margins marked where they are read."""
    b = a.bode
    if b is None:
        return _spec([], {"title": "Bode diagram of the open loop",
                            "xaxis": _axis("ω [rad/s]"), "yaxis": _axis("|L| [dB]"),
                            "annotations": [_note("no loop: K_p = K_d = K_i = 0", y=0.5, x=0.5,
                                                  xanchor="center")]})
    w, mag, ph = _thin(b.omega, b.mag_db, b.phase_deg, n=300)
    data = [
        {"type": "scatter", "x": w, "y": mag, "mode": "lines", "name": "|L(jω)|", "showlegend": False,
         "line": {"color": BLUE, "width": 2.5}, "xaxis": "x", "yaxis": "y"},
        {"type": "scatter", "x": w, "y": ph, "mode": "lines", "name": "arg L(jω)", "showlegend": False,
         "line": {"color": BLUE, "width": 2.5}, "xaxis": "x2", "yaxis": "y2"},
    ]
    shapes = [
        {"type": "line", "xref": "x domain", "yref": "y", "x0": 0, "x1": 1, "y0": 0, "y1": 0,
         "line": {"color": "#495057", "width": 1, "dash": "dot"}},
        {"type": "line", "xref": "x2 domain", "yref": "y2", "x0": 0, "x1": 1, "y0": -180, "y1": -180,
         "line": {"color": "#495057", "width": 1, "dash": "dot"}},
    ]
    notes = []
    if math.isfinite(b.wcp):
        ph_c = float(np.interp(math.log(b.wcp), np.log(b.omega), b.phase_deg))
        shapes += [{"type": "line", "xref": ax, "yref": f"{ya} domain", "x0": b.wcp, "x1": b.wcp, "y0": 0,
                    "y1": 1, "line": {"color": GREEN, "width": 1.2, "dash": "dash"}}
                   for ax, ya in (("x", "y"), ("x2", "y2"))]
        data.append({"type": "scatter", "x": [b.wcp, b.wcp], "y": [-180.0, ph_c], "mode": "lines+markers",
                     "name": "phase margin", "showlegend": False, "xaxis": "x2", "yaxis": "y2",
                     "line": {"color": GREEN, "width": 3}, "marker": {"size": 6, "color": GREEN}})
        pm_text = f"phase margin {fmt(b.pm)}° at ω = {fmt(b.wcp)} rad/s"
    else:
        pm_text = "phase margin ∞ (|L| never crosses 0 dB)"
    if math.isfinite(b.wcg):
        mag_c = float(np.interp(math.log(b.wcg), np.log(b.omega), b.mag_db))
        shapes += [{"type": "line", "xref": ax, "yref": f"{ya} domain", "x0": b.wcg, "x1": b.wcg, "y0": 0,
                    "y1": 1, "line": {"color": ORANGE, "width": 1.2, "dash": "dash"}}
                   for ax, ya in (("x", "y"), ("x2", "y2"))]
        data.append({"type": "scatter", "x": [b.wcg, b.wcg], "y": [0.0, mag_c], "mode": "lines+markers",
                     "name": "gain margin", "showlegend": False, "xaxis": "x", "yaxis": "y",
                     "line": {"color": ORANGE, "width": 3}, "marker": {"size": 6, "color": ORANGE}})
        gm_text = f"gain margin {fmt(20 * math.log10(b.gm))} dB at ω = {fmt(b.wcg)} rad/s"
    else:
        gm_text = "gain margin ∞ (the phase never reaches −180°)"
    notes.append(_note(pm_text, y=1.0, color=GREEN, x=0.0, xanchor="left"))
    notes[-1]["yref"] = "y2 domain"
    notes.append(_note(gm_text, y=1.0, color=ORANGE, x=0.0, xanchor="left"))
    notes[-1]["yref"] = "y domain"
    if not a.stable:
        notes.append(_note("closed loop UNSTABLE", y=0.78))
    lo, hi = float(np.min(ph)), float(np.max(ph))
    layout = {
        "title": "Bode diagram of the open loop L(jω)",
        "xaxis": _axis("", type="log", anchor="y", matches="x2", showticklabels=False),
        "yaxis": _axis("|L| [dB]", domain=[0.54, 1.0]),
        "xaxis2": _axis("ω [rad/s]", type="log", anchor="y2"),
        "yaxis2": _axis("arg L [deg]", domain=[0.0, 0.44], range=[min(lo, -190) - 10, max(hi, -80) + 10],
                        dtick=45),
        "shapes": shapes, "annotations": notes,
        "margin": {"l": 62, "r": 16, "t": 40, "b": 46},
    }
    return _spec(data, layout)


def placeholder_spec(title: str) -> dict:
    return _spec([], {"title": title, "xaxis": _axis(""), "yaxis": _axis(""),
                        "annotations": [_note("computing…", y=0.5, x=0.5, xanchor="center", color=GREY)]})


def step_response(a: Analysis, s: Simulation | None, stale: bool = False) -> go.Figure:
    return figure(step_response_spec(a, s, stale))


def root_locus(a: Analysis, gain: str) -> go.Figure:
    return figure(root_locus_spec(a, gain))


def bode(a: Analysis) -> go.Figure:
    return figure(bode_spec(a))


def placeholder(title: str) -> go.Figure:
    return figure(placeholder_spec(title))


# --- tables ----------------------------------------------------------------------------------
_SYM = {key: markdown_with_mathml(tex) for key, tex in {
    "zeta": r"$\zeta$", "wn": r"$\omega_n$", "eps": r"$\varepsilon_{\mathrm{pos}}$",
    "jeff": r"$J_{\mathrm{eff}}$"}.items()}


def pct(x: float | None, unit: str = "") -> str:
    """An overshoot in percent: below 0.005 % it is the step metric's rounding, shown as 0."""
    return fmt(0.0 if x is not None and math.isfinite(x) and abs(x) < 5e-3 else x, unit=unit)


def readout(a: Analysis, s: Simulation | None) -> str:
    """Markdown table: ζ, ω_n, overshoot, settling time, ε_pos — linear model vs simulated."""
    m = a.metrics
    sm = s.metrics if s is not None else None
    pending = "…" if s is None else "—"

    def sim(key: str, scale: float = 1.0, unit: str = "") -> str:
        if sm is None:
            return pending
        if not sm.get("stable", True):
            return "unstable"
        v = sm.get(key)
        return (pct if key == "overshoot_pct" else fmt)(None if v is None else scale * v, unit=unit)

    zw = a.zeta_wn
    eps_sim = sim("final_error")
    zeta = fmt(zw[0]) if zw else "—"
    if zw is None and a.stable and a.poles.size > 2:
        zeta = f"— (first-order dominant: real pole at {fmt(linear.dominant_pole(a.loop).real)} rad/s)"
    rows = [
        ("", "linear model", "simulated robot"),
        ("---", "---", "---"),
        (_SYM["zeta"], zeta, "—"),
        (f"{_SYM['wn']} [rad/s]", fmt(zw[1]) if zw else "—", "—"),
        ("overshoot [%]", pct(m.overshoot_pct) if a.stable else "unstable", sim("overshoot_pct")),
        ("settling time, 2 % [s]", fmt(m.settling_time) if a.stable else "unstable", sim("settling_time")),
        (f"{_SYM['eps']} [rad]", fmt(a.eps_pos) if a.eps_pos is not None else "unstable", eps_sim),
        ("peak voltage [V]", "—", sim("peak_voltage")),
    ]
    table = "\n".join(f"| {a_} | {b_} | {c_} |" for a_, b_, c_ in rows)
    poles = ", ".join(_complex(p) for p in a.poles)
    lines = [table, "", f"Closed-loop poles: {poles} rad/s."]
    if not a.stable:
        lines.append("**The linear model is unstable** for these gains.")
    lines.append(f"Load on the joint at the target: d₀ = {fmt(a.d0)} N·m (gravity); simulated "
                 f"ε is θ* − θ at the end of the run.")
    return "\n".join(lines)


def j_eff_note(a: Analysis, scale: float = 1.0, unit: str = "kg·m²") -> str:
    """The true range of J_eff(q) over the joint's travel, in the slider's units."""
    j = a.j_eff
    return (f"True {_SYM['jeff']}(q) over the joint ranges: {fmt(j.min / scale)} … {fmt(j.worst / scale)} "
            f"(mean {fmt(j.mean / scale)}) {unit}; 1/r = {fmt(1 / a.actuator.r)}.")


def exercises(lesson: Lesson, a: Analysis, s: Simulation | None,
              values: dict[str, float]) -> list[tuple[str, bool]]:
    """Per exercise: Markdown (the question and where the current run stands) and whether the
    run meets it."""
    out = []
    for i, ex in enumerate(lesson.exercises, 1):
        q = ex.check.quantity
        label, unit, phase = QUANTITIES[q]
        missing = given_unmet(lesson, ex.given, values)
        ok = False
        value = quantity(q, a, s)
        shown = fmt(value, unit=unit)
        if missing:
            need = ", ".join(f"{lesson.slider(n).symbol} = {fmt(dict(ex.given)[n] / lesson.slider(n).scale)}"
                             for n in missing)
            state = f"○ First set {need}."
        elif phase == "sim" and s is None:
            state = "… waiting for the simulation"
        elif ex.check.passes(value):
            ok = True
            state = f'<span style="color:{GREEN}">**✓ Done:**</span> {label} = {shown}.'
        else:
            state = f"○ Not yet: {label} = {shown}; wanted {ex.check.describe()} {unit}".rstrip() + "."
        out.append((f"**Exercise {i}.** {ex.question}\n\n{state}", ok))
    return out

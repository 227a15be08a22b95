"""Bode diagrams: a joint's open loop with its margins, the motor's two models, the PID's three
forms (and the series form misread with the standard form's numbers)."""
from __future__ import annotations

import math

import numpy as np

from app.analysis import linear
from app.analysis.joint_loop import ReductionCheck
from app.analysis.motor_models import MotorComparison
from app.control.pid_forms import PIDSeries, PIDStandard
from app.figures.common import BLUE, GREEN, GREY, ORANGE, RED, _axis, _note, _spec, _thin, figure, fmt
from app.figures.data import PDLead, PIDForms


def _phase_at(b: linear.BodeData, w: float) -> float:
    return float(np.interp(math.log(w), np.log(b.omega), b.phase_deg))


def bode_spec(b: linear.BodeData | None, stable: bool) -> dict:
    """|L(jω)| [dB] and arg L(jω) [deg] of the open loop L = C_y P (broken at the plant
    input), with the gain and phase margins marked where they are read; b None: no loop.
    stable: whether the closed loop is."""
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
        ph_c = _phase_at(b, b.wcp)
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
    if not stable:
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


def bode(b: linear.BodeData | None, stable: bool):
    return figure(bode_spec(b, stable))


def pd_lead_spec(p: PDLead) -> dict:
    """|L| and arg L of the loop with K_p alone (grey) and with the PD (blue), the PD's own phase
    lead arg D_PD (orange, dotted), each crossover and phase margin marked: the derivative lifts
    the phase near the critical point, where the margin is read."""
    data: list[dict] = []
    shapes, notes = [], []
    for b, name, colour, dash in ((p.p_only, "K_p alone", GREY, "dash"), (p.pd, "PD", BLUE, "solid")):
        w, mag, ph = _thin(b.omega, b.mag_db, b.phase_deg, n=300)
        for y, ax, show in ((mag, "y", True), (ph, "y2", False)):
            data.append({"type": "scatter", "x": w, "y": y, "mode": "lines", "name": f"L(jω), {name}",
                         "legendgroup": name, "showlegend": show, "line": {"color": colour, "width": 2.4, "dash": dash},
                         "xaxis": "x" if ax == "y" else "x2", "yaxis": ax})
        if math.isfinite(b.wcp):
            shapes += [{"type": "line", "xref": ax, "yref": f"{ya} domain", "x0": b.wcp, "x1": b.wcp, "y0": 0,
                        "y1": 1, "line": {"color": colour, "width": 1.2, "dash": "dot"}}
                       for ax, ya in (("x", "y"), ("x2", "y2"))]
            data.append({"type": "scatter", "x": [b.wcp, b.wcp], "y": [-180.0, _phase_at(b, b.wcp)],
                         "mode": "lines+markers", "name": f"phase margin, {name}", "showlegend": False,
                         "xaxis": "x2", "yaxis": "y2", "line": {"color": colour, "width": 3}, "marker": {"size": 6}})
    w, lead = _thin(p.pd.omega, p.lead_deg, n=300)
    data.append({"type": "scatter", "x": w, "y": lead - 180.0, "mode": "lines", "name": "arg D_PD − 180° (the lead)",
                 "line": {"color": ORANGE, "width": 2, "dash": "dot"}, "xaxis": "x2", "yaxis": "y2"})
    pm = lambda b: f"{fmt(b.pm)}° at {fmt(b.wcp)} rad/s" if math.isfinite(b.wcp) else "∞"  # noqa: E731
    text = f"phase margin: K_p alone {pm(p.p_only)} · PD {pm(p.pd)}"
    if math.isfinite(p.pd.wcp):
        lead_c = float(np.interp(math.log(p.pd.wcp), np.log(p.pd.omega), p.lead_deg))
        text += f"<br>lead of D_PD at the PD's crossover: {fmt(lead_c)}°"
    notes.append(_note(text, y=1.0, color=BLUE, x=1.0, xanchor="right"))     # the empty top right of |L|
    notes[-1]["yref"] = "y domain"
    shapes.append({"type": "line", "xref": "x2 domain", "yref": "y2", "x0": 0, "x1": 1, "y0": -180, "y1": -180,
                   "line": {"color": "#495057", "width": 1, "dash": "dot"}})
    shapes.append({"type": "line", "xref": "x domain", "yref": "y", "x0": 0, "x1": 1, "y0": 0, "y1": 0,
                   "line": {"color": "#495057", "width": 1, "dash": "dot"}})
    td = p.Kd / p.Kp if p.Kp else 0.0
    title = f"PD in frequency: D_PD = K_p(1 + T_d s), T_d = {fmt(td)} s" + (f", τ = {fmt(p.tau)} s" if p.tau else "")
    layout = {
        "title": title,
        "xaxis": _axis("", type="log", anchor="y", matches="x2", showticklabels=False),
        "yaxis": _axis("|L| [dB]", domain=[0.56, 1.0]),
        "xaxis2": _axis("ω [rad/s]", type="log", anchor="y2"),
        "yaxis2": _axis("arg [deg]", domain=[0.0, 0.44], range=[-200, -70], dtick=30),
        "shapes": shapes, "annotations": notes,
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 12}},
        "margin": {"l": 62, "r": 16, "t": 76, "b": 46},
    }
    return _spec(data, layout)


# --- the motor: full model against the reduced one -------------------------------------------
def motor_bode_spec(c: MotorComparison, chk: ReductionCheck) -> dict:
    """|Θ_m/V| [dB] and arg Θ_m/V [deg] of both models (c), with the motor's poles (electrical and
    mechanical, from joint_loop.reduction_check: chk) marked where they act."""
    w = c.omega
    data = []
    for y, ax, show in ((c.mag_full_db, "y", True), (c.phase_full_deg, "y2", False)):
        data.append({"type": "scatter", "x": w, "y": y, "mode": "lines", "name": "full model (R, L)",
                     "legendgroup": "full", "showlegend": show, "line": {"color": BLUE, "width": 2.5},
                     "xaxis": "x" if ax == "y" else "x2", "yaxis": ax})
    for y, ax, show in ((c.mag_reduced_db, "y", True), (c.phase_reduced_deg, "y2", False)):
        data.append({"type": "scatter", "x": w, "y": y, "mode": "lines", "name": "reduced model",
                     "legendgroup": "red", "showlegend": show,
                     "line": {"color": ORANGE, "width": 2.5, "dash": "dash"},
                     "xaxis": "x" if ax == "y" else "x2", "yaxis": ax})
    shapes, notes = [], []
    marks = ([(abs(chk.mechanical_pole), "mechanical pole", GREEN), (abs(chk.electrical_pole), "electrical pole", RED)]
             if chk.pole_ratio < 1.0 else [(abs(chk.electrical_pole), "complex pole pair |p|", RED)])
    for i, (wp, label, colour) in enumerate(marks):
        shapes += [{"type": "line", "xref": ax, "yref": f"{ya} domain", "x0": wp, "x1": wp, "y0": 0, "y1": 1,
                    "line": {"color": colour, "width": 1.2, "dash": "dash"}} for ax, ya in (("x", "y"), ("x2", "y2"))]
        notes.append({"text": f"{label} {fmt(wp)} rad/s", "xref": "x", "yref": "y domain", "x": math.log10(wp),
                      "y": 0.04 + 0.14 * i, "xanchor": "left", "yanchor": "bottom", "showarrow": False,
                      "font": {"size": 11, "color": colour}, "bgcolor": "rgba(255,255,255,0.8)"})
    lo = float(min(np.min(c.phase_full_deg), np.min(c.phase_reduced_deg)))
    layout = {
        "title": "Bode diagram of the motor, Θ_m/V",
        "xaxis": _axis("", type="log", anchor="y", matches="x2", showticklabels=False),
        "yaxis": _axis("|Θ_m/V| [dB]", domain=[0.54, 1.0]),
        "xaxis2": _axis("ω [rad/s]", type="log", anchor="y2"),
        "yaxis2": _axis("arg [deg]", domain=[0.0, 0.44], range=[min(lo, -270) - 10, -80], dtick=45),
        "shapes": shapes, "annotations": notes, "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    return _spec(data, layout)


# --- the PID in three forms ---------------------------------------------------------------------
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


def pid_forms_spec(f: PIDForms) -> dict:
    """|D(jω)| [dB] and arg D(jω) [deg] of the three forms of the current gains (they coincide),
    and of the series form read with the standard form's numbers (it does not)."""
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

"""The Bode diagram of a joint's open loop, with its margins."""
from __future__ import annotations

import math

import numpy as np

from app.analysis import linear
from app.experiments.joint_step import Analysis, Simulation
from app.figures.common import (BLUE, GREEN, GREY, ORANGE, RED, _axis, _bounded, _complex, _note, _spec, _thin,
                                figure, fmt, reference_trace)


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


def bode(a: Analysis) -> go.Figure:
    return figure(bode_spec(a))

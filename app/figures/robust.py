"""Plots of the multivariable laws on the whole arm (course I.4.2–I.4.3): the simulated error of
each shown joint over the linear error dynamics feedback linearization promises, the sliding
surface s = ė + Λe with its boundary layer ±φ, and the joint torques (where chattering shows).
Pure functions of the data they draw."""
from __future__ import annotations

import numpy as np

from app.figures.common import BLUE, GREY, ORANGE, _note, _spec, _thin
from app.figures.tracking import _stacked_axes

MARGIN = {"l": 70, "r": 16, "t": 76, "b": 46}


def _row(i: int) -> str:
    return "" if i == 0 else str(i + 1)


def _line(x, y, name: str, i: int, color: str, width: float = 2.0, dash: str = "solid", legend: bool | None = None,
          thin: bool = True) -> dict:
    x, y = (_thin(np.asarray(x, float), np.asarray(y, float)) if thin else (x, y))
    return {"type": "scatter", "x": x, "y": y, "mode": "lines", "name": name, "legendgroup": name,
            "showlegend": i == 0 if legend is None else legend, "line": {"color": color, "width": width, "dash": dash},
            "xaxis": f"x{_row(i)}", "yaxis": f"y{_row(i)}"}


def prediction_spec(t, error, predicted, joints, duration: float, e0, stable: bool = True, reason: str = "") -> dict:
    """e(t) simulated (mrad) and the prediction ë + 2ζω_n ė + ω_n² e = 0 from e(0) = e0, one row
    per shown joint. error, predicted: (len(t), len(joints)) in rad."""
    data = []
    for i in range(len(joints)):
        data.append(_line(t, 1000 * error[:, i], "simulated e = q* − q", i, BLUE, 2.6))
        data.append(_line(t, 1000 * predicted[:, i], "prediction: ë + 2ζω_n ė + ω_n² e = 0", i, ORANGE, 2.0, "dash"))
    notes = []
    if not np.any(np.asarray(e0) != 0):
        notes.append(_note("e(0) = 0: the prediction is e ≡ 0 (set a start error to see the dynamics)",
                           color=GREY, y=1.0))
    if not stable:
        notes.append(_note(f"UNSTABLE — {reason or 'it diverges'}", y=0.9))
    layout = {"title": "Tracking error against the linear error dynamics", "annotations": notes,
              **_stacked_axes(joints, "e{k} [mrad]", duration), "margin": MARGIN}
    return _spec(data, layout)


def surface_spec(t, s, phi, joints, duration: float, reached_at=None) -> dict:
    """s(t) = ė + Λe of each shown joint (rad/s) with the boundary layer ±φ shaded (φ = 0: sign(s),
    no layer)."""
    data, shapes = [], []
    for i in range(len(joints)):
        data.append(_line(t, s[:, i], "s = ė + Λe", i, BLUE, 2.2))
        p = float(phi[i])
        if p > 0:
            shapes.append({"type": "rect", "xref": f"x{_row(i)}", "yref": f"y{_row(i)}", "x0": 0, "x1": duration,
                           "y0": -p, "y1": p, "fillcolor": "rgba(47,158,68,0.14)", "line": {"width": 0},
                           "layer": "below"})
            data.append(_line([0, duration], [p, p], "boundary layer ±φ", i, "#2f9e44", 1.2, "dot", thin=False))
            data.append(_line([0, duration], [-p, -p], "boundary layer ±φ", i, "#2f9e44", 1.2, "dot", legend=False,
                              thin=False))
    title = "Sliding surface s = ė + Λe and the layer |s| ≤ φ"
    layout = {"title": title, **_stacked_axes(joints, "s{k} [rad/s]", duration), "shapes": shapes, "margin": MARGIN}
    return _spec(data, layout)


def torque_spec(runs, joints, duration: float) -> dict:
    """τ(t) of each shown joint (N·m) for each run: (name, t, tau (len(t), len(joints)), color, own)."""
    data = []
    for name, t, tau, color, own in runs:
        for i in range(len(joints)):
            data.append(_line(t, tau[:, i], name, i, color, 2.4 if own else 1.3, "solid" if own else "dash"))
    layout = {"title": "Joint torques τ (where chattering shows)", **_stacked_axes(joints, "τ{k} [N·m]", duration),
              "margin": MARGIN}
    return _spec(data, layout)




def scheduled_loop_spec(t, J_eff, wn, zeta, joint: int, design: tuple[float, float], page: str) -> dict:
    """Joint `joint`'s J_eff(q*(t)) and its reduced loop's ω_n and ζ along the motion, for the
    scheduled and the fixed worst-case gains (the page's choice bold). wn, zeta: name → (len(t),)."""
    data = [_line(t, 1e3 * J_eff, "J_eff(q*) = J_m + r² d_kk", 0, GREY, 2.2)]
    for name, color in (("scheduled", BLUE), ("fixed", ORANGE)):
        own = name == page
        label = ("gains follow J_eff(q)" if name == "scheduled" else "fixed worst-case gains") + \
            (" · this page" if own else "")
        data.append(_line(t, wn[name], label, 1, color, 2.8 if own else 1.6, "solid" if own else "dash", legend=True))
        data.append(_line(t, zeta[name], label, 2, color, 2.8 if own else 1.6, "solid" if own else "dash",
                          legend=False))
    layout = {"title": f"Joint {joint}'s loop along the motion (design ω_n = {design[0]:g} rad/s, ζ = {design[1]:g})",
              **_stacked_axes(("J", "ω", "ζ"), "{k}", float(t[-1])), "margin": MARGIN}
    layout["yaxis"]["title"]["text"] = "J [g·m²]"             # 1 g·m² = 10⁻³ kg·m²
    layout["yaxis2"]["title"]["text"] = "ω_n [1/s]"
    layout["yaxis3"]["title"]["text"] = "ζ"
    return _spec(data, layout)

"""Sweeps against a parameter: the course's steady errors against K_p with the simulated
points, and the coupling of a joint against its gear ratio."""
from __future__ import annotations

import math

import numpy as np

from app.analysis import coupling
from app.figures.common import BLUE, GREY, ORANGE, RED, _axis, _note, _spec, fmt
from app.figures.data import ErrorVsGain


def error_vs_gain_spec(g: ErrorVsGain) -> dict:
    """ε_pos(K_p) and (if given) ε_vel(K_p) from the course's formulas at the other values as
    set, with simulated final errors (K_p, ε) as points and the current run marked."""
    kp, d0, current = g.kp, g.d0, g.current
    data: list[dict] = [{"type": "scatter", "x": kp, "y": g.eps_pos, "mode": "lines",
                         "name": "ε_pos, formula", "line": {"color": BLUE, "width": 2.5}}]
    if g.eps_vel is not None:
        data.append({"type": "scatter", "x": kp, "y": g.eps_vel,
                     "mode": "lines", "name": f"ε_vel, formula (θ̇₁ = {fmt(g.rate)} rad/s)",
                     "line": {"color": ORANGE, "width": 2.5}})
    for pts, colour, name in ((g.points_pos, BLUE, "ε_pos, simulated"), (g.points_vel, ORANGE, "ε_vel, simulated")):
        if pts:
            x, y = np.array([p[0] for p in pts]), np.array([p[1] for p in pts])
            data.append({"type": "scatter", "x": x, "y": y, "mode": "markers", "name": name,
                         "marker": {"symbol": "circle", "size": 8, "color": "white",
                                    "line": {"color": colour, "width": 2}}})
    for value, colour in zip(current, (BLUE, ORANGE)):
        if value is not None:
            data.append({"type": "scatter", "x": [g.Kp], "y": [value], "mode": "markers",
                         "name": "current run", "showlegend": colour == BLUE or current[0] is None,
                         "marker": {"symbol": "diamond", "size": 13, "color": RED}})
    shapes = [{"type": "line", "xref": "x", "yref": "paper", "x0": g.Kp, "x1": g.Kp, "y0": 0, "y1": 1,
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
    layout = {"title": f"Steady errors against K_p (K_d = {fmt(g.Kd)}, d₀ = {fmt(d0)} N·m)",
              "xaxis": _axis("K_p [V/rad] (log)", type="log"),
              "yaxis": yaxis,
              "shapes": shapes, "margin": {"l": 70, "r": 16, "t": 92, "b": 46},
              "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}}}
    return _spec(data, layout)


_R_TICKS = (1 / 200, 1 / 100, 1 / 50, 1 / 20, 1 / 10, 1 / 5, 1 / 2, 1.0)


def gear_sweep_spec(g: coupling.GearSweep, r_now: float, joint: int) -> dict:
    """Against r (log): the spread of J_eff(q), (max − min)/mean, and the rotor's share
    J_m/J_eff at the mean [%] of the joint (0-based), the lesson's r = r_now marked."""
    i = int(np.argmin(np.abs(g.r - r_now)))
    data = [
        {"type": "scatter", "x": g.r, "y": 100 * g.spread, "mode": "lines", "name": "spread of J_eff(q)",
         "line": {"color": BLUE, "width": 2.5}},
        {"type": "scatter", "x": g.r, "y": 100 * g.rotor_share, "mode": "lines", "name": "rotor share J_m/J_eff",
         "line": {"color": ORANGE, "width": 2.5, "dash": "dash"}},
        {"type": "scatter", "x": [r_now, r_now], "y": [100 * g.spread[i], 100 * g.rotor_share[i]],
         "mode": "markers", "name": "this r", "marker": {"color": RED, "size": 10, "symbol": "diamond"}},
    ]
    shapes = [{"type": "line", "xref": "x", "yref": "paper", "x0": r_now, "x1": r_now, "y0": 0, "y1": 1,
               "line": {"color": RED, "width": 1.2, "dash": "dash"}},
              {"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": 10, "y1": 10,
               "line": {"color": GREY, "width": 1, "dash": "dot"}}]
    notes = [_note(f"r = 1/{fmt(1 / r_now)}: spread {fmt(100 * g.spread[i])} %, rotor {fmt(100 * g.rotor_share[i])} %",
                   y=0.5, color=RED, x=0.99)]
    layout = {
        "title": f"Gear ratio against coupling, joint {joint + 1}",
        "xaxis": _axis("gear ratio r = θ_s/θ_m (log; 1 = direct drive)", type="log",
                       tickvals=list(_R_TICKS), ticktext=["1/200", "1/100", "1/50", "1/20", "1/10", "1/5", "1/2", "1"]),
        "yaxis": _axis("[%]", range=[0, 105]),
        "shapes": shapes, "annotations": notes, "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    return _spec(data, layout)

"""The step response: the simulated robot over the linear prediction, with the voltage."""
from __future__ import annotations

import math

import numpy as np

from app.analysis.step import step_response
from app.analysis import linear
from app.experiments.joint_step import Analysis, Simulation
from app.figures.common import (BLUE, GREEN, GREY, ORANGE, RED, _axis, _bounded, _complex, _note, _spec, _thin,
                                figure, fmt, reference_trace)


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


def step_response(a: Analysis, s: Simulation | None, stale: bool = False) -> go.Figure:
    return figure(step_response_spec(a, s, stale))

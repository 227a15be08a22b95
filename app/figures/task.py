"""A motion of the end effector (course II.2.1): the tip's error from the path and the joint
speeds against their limits over the run, the drives' saturated intervals and the singularity
warnings shaded; the warning's text. Pure functions of the data they draw."""
from __future__ import annotations

import numpy as np

from app.figures.common import BLUE, GREEN, ORANGE, RED, _axis, _note, _spec, _thin, fmt
from app.figures.voltage import saturated_intervals

JOINT_COLORS = (BLUE, ORANGE, GREEN, RED, "#7048e8", "#868e96")
SATURATED_FILL = "rgba(214,51,108,0.13)"
WARNING_FILL = "rgba(250,176,5,0.22)"


def _band(x0: float, x1: float, fill: str, yref: str) -> dict:
    return {"type": "rect", "xref": "x", "yref": yref, "x0": x0, "x1": x1, "y0": 0, "y1": 1,
            "fillcolor": fill, "line": {"width": 0}, "layer": "below"}


def _legend_box(name: str, fill: str) -> dict:
    return {"type": "scatter", "x": [None], "y": [None], "mode": "markers", "name": name,
            "marker": {"symbol": "square", "size": 12, "color": fill.replace("0.13", "0.35").replace("0.22", "0.5")}}


def path_error_spec(t: np.ndarray, error: np.ndarray, qd: np.ndarray, limit: np.ndarray,
                    saturated: np.ndarray, warnings: list[dict], duration: float) -> dict:
    """Top: |x* − x|(t) of the tip [mm]. Below: |q̇_k|(t) of every joint [rad/s] with its limit
    (dotted, the same colour). Both rows: the intervals where a drive saturated (any joint,
    `saturated` (N, n) bool) and the singularity warnings ({t, t_end}) shaded."""
    t = np.asarray(t, float)
    data = []
    ts, es = _thin(t, 1000.0 * np.asarray(error, float))
    data.append({"type": "scatter", "x": ts, "y": es, "mode": "lines", "name": "|x* − x| tip",
                 "line": {"color": "#222", "width": 2}, "xaxis": "x", "yaxis": "y"})
    shapes, notes = [], []
    for k in range(qd.shape[1]):
        color = JOINT_COLORS[k % len(JOINT_COLORS)]
        tk, vk = _thin(t, np.abs(qd[:, k]))
        data.append({"type": "scatter", "x": tk, "y": vk, "mode": "lines", "name": f"|q̇{k + 1}|",
                     "line": {"color": color, "width": 2}, "xaxis": "x2", "yaxis": "y2"})
        shapes.append({"type": "line", "xref": "x2 domain", "yref": "y2", "x0": 0, "x1": 1, "y0": float(limit[k]),
                       "y1": float(limit[k]), "line": {"color": color, "width": 1.2, "dash": "dot"}})
        notes.append({"text": f"limit {k + 1}: {fmt(float(limit[k]))} rad/s", "xref": "x2 domain", "yref": "y2",
                      "x": 1.0, "y": float(limit[k]), "xanchor": "right", "yanchor": "bottom", "showarrow": False,
                      "font": {"size": 11, "color": color}})
    sat = saturated_intervals(t, np.asarray(saturated, bool).any(axis=1)) if len(t) else []
    end = float(t[-1]) if len(t) else duration
    spans = [(w["t"], end if w["t_end"] is None else w["t_end"]) for w in warnings]
    for yref in ("y domain", "y2 domain"):
        shapes += [_band(a, b, SATURATED_FILL, yref) for a, b in sat]
        shapes += [_band(a, b, WARNING_FILL, yref) for a, b in spans]
    if sat:
        data.append(_legend_box("drive saturated", SATURATED_FILL))
    if spans:
        data.append(_legend_box("σ_min warning", WARNING_FILL))
    top = 1.15 * max(float(np.max(limit)) if len(limit) else 1.0, float(np.max(np.abs(qd))) if qd.size else 0.0)
    shown = [k for k in range(len(limit)) if limit[k] <= top]
    if len(shown) < len(limit):
        notes.append(_note("a limit above the axis is not drawn", y=0.02, color="#868e96"))
    layout = {"title": "The tip's error from the path, the joint speeds against their limits",
              "xaxis": _axis("", anchor="y", range=[0, duration], showticklabels=False),
              "yaxis": _axis("|x* − x| [mm]", domain=[0.58, 1.0], rangemode="tozero"),
              "xaxis2": _axis("t [s]", anchor="y2", range=[0, duration], matches="x"),
              "yaxis2": _axis("|q̇| [rad/s]", domain=[0.0, 0.48], range=[0, top]),
              "shapes": shapes, "annotations": notes, "margin": {"l": 62, "r": 16, "t": 70, "b": 46}}
    return _spec(data, layout)


def singularity_banner(kind: str, sigma_min: float, unit: str, asked: np.ndarray, limit: np.ndarray) -> str:
    """The warning shown while the arm is near a singularity: its kind, the least σ_min, and the
    peak joint speeds the reference asks for meanwhile against the limits (those over it bold)."""
    speeds = ", ".join((f"**{fmt(float(v))}**" if v > lim else fmt(float(v))) + f" (limit {fmt(float(lim))})"
                       for v, lim in zip(asked, limit))
    return (f"⚠️ **Near the {kind} singularity: σ_min = {sigma_min:.3g} {unit}.** "
            f"Meanwhile the reference asks the joints for |q̇*| up to {speeds} rad/s.")

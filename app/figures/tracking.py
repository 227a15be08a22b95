"""Plots of a motion tracked by the whole arm (course I.3): the tracking error of each shown
joint under several controllers, the parts of ξ₂ along the motion, the look-up table's error
against its size; and the table of the runs. Pure functions of the data they draw."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.figures.common import BLUE, GREEN, GREY, ORANGE, RED, _axis, _note, _spec, _thin, fmt

PURPLE = "#7048e8"


@dataclass(frozen=True)
class Run:
    """One simulated run as a plot draws it: t [s], error [rad] per shown joint (columns)."""

    name: str
    t: np.ndarray
    error: np.ndarray               # (len(t), len(joints)), q* − q at the link, rad
    color: str = BLUE
    width: float = 2.0
    dash: str = "solid"
    stable: bool = True
    reason: str = ""


def _rows(n: int, gap: float = 0.06) -> list[list[float]]:
    """Domains of n stacked rows, the first on top."""
    h = (1.0 - gap * (n - 1)) / n
    return [[1.0 - (i + 1) * h - i * gap, 1.0 - i * (h + gap)] for i in range(n)]


def _stacked_axes(joints, ylabel: str, duration: float, **y) -> dict:
    """One row per joint sharing the time axis (x, x2, …: all time axes, the last one labelled)."""
    layout = {}
    n = len(joints)
    for i, (k, dom) in enumerate(zip(joints, _rows(n))):
        sx = "" if i == 0 else str(i + 1)
        last = i == n - 1
        layout[f"xaxis{sx}"] = _axis("t [s]" if last else "", anchor=f"y{sx}", range=[0, duration],
                                     showticklabels=last, **({} if i == 0 else {"matches": "x"}))
        layout[f"yaxis{sx}"] = _axis(ylabel.format(k=k), domain=dom, nticks=5, **y)
    return layout


FLOOR_MRAD = 1e-4     # |e| below 0.1 µrad is drawn at this floor of the log axis


def tracking_error_spec(runs: list[Run], joints: tuple[int, ...], duration: float,
                        title: str = "Tracking error |e| = |q* − q| at the link (log scale)") -> dict:
    """|e(t)| of each shown joint [mrad] on a log axis (errors orders of magnitude apart on one
    chart), one row per joint, one curve per run."""
    data, notes = [], []
    for r in runs:
        ts = r.t
        for i in range(len(joints)):
            sx = "" if i == 0 else str(i + 1)
            e = np.maximum(1000.0 * np.abs(np.asarray(r.error[:, i], float)), FLOOR_MRAD)
            ok = np.isfinite(e)
            t_i, e_i = _thin(ts[ok], e[ok])
            data.append({"type": "scatter", "x": t_i, "y": e_i, "mode": "lines", "name": r.name,
                         "legendgroup": r.name, "showlegend": i == 0,
                         "line": {"color": r.color, "width": r.width, "dash": r.dash},
                         "xaxis": f"x{sx}", "yaxis": f"y{sx}"})
        if not r.stable:
            notes.append(_note(f"{r.name}: UNSTABLE — {r.reason or 'it diverges'}", y=0.98 - 0.07 * len(notes)))
    layout = {"title": title, **_stacked_axes(joints, "|e{k}| [mrad]", duration, type="log"), "annotations": notes,
              "margin": {"l": 70, "r": 16, "t": 76, "b": 46}}
    return _spec(data, layout)


PART_COLORS = {"own inertia": GREY, "coupling": ORANGE, "Coriolis and centrifugal": PURPLE, "gravity": GREEN}


def xi2_parts_spec(t: np.ndarray, parts: dict[str, np.ndarray], joints: tuple[int, ...], duration: float,
                   unit: str = "V") -> dict:
    """The parts of joint k's disturbance along the motion in the units of ξ₂ (V), one row per
    shown joint: coupling, Coriolis and centrifugal, gravity (the three ξ₂ cancels) and, dashed,
    the joint's own inertia (what ξ₁ covers with its constant J_eff). parts: name → (len(t),
    len(joints))."""
    data = []
    for i in range(len(joints)):
        sx = "" if i == 0 else str(i + 1)
        for name, y in parts.items():
            data.append({"type": "scatter", "x": t, "y": np.asarray(y[:, i], float), "mode": "lines", "name": name,
                         "legendgroup": name, "showlegend": i == 0,
                         "line": {"color": PART_COLORS.get(name, BLUE), "width": 2,
                                  "dash": "dash" if name == "own inertia" else "solid"},
                         "xaxis": f"x{sx}", "yaxis": f"y{sx}"})
    layout = {"title": "What ξ₂ cancels: the parts of r d_k along q*(t)",
              **_stacked_axes(joints, f"joint {{k}} [{unit}]", duration), "margin": {"l": 70, "r": 16, "t": 76, "b": 46}}
    return _spec(data, layout)


def table_error_spec(sizes, worst, current: int | None, current_error: float | None) -> dict:
    """The table's largest torque error against Newton–Euler [N·m] over its size N (log–log),
    with the 1/N² slope through the first point and the lesson's current N marked."""
    sizes = np.asarray(sizes, float)
    worst = np.asarray(worst, float)
    guide = worst[0] * (sizes[0] / sizes) ** 2
    data = [
        {"type": "scatter", "x": sizes, "y": worst, "mode": "lines+markers", "name": "table vs Newton–Euler",
         "line": {"color": BLUE, "width": 2.5}},
        {"type": "scatter", "x": sizes, "y": guide, "mode": "lines", "name": "∝ 1/N²",
         "line": {"color": GREY, "width": 1.5, "dash": "dot"}},
    ]
    if current and current_error is not None:
        data.append({"type": "scatter", "x": [current], "y": [current_error], "mode": "markers",
                     "name": f"this page: N = {current}", "marker": {"color": RED, "size": 12, "symbol": "diamond"}})
    layout = {"title": "Look-up table: interpolation error against its size",
              "xaxis": _axis("table points N", type="log"), "yaxis": _axis("largest |τ_table − τ_NE| [N·m]", type="log"),
              "margin": {"l": 70, "r": 16, "t": 76, "b": 46}}
    return _spec(data, layout)


@dataclass(frozen=True)
class TableRow:
    name: str
    max_error: tuple[float, ...]     # rad per shown joint
    final_error: tuple[float, ...]   # rad per shown joint (signed)
    peak_voltage: float | None       # V, any joint
    us_per_step: float | None        # µs of the controller per control step
    stable: bool = True
    saturated: bool = False


def tracking_table(rows: list[TableRow], joints: tuple[int, ...]) -> str:
    """Markdown: per run, the largest and final error of each shown joint (mrad), the peak
    voltage and the controller's cost per step."""
    head = ["run"] + [f"max \\|e{k}\\| [mrad]" for k in joints] + [f"final e{k} [mrad]" for k in joints] + \
        ["peak \\|v\\| [V]", "µs / step"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        if not r.stable:
            cells = ["unstable"] * (2 * len(joints))
        else:
            cells = [fmt(1000 * x) for x in r.max_error] + [fmt(1000 * x) for x in r.final_error]
        volts = fmt(r.peak_voltage) + (" (saturated)" if r.saturated else "")
        lines.append("| " + " | ".join([r.name, *cells, volts, fmt(r.us_per_step)]) + " |")
    return "\n".join(lines)

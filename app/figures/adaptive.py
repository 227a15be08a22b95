"""Plots of an adaptive law's run (course I.4.4): the estimate of the base parameters against
the simulated arm's values along the run, the tracking error's envelope per second beside the
same law without adaptation, and the table of the estimates. Pure functions of the data they
draw."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.figures.common import BLUE, GREEN, GREY, ORANGE, PURPLE, RED, _axis, _note, _spec, fmt

PARAMETER_COLORS = (BLUE, ORANGE, GREEN, PURPLE, RED, GREY, "#0c8599", "#a61e4d", "#5c940d", "#862e9c")
RATIO_RANGE = (-1.0, 3.0)     # â/β drawn within this band (the start of a run may throw it far out)
ERROR_FLOOR = 1e-6            # ‖â − β‖/‖â₀ − β‖ below this is drawn at the floor of the log axis
ENVELOPE_FLOOR_MRAD = 1e-4


def parameter_unit(name: str) -> str:
    """The SI unit of a base parameter, from its first term (app.control.regressor's names):
    m → kg, m·c → kg·m, I… (inertias, Ia: the rotors) → kg·m², Fv → N·m·s/rad."""
    first = name.split(" + ")[0]
    if first.startswith("Fv"):
        return "N·m·s/rad"
    if first.startswith("I"):
        return "kg·m²"
    if first.startswith("m") and "·c" in first:
        return "kg·m"
    return "kg"


def relative_history(values: np.ndarray, true: np.ndarray, initial: np.ndarray) -> np.ndarray:
    """‖â(t) − β‖ / ‖â₀ − β‖ along the history (rows of values)."""
    start = float(np.linalg.norm(initial - true))
    return np.linalg.norm(np.asarray(values, float) - true, axis=1) / start


def ratios(values: np.ndarray, true: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(â_i(t)/β_i for the parameters whose β_i ≠ 0, their indices)."""
    true = np.asarray(true, float)
    keep = np.flatnonzero(np.abs(true) > 1e-9 * max(float(np.max(np.abs(true))), 1.0))
    return np.asarray(values, float)[:, keep] / true[keep], keep


def estimates_spec(t, values, true, initial, names, law: str) -> dict:
    """Two rows sharing the time axis: on top ‖â − β‖/‖â₀ − β‖ (log; 1 at the start, 0 exact),
    below each base parameter's â_i/β_i (1 = the arm's true value; parameters whose true value
    is 0 are listed in a note, not drawn). t: (n,) s, values: (n, r), true/initial: (r,)."""
    t = np.asarray(t, float)
    values, true, initial = (np.asarray(x, float) for x in (values, true, initial))
    data, notes = [], []
    rel = relative_history(values, true, initial) if np.linalg.norm(initial - true) > 0 else None
    if rel is not None:
        data.append({"type": "scatter", "x": t, "y": np.maximum(rel, ERROR_FLOOR), "mode": "lines",
                     "name": "‖â − β‖/‖â₀ − β‖", "line": {"color": "#222", "width": 3}, "xaxis": "x", "yaxis": "y"})
    r, keep = ratios(values, true)
    lo, hi = RATIO_RANGE
    for j, i in enumerate(keep):
        y = np.clip(r[:, j], lo - 0.1, hi + 0.1)       # a curve that leaves the band runs along its edge, cut
        data.append({"type": "scatter", "x": t, "y": y, "mode": "lines", "name": names[i],
                     "line": {"color": PARAMETER_COLORS[j % len(PARAMETER_COLORS)], "width": 1.8},
                     "xaxis": "x2", "yaxis": "y2"})
    data.append({"type": "scatter", "x": [t[0], t[-1]], "y": [1.0, 1.0], "mode": "lines", "name": "the arm's β",
                 "line": {"color": GREY, "width": 1.5, "dash": "dot"}, "xaxis": "x2", "yaxis": "y2"})
    zero = [names[i] for i in range(len(true)) if i not in set(keep)]
    said = []
    if zero:
        said.append("not drawn (true value 0): " + ", ".join(zero))
    if rel is None:
        notes.append(_note("â₀ = β: the model is exact, nothing to learn", color=GREY))
    elif np.any((r < lo) | (r > hi)):
        said.append(f"â/β beyond {fmt(lo)} … {fmt(hi)} runs along the edge")
    if said:
        notes.append(_note("; ".join(said), y=-0.2, color=GREY, x=0.0, xanchor="left"))
    duration = float(t[-1]) if len(t) else 1.0
    layout = {"title": f"{law}: the estimate â against the arm's β",
              "xaxis": _axis("", anchor="y", range=[0, duration], showticklabels=False),
              "yaxis": _axis("rel. error (log)", type="log", domain=[0.6, 1.0], exponentformat="power", dtick=1),
              "xaxis2": _axis("t [s]", anchor="y2", range=[0, duration], matches="x"),
              "yaxis2": _axis("â / β", domain=[0.0, 0.52], range=[lo - 0.1, hi + 0.1], nticks=5),
              "annotations": notes, "margin": {"l": 70, "r": 150, "t": 40, "b": 64},
              "legend": {"orientation": "v", "x": 1.02, "xanchor": "left", "y": 1.0, "yanchor": "top",
                         "font": {"size": 10}, "tracegroupgap": 2}}
    return _spec(data, layout)


def log_ticks(lo: float, hi: float) -> list[float]:
    """1, 2, 3, 5 × 10ᵏ about lo … hi (the decades alone when they are more than seven), each written
    out in full on the axis (a log axis' own minor labels read "2" for 200)."""
    k0, k1 = int(np.floor(np.log10(lo))), int(np.ceil(np.log10(hi)))
    ticks = [m * 10.0**k for k in range(k0, k1 + 1) for m in (1, 2, 3, 5)]
    inside = [v for v in ticks if lo / 1.5 <= v <= hi * 1.5]
    if len(inside) > 7:                       # several decades: the decades alone
        inside = [v for v in inside if np.isclose(10 ** round(np.log10(v)), v)]
    return inside if len(inside) >= 2 else ticks


@dataclass(frozen=True)
class EnvelopeRun:
    """A run's error envelope: envelope[k][j] = largest |e| of shown joint j over second k (rad)."""

    name: str
    envelope: np.ndarray
    color: str = BLUE
    own: bool = True
    stable: bool = True


def envelope_spec(runs: list[EnvelopeRun], joints: tuple[int, ...]) -> dict:
    """Largest |e| [mrad] of each second, one row per shown joint (log), a marker at each
    second's middle, one curve per run (the page's own bold)."""
    n = len(joints)
    gap = 0.08
    h = (1.0 - gap * (n - 1)) / n
    data, notes, layout = [], [], {}
    seconds = max((len(r.envelope) for r in runs), default=1)
    for i, k in enumerate(joints):
        sx = "" if i == 0 else str(i + 1)
        last = i == n - 1
        layout[f"xaxis{sx}"] = _axis("second of the run" if last else "", anchor=f"y{sx}", range=[0, seconds],
                                     dtick=1, showticklabels=last, **({} if i == 0 else {"matches": "x"}))
        ys = [np.maximum(1000 * np.asarray(r.envelope, float)[:, i], ENVELOPE_FLOOR_MRAD) for r in runs]
        ticks = log_ticks(min(float(y.min()) for y in ys), max(float(y.max()) for y in ys)) if ys else []
        layout[f"yaxis{sx}"] = _axis(f"|e{k}| [mrad]", type="log", tickvals=ticks, ticktext=[fmt(v) for v in ticks],
                                     domain=[max(0.0, 1.0 - (i + 1) * h - i * gap), min(1.0, 1.0 - i * (h + gap))])
    for r in runs:
        env = np.asarray(r.envelope, float)
        x = np.arange(len(env)) + 0.5
        for i in range(n):
            sx = "" if i == 0 else str(i + 1)
            data.append({"type": "scatter", "x": x, "y": np.maximum(1000 * env[:, i], ENVELOPE_FLOOR_MRAD),
                         "mode": "lines+markers", "name": r.name, "legendgroup": r.name, "showlegend": i == 0,
                         "line": {"color": r.color, "width": 3 if r.own else 1.8, "dash": "solid" if r.own else "dash"},
                         "marker": {"size": 7 if r.own else 5}, "xaxis": f"x{sx}", "yaxis": f"y{sx}"})
        if not r.stable:
            notes.append(_note(f"{r.name}: UNSTABLE", y=0.98 - 0.07 * len(notes)))
    layout.update({"title": "Tracking error: the largest |q* − q| of each second (log)", "annotations": notes,
                   "margin": {"l": 74, "r": 16, "t": 76, "b": 50}})
    return _spec(data, layout)


def estimates_table(names, true, initial, final) -> str:
    """Markdown: each base parameter's unit, the arm's β, the model's â₀ and the final â, and
    (â − β)/β where β ≠ 0."""
    lines = ["| base parameter | unit | arm β | model â₀ | final â | (â − β)/β |", "|---|---|---|---|---|---|"]
    for name, b, b0, a in zip(names, true, initial, final):
        rel = "—" if abs(b) < 1e-9 else f"{fmt(100 * (a - b) / b)} %"
        lines.append(f"| {name} | {parameter_unit(name)} | {fmt(b)} | {fmt(b0)} | {fmt(a)} | {rel} |")
    return "\n".join(lines)

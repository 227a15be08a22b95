"""What every figure shares: colours, fonts, axes, the plain-dict spec and its JSON, curve
thinning, number formatting. Figures are pure functions of the data they draw → plotly specs
(dicts) or Markdown; no viser, no computation of the page here.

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

from app.figures import notes

BLUE, ORANGE, GREY, RED, GREEN = "#1f5fbf", "#e8590c", "#868e96", "#d6336c", "#2b8a3e"
PURPLE = "#7048e8"    # the full motor model (with L) where it is drawn beside the reduced one
FONT = {"family": "Inter, Segoe UI, Helvetica, Arial, sans-serif", "size": 13, "color": "#222"}
_TEMPLATE = {"layout": {"colorway": [BLUE, ORANGE, GREEN, RED, GREY], "hovermode": "closest"}}
_AXIS = {"showgrid": True, "gridcolor": "#e9ecef", "zeroline": False, "linecolor": "#adb5bd",
         "showline": True, "ticks": "outside", "tickcolor": "#adb5bd", "automargin": True}
MAX_POINTS = 500      # samples per drawn curve (the JSON travels on every update)


def _spec(data: list[dict], layout: dict, place_notes: bool = True) -> dict:
    """The plotly spec of a chart: the house style under `layout`, the notes placed off the data
    (app.figures.notes; place_notes=False: a diagram, whose notes are its labels)."""
    base = {"template": _TEMPLATE, "font": FONT, "paper_bgcolor": "white", "plot_bgcolor": "white",
            "margin": {"l": 60, "r": 16, "t": 48, "b": 48},
            "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 12},
                       "bgcolor": "rgba(255,255,255,0.8)"}}
    base.update(layout)
    base["title"] = {"text": layout.get("title", ""), "x": 0.0, "xanchor": "left", "y": 0.985,
                     "yanchor": "top", "font": {"size": 15}}
    spec = {"data": data, "layout": base}
    return notes.place(spec) if place_notes else spec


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


def reference_trace(frame) -> dict:
    """The step θ* − θ*(0⁻) over the run (a data.Frame), dotted grey, on the first axes; through
    the prefilter 1/(1 + T s) when the frame has one."""
    if frame.prefilter > 0:
        t = np.linspace(0.0, frame.duration, 200)
        return {"type": "scatter", "x": t, "y": frame.step * (1 - np.exp(-t / frame.prefilter)), "mode": "lines",
                "name": "reference θ* after the prefilter", "line": {"color": GREY, "width": 1.5, "dash": "dot"},
                "xaxis": "x", "yaxis": "y"}
    return {"type": "scatter", "x": np.array([0.0, 0.0, frame.duration]),
            "y": np.array([0.0, frame.step, frame.step]),
            "mode": "lines", "name": "reference θ*", "line": {"color": GREY, "width": 1.5, "dash": "dot"},
            "xaxis": "x", "yaxis": "y"}


def _limits(v_max: float, xref: str = "x2 domain", yref: str = "y2", width: float = 1) -> list[dict]:
    """The drive's limits ±v_max, dotted red lines across the voltage axes."""
    return [{"type": "line", "xref": xref, "yref": yref, "x0": 0, "x1": 1, "y0": lim, "y1": lim,
             "line": {"color": RED, "width": width, "dash": "dot"}} for lim in (v_max, -v_max)]


def _bounded(t: np.ndarray, y: np.ndarray, bound: float) -> tuple[np.ndarray, np.ndarray, bool]:
    """The prefix of (t, y) that is finite and within ±bound; True if something was cut."""
    bad = ~np.isfinite(y) | (np.abs(y) > bound)
    if not bad.any():
        return t, y, False
    k = int(np.argmax(bad))
    return t[:k], y[:k], True


ROUNDING_ZERO = 1e-12   # |x| below this is shown as 0: no quantity of the lab means anything there (SI units)


def fmt(x: float | None, digits: int = 3, unit: str = "") -> str:
    """3 significant digits; None → "—", ∞ → "not reached"."""
    if x is None:
        return "—"
    if isinstance(x, float) and math.isinf(x):
        return "not reached"
    if abs(x) < ROUNDING_ZERO:              # float round-off of a zero (2.6×10⁻¹⁵ m of a tip at B)
        x = 0.0
    s = f"{x:.{digits}g}"
    if "e" in s:
        mant, exp = s.split("e")
        if 0 < int(exp) < 6:                      # 1000 … 999 000 read better whole: 1230, not 1.23×10³
            s = f"{float(s):.0f}"
        else:
            s = f"{mant}×10{str(int(exp)).translate(_SUPERSCRIPT)}"
    return f"{s} {unit}".rstrip().replace("-", "−")


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _complex(p: complex) -> str:
    if abs(p.imag) < 1e-9 * max(1.0, abs(p)):
        return fmt(p.real)
    return f"{fmt(p.real)} {'+' if p.imag > 0 else '−'} {fmt(abs(p.imag))}j"


def message_spec(title: str, text: str) -> dict:
    """An empty chart that says why it is empty."""
    return _spec([], {"title": title, "xaxis": _axis(""), "yaxis": _axis(""),
                        "annotations": [_note(text, y=0.5, x=0.5, xanchor="center", color=GREY)]})


def placeholder_spec(title: str) -> dict:
    return message_spec(title, "computing…")


def placeholder(title: str) -> go.Figure:
    return figure(placeholder_spec(title))

"""Pole maps: the poles and zeros of Θ/Θ* of the two PD structures, and the closed-loop poles of
the state-space designs."""
from __future__ import annotations

from typing import Sequence

import control as ct
import numpy as np

from app.figures.common import GREY, ORANGE, _axis, _note, _spec, fmt
from app.figures.data import DesignPoles
from app.figures.time_response import DESIGN_NAME, DESIGN_STYLE, STRUCTURE_COLOUR, STRUCTURE_NAME


def _tf_roots(F) -> tuple[np.ndarray, np.ndarray]:
    num, den = np.atleast_1d(F.num[0][0]).astype(float), np.atleast_1d(F.den[0][0]).astype(float)
    num = np.trim_zeros(num, "f")
    zeros = np.roots(num).astype(complex) if num.size > 1 else np.zeros(0, complex)
    return np.roots(den).astype(complex), zeros


def pole_zero_spec(systems: Sequence[tuple[str, ct.TransferFunction]], zero: float | None) -> dict:
    """Poles and zeros of Θ/Θ* of each (structure, F) — velocity feedback first, then the error
    PD, their poles in common — and the zero −1/T_d of F_PD = F_TACHO (1 + T_d s) (None: K_d = 0)."""
    data: list[dict] = []
    pts = []
    for (structure, F), (symbol, size) in zip(systems, (("x", 15), ("cross-thin", 13))):
        poles, zeros = _tf_roots(F)
        name, colour = STRUCTURE_NAME[structure], STRUCTURE_COLOUR[structure]
        data.append({"type": "scatter", "x": poles.real, "y": poles.imag, "mode": "markers",
                     "name": f"poles, {name}", "marker": {"symbol": symbol, "size": size, "color": colour,
                                                          "line": {"width": 2, "color": colour}},
                     "hovertemplate": "s = %{x:.4g} %{y:+.4g}j<extra>pole</extra>"})
        if zeros.size:
            data.append({"type": "scatter", "x": zeros.real, "y": zeros.imag, "mode": "markers",
                         "name": f"zeros, {name}", "marker": {"symbol": "circle-open", "size": 14,
                                                              "color": colour, "line": {"width": 2.5}},
                         "hovertemplate": "s = %{x:.4g}<extra>zero</extra>"})
        pts += [poles, zeros]
    z = zero
    notes = []
    if z is not None:
        notes.append({"text": f"−1/T_d = {fmt(z)} rad/s", "x": z, "y": 0, "xref": "x", "yref": "y",
                      "ax": 0, "ay": -36, "showarrow": True, "arrowcolor": ORANGE,
                      "font": {"size": 12, "color": ORANGE}, "bgcolor": "rgba(255,255,255,0.85)"})
    else:
        notes.append(_note("K_d = 0: no zero, both structures are the same", y=0.98, color=GREY))
    allp = np.concatenate(pts) if pts else np.zeros(1)
    R = 1.3 * max(float(np.max(np.abs(allp))) if allp.size else 1.0, 1e-6)
    layout = {
        "title": "Poles and zeros of Θ/Θ* (same poles, F_PD = F_TACHO (1 + T_d s))",
        "xaxis": _axis("Re s [rad/s]", range=[-R, 0.25 * R]),
        "yaxis": _axis("Im s [rad/s]", range=[-0.6 * R, 0.6 * R], scaleanchor="x", scaleratio=1),
        "shapes": [{"type": "line", "xref": "x", "yref": "paper", "x0": 0, "x1": 0, "y0": 0, "y1": 1,
                    "line": {"color": "#495057", "width": 1.2}},
                   {"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": 0, "y1": 0,
                    "line": {"color": "#ced4da", "width": 1}}],
        "annotations": notes,
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        "margin": {"l": 62, "r": 16, "t": 92, "b": 46},
    }
    return _spec(data, layout)


def _zw(p: np.ndarray) -> str:
    p = p[np.argmax(p.imag)] if np.any(p.imag != 0) else p[np.argmax(p.real)]
    return f"ζ = {fmt(-p.real / abs(p))}" if abs(p) > 0 else ""


def pole_map_spec(ds: dict[str, DesignPoles]) -> dict:
    """The closed-loop poles of each state-space design (by its DESIGN_NAME kind), with K₁, K₂ and ζ
    in the legend, and the observer's poles ln(z)/T."""
    data = []
    pts = []
    for kind, d in ds.items():
        colour, _ = DESIGN_STYLE[kind]
        z = d.poles
        pts.append(z)
        data.append({"type": "scatter", "x": z.real, "y": z.imag, "mode": "markers",
                     "name": f"{DESIGN_NAME[kind]} (K₁ = {fmt(d.K[0])}, K₂ = {fmt(d.K[1])}): {_zw(z)}",
                     "marker": {"symbol": "x", "size": 14 if kind != "observer" else 11, "color": colour,
                                "line": {"width": 1.5, "color": colour}},
                     "hovertemplate": "s = %{x:.4g} %{y:+.4g}j<extra>" + DESIGN_NAME[kind] + "</extra>"})
        if d.observer_poles is not None:
            o = d.observer_poles
            pts.append(o)
            data.append({"type": "scatter", "x": o.real, "y": o.imag, "mode": "markers",
                         "name": "observer poles ln(z)/T", "marker": {"symbol": "circle-open", "size": 11,
                                                                       "color": colour, "line": {"width": 2}},
                         "hovertemplate": "s = %{x:.4g} %{y:+.4g}j<extra>observer</extra>"})
    allp = np.concatenate(pts)
    R = 1.2 * max(float(np.max(-allp.real)), float(np.max(np.abs(allp.imag))), 1e-6)
    I = max(1.25 * float(np.max(np.abs(allp.imag))), 0.15 * R)
    layout = {
        "title": "Closed-loop poles of the three designs",
        "xaxis": _axis("Re s [rad/s]", range=[-R, 0.15 * R]),
        "yaxis": _axis("Im s [rad/s]", range=[-I, I]),
        "shapes": [{"type": "line", "xref": "x", "yref": "paper", "x0": 0, "x1": 0, "y0": 0, "y1": 1,
                    "line": {"color": "#495057", "width": 1.2}},
                   {"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": 0, "y1": 0,
                    "line": {"color": "#ced4da", "width": 1}}],
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        "margin": {"l": 62, "r": 16, "t": 110, "b": 46},
    }
    return _spec(data, layout)

"""Root loci of a joint's loop against one gain, the closed-loop poles marked."""
from __future__ import annotations

import numpy as np

from app.figures.common import BLUE, GREY, PURPLE, RED, _axis, _note, _spec, figure, fmt
from app.figures.data import LocusPlot
from app.figures.tables import ranges_text


_GAIN_TEXT = {"Kp": ("K_p", "V/rad"), "Kd": ("K_d", "V·s/rad"), "Ki": ("K_i", "V/(rad·s)")}
_SYMBOL = {"Kp": "K_p", "Kd": "K_d", "Ki": "K_i", "tau": "τ"}


def root_locus_spec(p: LocusPlot) -> dict:
    """Closed-loop poles as p.gain goes from 0 to ∞ (the other gains as set: p.locus), the poles
    p.poles marked with red crosses (named for the gains p.held, if some are held, e.g. K_d = 0),
    the jω axis, its crossings."""
    rl, gain = p.locus, p.gain
    held = ", ".join(f"{_SYMBOL[g]} = {fmt(v)}" for g, v in p.held)
    poles_name = f"poles at {_SYMBOL[gain]} as set, {held}" if p.held else "current poles"
    data: list[dict] = []
    for j in range(rl.loci.shape[1]):
        z = rl.loci[:, j]
        data.append({"type": "scatter", "x": z.real, "y": z.imag, "mode": "lines", "name": "locus",
                     "legendgroup": "locus", "showlegend": j == 0, "line": {"color": BLUE, "width": 2},
                     "customdata": rl.gains, "hovertemplate": f"{_GAIN_TEXT[gain][0]} = %{{customdata:.3g}}"
                                                              "<br>s = %{x:.3g} %{y:+.3g}j<extra></extra>"})
    data.append({"type": "scatter", "x": rl.start.real, "y": rl.start.imag, "mode": "markers",
                 "name": f"{_GAIN_TEXT[gain][0]} = 0", "marker": {"symbol": "x-thin", "size": 11,
                                                                   "color": GREY, "line": {"width": 2, "color": GREY}}})
    if rl.ends.size:
        data.append({"type": "scatter", "x": rl.ends.real, "y": rl.ends.imag, "mode": "markers",
                     "name": "zeros (ends)", "marker": {"symbol": "circle-open", "size": 10, "color": GREY,
                                                        "line": {"width": 2}}})
    cross = [(k, w) for k, w in rl.crossings if w > 0]
    if cross:
        data.append({"type": "scatter", "x": np.zeros(2 * len(cross)),
                     "y": np.array([s * w for _, w in cross for s in (1, -1)]), "mode": "markers",
                     "name": "jω crossing", "marker": {"symbol": "diamond", "size": 9, "color": RED},
                     "customdata": np.array([k for k, _ in cross for _ in (1, 2)]),
                     "hovertemplate": f"{_GAIN_TEXT[gain][0]} = %{{customdata:.3g}}<extra>stability limit</extra>"})
    full_cross = _full_model(p, data)
    poles = p.poles
    data.append({"type": "scatter", "x": poles.real, "y": poles.imag, "mode": "markers",
                 "name": poles_name, "marker": {"symbol": "x", "size": 14, "color": RED,
                                                     "line": {"width": 1.5, "color": "white"}},
                 "hovertemplate": "s = %{x:.4g} %{y:+.4g}j<extra>current pole</extra>"})
    pts = np.concatenate([poles, rl.start, rl.ends, [1j * w for _, w in cross + full_cross]])
    R = 1.35 * max(float(np.max(np.abs(pts))) if pts.size else 1.0, 1e-6)
    notes = []
    if not p.stable:
        notes.append(_note("current setting: UNSTABLE (a pole in the right half plane)"))
    if p.full is not None:
        here = p.sampled.stable if p.sampled is not None else p.full.stable
        notes.append(_note(_full_note(p), y=0.98 - 0.07 * len(notes), color=PURPLE if here else RED))
    others = ", ".join(f"{_GAIN_TEXT[g][0]} = {fmt(v)}" for g, v in p.others)
    layout = {
        "title": f"Root locus against {_GAIN_TEXT[gain][0]} ({others})",
        "xaxis": _axis("Re s [rad/s]", range=[-R, 0.3 * R], zeroline=False),
        "yaxis": _axis("Im s [rad/s]", range=[-0.75 * R, 0.75 * R], scaleanchor="x", scaleratio=1),
        "shapes": [
            {"type": "rect", "xref": "x", "yref": "paper", "x0": 0, "x1": 10 * R, "y0": 0, "y1": 1,
             "fillcolor": "rgba(214,51,108,0.06)", "line": {"width": 0}, "layer": "below"},
            {"type": "line", "xref": "x", "yref": "paper", "x0": 0, "x1": 0, "y0": 0, "y1": 1,
             "line": {"color": "#495057", "width": 1.2}},
            {"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": 0, "y1": 0,
             "line": {"color": "#ced4da", "width": 1}},
        ],
        "annotations": notes + [_note("jω axis · right: unstable", y=0.02, color=GREY, x=0.99)],
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 12}},
        "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    layout["annotations"][-1]["yanchor"] = "bottom"
    return _spec(data, layout)


def _full_model(p: LocusPlot, data: list[dict]) -> list[tuple[float, float]]:
    """The same locus with the motor's inductance L (dashed), its jω crossings marked; returns
    those crossings (K > 0, ω > 0). Its electrical pole starts far left, off the chart."""
    if p.full is None or p.full_locus is None:
        return []
    rl, sym = p.full_locus, _GAIN_TEXT[p.gain][0]
    for j in range(rl.loci.shape[1]):
        z = rl.loci[:, j]
        data.append({"type": "scatter", "x": z.real, "y": z.imag, "mode": "lines", "name": "with L (as simulated)",
                     "legendgroup": "full", "showlegend": j == 0,
                     "line": {"color": PURPLE, "width": 1.5, "dash": "dash"}, "customdata": rl.gains,
                     "hovertemplate": f"with L: {sym} = %{{customdata:.3g}}<br>s = %{{x:.3g}} %{{y:+.3g}}j<extra></extra>"})
    cross = [(k, w) for k, w in p.full.crossings if k > 0 and w > 0]
    if cross:
        data.append({"type": "scatter", "x": np.zeros(2 * len(cross)),
                     "y": np.array([s * w for _, w in cross for s in (1, -1)]), "mode": "markers",
                     "name": "jω crossing with L", "marker": {"symbol": "diamond-open", "size": 11, "color": PURPLE,
                                                             "line": {"width": 2}},
                     "customdata": np.array([k for k, _ in cross for _ in (1, 2)]),
                     "hovertemplate": f"with L: {sym} = %{{customdata:.3g}}<extra>stability limit</extra>"})
    return cross


def _full_note(p: LocusPlot) -> str:
    """What the full model says of the gain: its stable range, and where the page is."""
    f, d = p.full, p.sampled
    text = f"with L = {fmt(1000 * f.L)} mH: stable for {ranges_text(f)}"
    if d is not None:
        text += f"<br>sampled every {fmt(1000 * d.period)} ms: {ranges_text(d)}"
    here = d.stable if d is not None else f.stable
    return text + f" — here {'stable' if here else 'UNSTABLE'}"


def root_locus(p: LocusPlot):
    return figure(root_locus_spec(p))

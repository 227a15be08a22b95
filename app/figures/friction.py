"""A joint with dry friction under its position loop: above, the error ε(t) against the dead band of
the proportional action; below, the voltage v(t) against the break-away voltages of the static
friction and the voltages of a slow slide (Coulomb); shaded, the spells during which the joint
sticks. The axes are scaled on the band, where the story is; what leaves them is said."""
from __future__ import annotations

import numpy as np

from app.figures.common import BLUE, GREEN, GREY, RED, _axis, _spec, _thin, fmt
from app.figures.data import FrictionPlot
from app.figures.voltage import saturated_intervals

STUCK_FILL = "rgba(43,138,62,0.12)"


def _hline(y: float, yref: str, colour: str, dash: str) -> dict:
    return {"type": "line", "xref": "x domain", "yref": yref, "x0": 0, "x1": 1, "y0": y, "y1": y,
            "line": {"color": colour, "width": 1.4, "dash": dash}}


def _label(text: str, y: float, yref: str, colour: str, below: bool = False) -> dict:
    return {"text": text, "xref": "x domain", "yref": yref, "x": 1.0, "y": y, "xanchor": "right",
            "yanchor": "top" if below else "bottom", "showarrow": False, "font": {"size": 11, "color": colour},
            "bgcolor": "rgba(255,255,255,0.7)"}


def _corner(text: str, yref: str, top: bool) -> dict:
    """A grey note in the top or bottom left corner of one pair of axes."""
    return {"text": text, "xref": "x domain", "yref": yref, "x": 0.01, "y": 1.0 if top else 0.0,
            "xanchor": "left", "yanchor": "top" if top else "bottom", "showarrow": False,
            "font": {"size": 11, "color": GREY}, "bgcolor": "rgba(255,255,255,0.85)"}


def friction_spec(p: FrictionPlot, duration: float) -> dict:
    data: list[dict] = []
    shapes: list[dict] = []
    notes: list[dict] = []
    lo_s, hi_s = p.v_static
    lo_c, hi_c = p.v_coulomb
    v_top = 1.6 * max(abs(lo_s), abs(hi_s), 1e-3)
    e_top = 2.2 * max(abs(p.band[0]), abs(p.band[1])) if p.band else None
    if p.t is not None and len(p.t):
        t, e, v = _thin(p.t, p.error, p.v, n=900)
        data.append({"type": "scatter", "x": t, "y": e, "mode": "lines", "name": "ε = θ* − θ",
                     "line": {"color": BLUE, "width": 2}, "xaxis": "x", "yaxis": "y"})
        data.append({"type": "scatter", "x": t, "y": v, "mode": "lines", "name": "v",
                     "line": {"color": "#495057", "width": 1.6}, "xaxis": "x2", "yaxis": "y2"})
        spells = saturated_intervals(p.t, p.stuck) if p.stuck is not None else []
        for x0, x1 in spells:
            shapes.append({"type": "rect", "xref": "x", "yref": "paper", "x0": x0, "x1": x1, "y0": 0, "y1": 1,
                           "fillcolor": STUCK_FILL, "line": {"width": 0}, "layer": "below"})
        if spells:
            data.append({"type": "scatter", "x": [None], "y": [None], "mode": "markers",
                         "name": "stuck (static friction holds it)",
                         "marker": {"symbol": "square", "size": 12, "color": "rgba(43,138,62,0.35)"}})
        late = p.error[len(p.error) // 2:]
        if e_top is not None:
            e_top = max(e_top, 1.2 * float(np.max(np.abs(late))))
            if float(np.max(np.abs(p.error))) > e_top:
                notes.append(_corner(f"ε(0) = {fmt(p.step)} rad, off scale",
                                     "y domain", top=True))
        if float(np.max(np.abs(p.v))) > v_top:
            notes.append(_corner(f"v peaks at {fmt(float(np.max(np.abs(p.v))))} V at the step (off scale)",
                                 "y2 domain", top=False))
    if p.band is not None:
        lo, hi = p.band
        shapes += [_hline(hi, "y", RED, "dash"), _hline(lo, "y", RED, "dash")]
        notes += [_label(f"dead band of K_p: ε ≤ {fmt(hi)} rad", hi, "y", RED),
                  _label(f"ε ≥ {fmt(lo)} rad", lo, "y", RED, below=True)]
        if p.Ki > 0:
            notes.append(_corner("K_i > 0: the integral moves v while the joint sticks", "y domain", top=False))
    shapes += [_hline(hi_s, "y2", RED, "dash"), _hline(lo_s, "y2", RED, "dash")]
    if abs(hi_s - hi_c) + abs(lo_s - lo_c) <= 1e-9 * (abs(hi_s) + abs(lo_s)):   # T_s = T_c: one pair of lines
        notes += [_label(f"break-away = slide (T_s = T_c) {fmt(hi_s)} V", hi_s, "y2", RED),
                  _label(f"{fmt(lo_s)} V", lo_s, "y2", RED, below=True)]
    else:
        shapes += [_hline(hi_c, "y2", GREEN, "dot"), _hline(lo_c, "y2", GREEN, "dot")]
        notes += [_label(f"break-away (static) {fmt(hi_s)} V", hi_s, "y2", RED),
                  _label(f"{fmt(lo_s)} V", lo_s, "y2", RED, below=True),
                  {**_corner(f"slide (Coulomb, dotted): {fmt(lo_c)} … {fmt(hi_c)} V", "y2 domain", top=True),
                   "font": {"size": 11, "color": GREEN}}]
    if p.verdict:
        text = p.verdict + (f" · period {fmt(p.period)} s" if p.period else "")
        notes.append({"text": text, "xref": "paper", "yref": "paper", "x": 0.0, "y": 1.0, "xanchor": "left",
                      "yanchor": "bottom", "showarrow": False,
                      "font": {"size": 13, "color": RED if p.period else "#222"}})
    layout = {
        "title": f"Dry friction: K_p = {fmt(p.Kp)} V/rad, K_i = {fmt(p.Ki)} V/(rad·s), step {fmt(p.step)} rad",
        "xaxis": _axis("", anchor="y", matches="x2", showticklabels=False, range=[0, duration]),
        "yaxis": _axis("ε [rad, motor]", domain=[0.5, 0.94],
                       **({"range": [-e_top, e_top]} if e_top else {})),
        "xaxis2": _axis("t [s]", anchor="y2", range=[0, duration]),
        "yaxis2": _axis("v [V]", domain=[0.0, 0.42], range=[-v_top, v_top]),
        "shapes": shapes, "annotations": notes, "margin": {"l": 62, "r": 16, "t": 84, "b": 46},
        "legend": {"orientation": "h", "x": 0, "y": 1.07, "yanchor": "bottom", "font": {"size": 12}},
    }
    return _spec(data, layout)

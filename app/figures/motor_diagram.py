"""The block diagram of a DC motor (course I.1), v → Θ_m with the back-emf loop, labelled with
an actuator's values."""
from __future__ import annotations

from app.figures.common import BLUE, GREY, RED, _spec, fmt
from app.physics.motor import Actuator


def _box(x0: float, x1: float, y0: float, y1: float, colour: str = BLUE) -> dict:
    return {"type": "rect", "xref": "x", "yref": "y", "x0": x0, "x1": x1, "y0": y0, "y1": y1,
            "line": {"color": colour, "width": 2}, "fillcolor": "rgba(31,95,191,0.06)"}


def _sum(x: float, y: float, rad: float = 0.18) -> dict:
    return {"type": "circle", "xref": "x", "yref": "y", "x0": x - rad, "x1": x + rad, "y0": y - rad,
            "y1": y + rad, "line": {"color": "#495057", "width": 2}}


def _arrow(x0: float, y0: float, x1: float, y1: float, text: str = "", colour: str = "#495057") -> dict:
    return {"x": x1, "y": y1, "ax": x0, "ay": y0, "xref": "x", "yref": "y", "axref": "x", "ayref": "y",
            "showarrow": True, "arrowhead": 2, "arrowsize": 1.2, "arrowwidth": 1.8, "arrowcolor": colour,
            "text": text, "font": {"size": 12, "color": colour}}


def _label(x: float, y: float, text: str, size: int = 13, colour: str = "#222", **kw) -> dict:
    return {"x": x, "y": y, "xref": "x", "yref": "y", "text": text, "showarrow": False,
            "font": {"size": size, "color": colour}, **kw}


def motor_diagram_spec(act: Actuator, J: float) -> dict:
    """The motor of the course as a block diagram, v → Θ_m, with the back-emf loop (the
    'physical feedback') and the load r τ_l, each block labelled with the actuator's values
    and the load J [kg·m²]."""
    y, yb = 2.6, 1.0                                   # main path, feedback path
    shapes = [_box(1.0, 2.6, y - 0.4, y + 0.4), _box(3.2, 4.2, y - 0.4, y + 0.4),
              _sum(0.5, y), _sum(4.9, y), _box(5.5, 7.3, y - 0.4, y + 0.4), _box(8.0, 8.8, y - 0.4, y + 0.4),
              _box(4.0, 5.4, yb - 0.35, yb + 0.35, RED)]
    # the back-emf loop, drawn as line segments, highlighted
    for x0, y0, x1, y1 in ((7.65, y, 7.65, yb), (7.65, yb, 5.4, yb), (4.0, yb, 0.5, yb)):
        shapes.append({"type": "line", "xref": "x", "yref": "y", "x0": x0, "y0": y0, "x1": x1, "y1": y1,
                       "line": {"color": RED, "width": 1.8}})
    up = {"yanchor": "bottom"}
    below = {"yanchor": "top"}
    notes = [
        _arrow(-0.2, y, 0.32, y), _label(-0.1, y + 0.08, "v", **up),
        _arrow(0.68, y, 1.0, y), _arrow(2.6, y, 3.2, y), _label(2.9, y + 0.08, "i_a", size=12, **up),
        _arrow(4.2, y, 4.72, y), _label(4.47, y + 0.08, "τ_m", size=12, **up),
        _arrow(5.08, y, 5.5, y), _arrow(7.3, y, 8.0, y), _label(7.62, y + 0.08, "θ̇_m", size=12, **up),
        _arrow(8.8, y, 9.6, y), _label(9.4, y + 0.08, "θ_m", **up),
        _arrow(0.5, yb, 0.5, y - 0.18, colour=RED), _label(0.3, y - 0.22, "−", colour=RED, **below),
        _arrow(4.9, y + 1.0, 4.9, y + 0.18), _label(4.9, y + 1.02, "r τ_l (the load, through the gear)", size=12, **up),
        _label(5.1, y + 0.2, "−", **up),
        _label(1.8, y, "1/(R + L s)"), _label(3.7, y, "K_m"), _label(6.4, y, "1/(B_m + J s)"),
        _label(8.4, y, "1/s"), _label(4.7, yb, "K_b", colour=RED),
        _label(2.2, yb + 0.08, "v_b = K_b θ̇_m", size=12, colour=RED, **up),
        _label(1.8, y - 0.45, f"R = {fmt(act.R)} Ω<br>L = {fmt(1e3 * act.L)} mH", size=11, colour=GREY, **below),
        _label(3.7, y - 0.45, f"{fmt(act.Km)}<br>N·m/A", size=11, colour=GREY, **below),
        _label(6.4, y - 0.45, f"B_m = {fmt(act.Bm)}<br>J = J_eff = {fmt(J)}", size=11, colour=GREY, **below),
        _label(4.7, yb - 0.38, f"{fmt(act.Kb)} V·s/rad", size=11, colour=RED, **below),
        _label(4.7, -0.45, f"SI units. Physical feedback: K_b K_m/R = {fmt(act.Kb * act.Km / act.R)} N·m·s/rad adds to "
                         f"B_m<br>B_eff = B_m + K_b K_m/R = {fmt(act.B_eff)} N·m·s/rad", size=12, colour=RED,
               yanchor="bottom"),
    ]
    hidden = {"visible": False, "fixedrange": True}
    layout = {
        "title": "The motor as a block diagram (physical feedback in red)",
        "xaxis": {**hidden, "range": [-0.3, 9.7]}, "yaxis": {**hidden, "range": [-0.5, 4.0]},
        "shapes": shapes, "annotations": notes, "showlegend": False,
        "margin": {"l": 8, "r": 8, "t": 40, "b": 8},
    }
    # the two summing junctions, as points to hover (what each one adds up)
    junctions = {"type": "scatter", "x": [0.5, 4.9], "y": [y, y], "mode": "markers", "name": "junctions",
                 "marker": {"size": 14, "color": "rgba(0,0,0,0)"}, "hoverinfo": "text",
                 "text": ["v − v_b drives the armature current", "τ_m − r τ_l accelerates the rotor"]}
    return _spec([junctions], layout, place_notes=False)

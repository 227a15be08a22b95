"""Plots of the feedback schemes in x (course II.2.2–II.2.3) and of the contact preview: the schemes
compared on one path, the tip's response to a small step in two poses, the operational-space
inertia along the path, the tracking error against the model's period, the contact force
against a wall. Pure functions of the data they draw."""
from __future__ import annotations

import numpy as np

from app.figures.common import BLUE, GREY, ORANGE, RED, _axis, _note, _spec, _thin, fmt

MARGIN = {"l": 70, "r": 16, "t": 76, "b": 46}
COLORS = (BLUE, ORANGE, "#2f9e44", "#7048e8", GREY)


def _line(x, y, name: str, color: str, axis: str = "", width: float = 2.0, dash: str = "solid",
          legend: bool = True, group: str | None = None) -> dict:
    x, y = _thin(np.asarray(x, float), np.asarray(y, float))
    return {"type": "scatter", "x": x, "y": y, "mode": "lines", "name": name, "legendgroup": group or name,
            "showlegend": legend, "line": {"color": color, "width": width, "dash": dash},
            "xaxis": f"x{axis}", "yaxis": f"y{axis}"}


def _two_rows(top: str, bottom: str, duration: float, **bottom_axis) -> dict:
    return {"xaxis": _axis("", anchor="y", range=[0, duration], showticklabels=False),
            "yaxis": _axis(top, domain=[0.56, 1.0], rangemode="tozero"),
            "xaxis2": _axis("t [s]", anchor="y2", range=[0, duration], matches="x"),
            "yaxis2": _axis(bottom, domain=[0.0, 0.46], **bottom_axis)}


def scheme_compare_spec(runs: list[tuple], duration: float) -> dict:
    """runs: (name, t, |x* − x| in m, speed over limit (N,) — the largest |q̇_k| / q̇_max,k —,
    stable, own). Top: the tip's error; below: the joint speed nearest its limit, 1 dotted."""
    data, notes = [], []
    for i, (name, t, err, ratio, stable, own) in enumerate(runs):
        color = COLORS[i % len(COLORS)]
        width = 3.0 if own else 1.8
        label = name + (" · this page" if own else "")
        data.append(_line(t, 1000 * np.asarray(err), label, color, "", width, group=label))
        data.append(_line(t, ratio, label, color, "2", width, legend=False, group=label))
        if not stable:
            notes.append(_note(f"{name}: UNSTABLE", y=0.98 - 0.06 * len(notes)))
    shapes = [{"type": "line", "xref": "x2 domain", "yref": "y2", "x0": 0, "x1": 1, "y0": 1, "y1": 1,
               "line": {"color": RED, "width": 1.2, "dash": "dot"}}]
    layout = {"title": "Schemes on one path: tip error, joint speed / limit",
              **_two_rows("|x* − x| [mm]", "|q̇| / limit", duration, rangemode="tozero"),
              "shapes": shapes, "annotations": notes, "margin": MARGIN}
    return _spec(data, layout)


def tip_step_spec(runs: list[tuple], duration: float, step_mm: float) -> dict:
    """runs: (name, t, the tip's displacement along the step over the step (1 = arrived), the
    linear model's ω (rad/s) or None). The same small step of x*, in each pose."""
    data, notes = [], []
    for i, (name, t, y, omega) in enumerate(runs):
        data.append(_line(t, y, name, COLORS[i % len(COLORS)], width=2.4))
        if omega is not None:
            notes.append(_note(f"{name}: ω ≈ √(K_px uᵀΛ⁻¹u) = {fmt(omega)} rad/s", y=0.30 - 0.07 * i,
                               color=COLORS[i % len(COLORS)]))
    shapes = [{"type": "line", "xref": "x domain", "yref": "y", "x0": 0, "x1": 1, "y0": 1, "y1": 1,
               "line": {"color": GREY, "width": 1, "dash": "dot"}}]
    layout = {"title": f"Transpose scheme: a {fmt(step_mm)} mm step of x*, two poses",
              "xaxis": _axis("t [s]", range=[0, duration]), "yaxis": _axis("displacement / step", rangemode="tozero"),
              "shapes": shapes, "annotations": notes, "margin": MARGIN}
    return _spec(data, layout)


def inertia_spec(t, sigma, exact, damped, damping: float, threshold: float, duration: float, unit: str) -> dict:
    """Along q*(t): σ_min of J (top) and the largest eigenvalue of M = J⁻ᵀ D J⁻¹ and of the damped
    M̂ = J⁺ᵀ D J⁺ (below, log axis, kg)."""
    data = [_line(t, sigma, "σ_min of J", BLUE, "", 2.4),
            _line(t, exact, "λ_max of M = J⁻ᵀ D J⁻¹", ORANGE, "2", 2.4)]
    if damping > 0:
        data.append(_line(t, damped, f"λ_max of M̂ with λ = {fmt(damping)} m", "#2f9e44", "2", 2.4, "dash"))
    shapes = [{"type": "line", "xref": "x domain", "yref": "y", "x0": 0, "x1": 1, "y0": threshold, "y1": threshold,
               "line": {"color": RED, "width": 1.2, "dash": "dot"}}]
    notes = [_note(f"warning below σ_min = {fmt(threshold)} {unit}", y=0.62, color=RED)]
    layout = {"title": "Near a singularity the tip's inertia M(q) grows without bound",
              **_two_rows(f"σ_min [{unit}]", "λ_max [kg]", duration, type="log", dtick=1),
              "shapes": shapes, "annotations": notes, "margin": MARGIN}
    return _spec(data, layout)


def period_sweep_spec(periods, errors, page_period: float, page_error: float | None) -> dict:
    """The largest |x* − x| (mm) against the model's period (ms), the page's own run marked."""
    periods, errors = np.asarray(periods, float), np.asarray(errors, float)
    data = [{"type": "scatter", "x": (1000 * periods).tolist(), "y": (1000 * errors).tolist(), "mode": "lines+markers",
             "name": "max |x* − x|, same path and gains", "line": {"color": BLUE, "width": 2.2}}]
    if page_error is not None:
        data.append({"type": "scatter", "x": [1000 * page_period], "y": [1000 * page_error], "mode": "markers",
                     "name": "this page", "marker": {"color": ORANGE, "size": 13, "symbol": "diamond"}})
    layout = {"title": "Two rates: the tracking error against the period of M̂, V̂, Ĝ",
              "xaxis": _axis("model period [ms] (controller: 1 ms)", rangemode="tozero"),
              "yaxis": _axis("max |x* − x| [mm]", rangemode="tozero"), "margin": MARGIN}
    return _spec(data, layout)


def contact_spec(t, force, depth, predicted: float, duration: float, saturated_at_end: bool = False) -> dict:
    """The wall's force on the tip (N) with the predicted rest force, and how deep the tip is in
    the wall (mm, < 0: off it); saturated_at_end: a drive still clipped at the last step."""
    data = [_line(t, force, "contact force", BLUE, "", 2.4),
            _line([0, duration], [predicted, predicted], "at rest, predicted (springs in series)", ORANGE, "", 1.6,
                  "dash"),
            _line(t, 1000 * np.asarray(depth), "depth in the wall", "#7048e8", "2", 2.2)]
    shapes = [{"type": "line", "xref": "x2 domain", "yref": "y2", "x0": 0, "x1": 1, "y0": 0, "y1": 0,
               "line": {"color": GREY, "width": 1, "dash": "dot"}}]
    notes = []
    if saturated_at_end:
        notes.append(_note("a drive is saturated at the end: it cannot hold the springs' force", y=0.98))
    deepest = max(1.0, 1000 * float(np.max(depth))) if len(depth) else 1.0   # the axis shows the contact, not the approach
    layout = {"title": "Pushing on the wall: the contact force and the tip's depth",
              **_two_rows("F [N]", "depth [mm]", duration, range=[-2.0 * deepest, 1.4 * deepest]),
              "shapes": shapes, "annotations": notes, "margin": MARGIN}
    return _spec(data, layout)

"""The arm held at a pose (course II.1): the planar arm's singular values and manipulability
against q2, the current q2 marked; the singularity banner's text; the readout of the pose and of
the IGM's solutions for a target (Markdown). Pure functions of the data they draw."""
from __future__ import annotations

import numpy as np

from app.figures.common import BLUE, GREEN, GREY, ORANGE, RED, _axis, _spec, fmt


def sigma_against_q2_spec(q2: np.ndarray, sigma: np.ndarray, w: np.ndarray, q2_now: float,
                          sigma_now: np.ndarray, w_now: float, threshold: float,
                          limits: tuple[float, float]) -> dict:
    """σ₁, σ₂ (m/rad) and w = √det(J Jᵀ) (m²/rad²) against q2 over its range (q1 plays no part),
    the threshold of the singularity warning, joint 2's limits, the current pose marked."""
    deg = np.degrees(np.asarray(q2, float))
    data = [
        {"type": "scatter", "x": deg, "y": sigma[:, 0], "mode": "lines", "name": "σ₁",
         "line": {"color": BLUE, "width": 2}},
        {"type": "scatter", "x": deg, "y": sigma[:, 1], "mode": "lines", "name": "σ₂ = σ_min",
         "line": {"color": ORANGE, "width": 2}},
        {"type": "scatter", "x": deg, "y": w, "mode": "lines", "name": "w = σ₁σ₂",
         "line": {"color": GREEN, "width": 2, "dash": "dash"}},
        {"type": "scatter", "x": [float(np.degrees(q2_now))] * 3, "y": [float(sigma_now[0]), float(sigma_now[1]), w_now],
         "mode": "markers", "name": "this pose", "marker": {"symbol": "diamond", "size": 10, "color": RED}},
    ]
    shapes = [{"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": threshold, "y1": threshold,
               "line": {"color": RED, "width": 1, "dash": "dot"}}]
    shapes += [{"type": "line", "xref": "x", "yref": "paper", "x0": float(np.degrees(v)), "x1": float(np.degrees(v)),
                "y0": 0, "y1": 1, "line": {"color": GREY, "width": 1, "dash": "dot"}} for v in limits]
    data.append({"type": "scatter", "x": [None], "y": [None], "mode": "lines",
                 "name": f"warning: σ_min < {fmt(threshold)}", "line": {"color": RED, "width": 1, "dash": "dot"}})
    top = 1.08 * float(max(np.max(sigma), np.max(w)))
    lo, hi = (float(np.degrees(v)) for v in limits)
    layout = {"title": "Singular values and manipulability against q₂ (q₁ plays no part)",
              "xaxis": _axis("q₂ [deg]", range=[lo - 5, hi + 5]), "yaxis": _axis("σ [m/rad] · w [m²/rad²]",
                                                                               range=[0, top]),
              "shapes": shapes, "margin": {"l": 62, "r": 16, "t": 84, "b": 46}}
    return _spec(data, layout)


def pose_banner(kind: str, sigma_min: float, unit: str, direction: np.ndarray) -> str:
    """The banner of a singular pose: its kind, σ_min, the direction the tip loses (the planar
    arm's tip velocity; the PUMA's twist [v; ω], world axes) and the least joint speed that 0.1
    along it (m/s; rad/s for ω) asks for: 0.1/σ_min."""
    d = np.asarray(direction, float)
    vec = lambda x: "(" + ", ".join(fmt(float(c)) for c in x) + ")"   # noqa: E731
    lost = f"move along {vec(d[:3])}" if d.size == 3 or not np.any(np.abs(d[3:]) > 1e-6) else \
        f"follow the twist [v; ω] = [{vec(d[:3])}; {vec(d[3:])}]"
    speed = ("no joint speed gives it" if sigma_min <= 1e-9 else
             f"it takes joint speeds of 0.1/σ_min = {fmt(0.1 / sigma_min)} rad/s")
    return (f"⚠️ **Near the {kind} singularity: σ_min = {sigma_min:.3g} {unit}.** The tip can hardly {lost} "
            f"(world axes): to go 0.1 that way a second, {speed}.")


def _deg(q) -> str:
    return ", ".join(f"{fmt(float(v))} ({fmt(float(np.degrees(v)))}°)" for v in q)


def pose_readout(q, x, reach: float, sigma, w: float, unit: str, aspect: str, singular: str | None,
                 B, B_reach: float, reason: str | None, solutions) -> str:
    """The pose (q, the tip, σ, w, singularity, aspect) and B's IGM solutions, as Markdown."""
    vec = ", ".join(fmt(float(c)) for c in x)
    lines = [f"**The arm**: q = {_deg(q)} rad; tip at ({vec}) m, {fmt(reach)} m from the shoulder; "
             f"aspect **{aspect}**.",
             f"σ = {', '.join(fmt(float(s)) for s in sigma)} {unit}; manipulability w = {fmt(w)}; "
             + (f"**{singular}**." if singular else "not singular."),
             f"**B** = ({', '.join(fmt(float(c)) for c in B)}) m, {fmt(B_reach)} m from the shoulder: "
             + (f"out of reach, {reason}." if reason else f"{sum(s.usable for s in solutions)} IGM solution(s) "
                "within the limits:")]
    rows = [f"| {s.aspect} | {_deg(s.q)} | {'yes' if s.usable else s.reason} |" for s in solutions]
    if rows:
        lines.append("| aspect | q [rad] | usable |\n|---|---|---|\n" + "\n".join(rows))
    return "\n\n".join(lines)

"""A joint along a simulated motion (course I.1): its effective inertia J_eff(q(t)) against
the range over the joint ranges, and the parts of its disturbance d_k."""
from __future__ import annotations

import numpy as np

from app.figures.common import BLUE, GREEN, GREY, ORANGE, RED, _axis, _note, _spec, fmt
from app.figures.data import JointMotion

PURPLE = "#7048e8"
J_UNIT, J_SCALE = "10⁻⁴ kg·m²", 1e-4


def _unstable_note(m: JointMotion) -> list[dict]:
    if m.unstable is None:
        return []
    return [_note("simulated robot: UNSTABLE — " + (m.unstable or "it diverges"), y=0.9)]


def j_eff_motion_spec(m: JointMotion, least: float, mean: float, worst: float) -> dict:
    """J_eff(q(t)) = J_m + r² d_kk(q(t)) of the joint along the simulated motion, with the mean,
    worst case and least value over the joint ranges [kg·m²]; below, the joints that moved."""
    k = m.joint
    data, notes = [], _unstable_note(m)
    if m.t is not None:
        data.append({"type": "scatter", "x": m.t, "y": m.j_eff / J_SCALE, "mode": "lines",
                     "name": f"J_eff(q(t)), joint {k + 1}", "line": {"color": BLUE, "width": 2.5},
                     "xaxis": "x", "yaxis": "y"})
        moved = [j for j in range(m.q.shape[1]) if np.ptp(m.q[:, j]) > 1e-3]
        palette = [BLUE, ORANGE, GREEN, RED, PURPLE, GREY]
        for j in moved:
            data.append({"type": "scatter", "x": m.t, "y": np.degrees(m.q[:, j]), "mode": "lines",
                         "name": f"q{j + 1}", "line": {"color": palette[j % 6], "width": 1.6},
                         "xaxis": "x2", "yaxis": "y2"})
    t_end = m.t_end
    shapes = []
    for value, label, colour, dash in ((worst, "worst case", RED, "dash"), (mean, "mean", GREEN, "dash"),
                                       (least, "least", GREY, "dot")):
        shapes.append({"type": "line", "xref": "x domain", "yref": "y", "x0": 0, "x1": 1,
                       "y0": value / J_SCALE, "y1": value / J_SCALE, "line": {"color": colour, "width": 1.4, "dash": dash}})
        notes.append({"text": f"{label} {fmt(value / J_SCALE)}", "xref": "x domain", "yref": "y", "x": 1.0,
                      "y": value / J_SCALE, "xanchor": "right", "yanchor": "bottom", "showarrow": False,
                      "font": {"size": 11, "color": colour}})
    spread = (worst - least) / mean
    notes.append(_note(f"spread (max − min)/mean = {fmt(100 * spread)} %", y=1.0, color=GREY, x=0.0,
                       xanchor="left"))
    notes[-1]["font"]["size"] = 12
    notes[-1]["yref"] = "y domain"
    pad = 0.08 * (worst - least) + 0.02 * mean
    layout = {
        "title": f"Effective inertia of joint {k + 1} along the motion",
        "xaxis": _axis("", anchor="y", matches="x2", showticklabels=False, range=[0, t_end]),
        "yaxis": _axis(f"J_eff [{J_UNIT}]", domain=[0.38, 1.0],
                       range=[(least - pad) / J_SCALE, (worst + 2 * pad) / J_SCALE]),
        "xaxis2": _axis("t [s]", anchor="y2", range=[0, t_end]),
        "yaxis2": _axis("q [deg]", domain=[0.0, 0.28], nticks=5),
        "shapes": shapes, "annotations": notes, "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    return _spec(data, layout)


def disturbance_parts_spec(m: JointMotion) -> dict:
    """d_k(t) of the joint [N·m, link side] split as in the course: Σ_{j≠k} d_kj q̈_j (coupling),
    Σ_l c_kl q̇_l (Coriolis and centrifugal), g_k (gravity), their sum; and d_kk q̈_k, the part
    of the joint's own inertia that J_eff carries."""
    k, r = m.joint, m.r
    data, notes = [], _unstable_note(m)
    if m.t is not None:
        p = m.parts
        for y, name, colour, dash, width in (
                (p.gravity, "gravity g_k", GREEN, "solid", 2.0),
                (p.coupling, "coupling Σ d_kj q̈_j", RED, "solid", 2.0),
                (p.velocity, "Coriolis + centrifugal", PURPLE, "solid", 2.0),
                (p.total, "d_k (sum)", BLUE, "solid", 3.0),
                (m.own, "d_kk q̈_k (in J_eff)", GREY, "dot", 1.8)):
            data.append({"type": "scatter", "x": m.t, "y": y, "mode": "lines", "name": name,
                         "line": {"color": colour, "width": width, "dash": dash}})
        peak = float(np.max(np.abs(p.total)))
        ys = np.concatenate([p.gravity, p.coupling, p.velocity, p.total, m.own])
        lo, hi = float(np.min(ys)), float(np.max(ys))
        span = max(hi - lo, 1e-6)
        y_range = [lo - 0.05 * span, hi + 0.25 * span]     # room for the note above the curves
        notes.append(_note(f"on the motor: r·d_k up to {fmt(r * peak)} N·m (r = 1/{fmt(1 / r)}); j ≠ k",
                           y=1.0, color=BLUE))
        notes[-1]["yref"] = "y domain"
        notes[-1]["font"]["size"] = 12
    t_end = m.t_end
    layout = {
        "title": f"Disturbance d_k on joint {k + 1} (link side)",
        "xaxis": _axis("t [s]", range=[0, t_end]),
        "yaxis": _axis("torque [N·m]", **({"range": y_range} if m.t is not None else {})),
        "annotations": notes, "margin": {"l": 62, "r": 16, "t": 84, "b": 46},
    }
    return _spec(data, layout)

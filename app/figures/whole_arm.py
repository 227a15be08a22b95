"""Plots of the PD on the whole arm (course I.4.1): the Lyapunov function V over the hold, and
the rest error against K_p (the fixed point of K_p ε = g(q* − ε) − ĝ(q* − ε)) with the simulated
end of the run marked. Pure functions of the data they draw."""
from __future__ import annotations

import math

import numpy as np

from app.figures.common import _SUPERSCRIPT, BLUE, ROUNDING_ZERO, GREEN, GREY, ORANGE, PURPLE, RED, _axis, _note, _spec, _thin, fmt

JOINT_COLORS = (BLUE, ORANGE, GREEN, PURPLE, RED, GREY)
V_FLOOR = 1e-9          # V − V_rest below this share of its value at the hold's start is drawn at the floor
EPS_FLOOR_MRAD = 1e-3   # a rest error below 1 µrad is drawn at this floor of the log axis


def rise_text(rise: float, start: float) -> str:
    """V's largest rise in J as a number even at round-off (fmt would show 0 there), and said to
    be round-off when it is below 10⁻⁹ of V."""
    if rise <= 0:
        return "0 J"
    if rise >= ROUNDING_ZERO:
        text = fmt(rise, unit="J")
    else:
        mant, exp = f"{rise:.1e}".split("e")
        text = f"{mant}×10{str(int(exp)).translate(_SUPERSCRIPT)} J"
    return text + (" (round-off)" if rise < 1e-9 * max(abs(start), 1.0) else "")


def lyapunov_spec(t: np.ndarray, excess: np.ndarray, kinetic: np.ndarray, rise: float, start: float,
                  rest_known: bool = True) -> dict:
    """V − V_rest and the kinetic energy ½ q̇ᵀ D q̇ over the hold [J] on a log axis (V falls by
    orders of magnitude), with V's largest rise over the hold in a note. excess: V minus its
    value at the rest point (rest_known False: minus its least value along the run)."""
    t = np.asarray(t, float)
    floor = V_FLOOR * max(float(excess[0]) if len(excess) else 0.0, 1e-300)
    y_v = np.maximum(np.asarray(excess, float), floor)
    y_k = np.maximum(np.asarray(kinetic, float), floor)
    tv, yv = _thin(t, y_v)
    tk, yk = _thin(t, y_k)
    what = "V − V_rest" if rest_known else "V − its least value"
    data = [
        {"type": "scatter", "x": tk, "y": yk, "mode": "lines", "name": "½ q̇ᵀD(q)q̇ (the kinetic part)",
         "line": {"color": GREY, "width": 1.5, "dash": "dash"}},
        {"type": "scatter", "x": tv, "y": yv, "mode": "lines", "name": what, "line": {"color": BLUE, "width": 3}},
    ]
    note = f"largest rise of V over the hold: {rise_text(rise, start)}"
    layout = {"title": f"Lyapunov function while q* holds: {what} (log)",
              "xaxis": _axis("t [s]", range=[float(t[0]), float(t[-1])]),
              "yaxis": _axis(f"{what} [J] (log)", type="log", exponentformat="power"),
              "annotations": [_note(note, color=BLUE)],
              "margin": {"l": 70, "r": 16, "t": 76, "b": 46}}
    return _spec(data, layout)


def rest_error_spec(kp: np.ndarray, pd: np.ndarray, pd_gravity: np.ndarray | None, joints: tuple[int, ...],
                    kp_now: float, simulated: np.ndarray | None) -> dict:
    """|ε_k| [mrad] of the rest point against K_p (log–log), one colour per shown joint: PD alone
    (solid) and, when ĝ ≠ g, PD + ĝ (dashed); the simulated |q* − q| at the end of the page's run
    marked at K_p = kp_now. pd, pd_gravity: (len(kp), nq) in rad, NaN where no rest
    point is found; simulated: (nq,) rad or None."""
    data, notes = [], []
    for k in joints:
        c = JOINT_COLORS[(k - 1) % len(JOINT_COLORS)]
        for eps, dash, law in ((pd, "solid", "PD alone"), (pd_gravity, "dash", "PD + ĝ")):
            if eps is None:
                continue
            y = 1000 * np.abs(eps[:, k - 1])
            ok = np.isfinite(y) & (y > 0)
            data.append({"type": "scatter", "x": kp[ok], "y": np.maximum(y[ok], EPS_FLOOR_MRAD), "mode": "lines",
                         "name": f"joint {k} · {law}", "line": {"color": c, "width": 2.5 if dash == "solid" else 2,
                                                               "dash": dash}})
    if pd_gravity is None:
        notes.append(_note("PD + ĝ with ĝ = g: the rest point is q* (ε = 0)", color=GREEN))
    if simulated is not None:
        for k in joints:
            e = 1000 * abs(float(simulated[k - 1]))
            c = JOINT_COLORS[(k - 1) % len(JOINT_COLORS)]
            data.append({"type": "scatter", "x": [kp_now], "y": [max(e, EPS_FLOOR_MRAD)], "mode": "markers",
                         "name": f"joint {k} · simulated: {fmt(e)} mrad",
                         "marker": {"symbol": "diamond", "size": 12, "color": c, "line": {"color": "white", "width": 1}}})
        if any(1000 * abs(float(simulated[k - 1])) < EPS_FLOOR_MRAD for k in joints):
            notes.append(_note(f"simulated |e| below {fmt(EPS_FLOOR_MRAD)} mrad: drawn at that floor",
                               color=GREY, y=0.9))
    shapes = [{"type": "line", "xref": "x", "yref": "paper", "x0": kp_now, "x1": kp_now, "y0": 0, "y1": 1,
               "line": {"color": RED, "width": 1, "dash": "dot"}}]
    ys = np.concatenate([np.asarray(d["y"], float) for d in data]) if data else np.array([1.0])
    lo, hi = math.log10(ys.min()), math.log10(ys.max())
    layout = {"title": "Rest error against K_p: K_p ε = g(q* − ε) − ĝ(q* − ε)",
              "xaxis": _axis("K_p [N·m/rad] (log)", type="log"),
              "yaxis": _axis("|ε| at rest [mrad] (log)", type="log", range=[lo - 0.2, hi + 0.2]),
              "shapes": shapes, "annotations": notes, "margin": {"l": 70, "r": 16, "t": 100, "b": 50},
              "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}}}
    return _spec(data, layout)

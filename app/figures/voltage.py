"""The armature voltage of a run against the drive's limits, its saturated intervals shaded,
optionally over a second run (e.g. without the derivative filter)."""
from __future__ import annotations

import numpy as np

from app.figures.common import BLUE, GREY, RED, _axis, _limits, _note, _spec, _thin, fmt
from app.figures.data import Frame, Run

MAX_SHADED = 40                                    # saturated intervals drawn (the rest merged)


def saturated_intervals(t: np.ndarray, sat: np.ndarray, max_n: int = MAX_SHADED) -> list[tuple[float, float]]:
    """[(t_start, t_end)] of the runs where sat is True; when there are more than max_n, the
    closest runs are merged until max_n remain (so noise cannot flood the figure)."""
    sat = np.asarray(sat, bool)
    if not sat.any():
        return []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], sat.astype(int), [0]])))
    starts, ends = edges[0::2], edges[1::2] - 1
    runs = [[float(t[i]), float(t[j])] for i, j in zip(starts, ends)]
    while len(runs) > max_n:
        gaps = [runs[i + 1][0] - runs[i][1] for i in range(len(runs) - 1)]
        i = int(np.argmin(gaps))
        runs[i][1] = runs[i + 1][1]
        del runs[i + 1]
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    return [(a, b + dt) for a, b in runs]


def voltage_spec(frame: Frame, tau: float, s: Run | None, s_plain: Run | None = None,
                 plain_label: str = "") -> dict:
    """Armature voltage v(t) of the run s with the drive's limits ±v_max (dotted) and the
    intervals where the limit clipped the command (s.saturated) shaded; s_plain, if given, drawn
    beneath in grey (e.g. the same run without the derivative filter τ)."""
    v_max = frame.v_max
    data: list[dict] = []
    shapes: list[dict] = _limits(v_max, "paper", "y", 1.2)
    notes = [{"text": f"±v_max = ±{v_max:g} V", "xref": "paper", "yref": "y", "x": 1.0, "y": v_max,
              "xanchor": "right", "yanchor": "bottom", "showarrow": False, "font": {"size": 11, "color": RED}}]
    if s_plain is not None and len(s_plain.t):
        tp, vp = _thin(s_plain.t, s_plain.v, n=800)
        data.append({"type": "scatter", "x": tp, "y": vp, "mode": "lines", "name": plain_label,
                     "line": {"color": "#adb5bd", "width": 1.4}})
    if s is not None and len(s.t):
        ts, vs = _thin(s.t, s.v, n=800)
        label = "v, simulated" + (f" ({_filter_text(tau)})" if s_plain is not None else "")
        data.append({"type": "scatter", "x": ts, "y": vs, "mode": "lines", "name": label,
                     "line": {"color": BLUE, "width": 2}})
        sat = s.saturated
        runs = saturated_intervals(s.t, sat)
        for x0, x1 in runs:
            shapes.append({"type": "rect", "xref": "x", "yref": "paper", "x0": x0, "x1": x1, "y0": 0, "y1": 1,
                           "fillcolor": "rgba(214,51,108,0.13)", "line": {"width": 0}, "layer": "below"})
        if runs:
            data.append({"type": "scatter", "x": [None], "y": [None], "mode": "markers", "name": "saturated",
                         "marker": {"symbol": "square", "size": 12, "color": "rgba(214,51,108,0.35)"}})
            notes.append(_note(f"saturated {1000 * float(sat.sum()) * frame.dt:.0f} ms of {1000 * frame.duration:.0f} ms",
                               y=0.02, color=RED))
            notes[-1]["yanchor"] = "bottom"
        if s_plain is not None and len(s_plain.t):
            notes.append(_note(f"rms v: {fmt(_rms(s.v))} V ({_filter_text(tau)}) vs {fmt(_rms(s_plain.v))} V "
                               f"({plain_label})", y=0.98, color="#222", x=0.01, xanchor="left"))
    runs_v = [np.abs(x.v) for x in (s, s_plain) if x is not None and len(x.t)]
    if s_plain is not None and runs_v:
        # the filter's story is the noise: scale on the bulk of the samples, the kick may leave
        typical = max(float(np.percentile(v, 99.0)) for v in runs_v)
        peak = max(float(np.max(v)) for v in runs_v)
        top = 1.3 * max(typical, 1e-3 * v_max)
        if peak > top:
            notes.append(_note(f"peak {fmt(peak)} V off scale (the derivative kick)", y=0.02, color=GREY))
            notes[-1]["yanchor"] = "bottom"
        top = min(top, 1.15 * v_max)
    else:
        top = 1.15 * v_max
    layout = {"title": "Armature voltage" + (" with and without the derivative filter" if s_plain else ""),
              "xaxis": _axis("t [s]", range=[0, frame.duration]), "yaxis": _axis("v [V]", range=[-top, top]),
              "shapes": shapes, "annotations": notes, "margin": {"l": 62, "r": 16, "t": 70, "b": 46}}
    return _spec(data, layout)


def _filter_text(tau: float) -> str:
    return f"τ = {1000 * tau:.3g} ms" if tau > 0 else "τ = 0"


def _rms(v: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(v)))) if len(v) else 0.0

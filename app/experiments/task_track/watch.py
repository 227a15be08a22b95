"""Singularity warnings along a run: σ_min of the task rows of J (app.analysis.kinematics) at a
modest rate, with hysteresis as the lab's notifications have it.

A warning starts when σ_min falls below the threshold and ends when it rises above 1.2 × the
threshold (not at the threshold itself, so that a σ_min hovering there gives one warning, not a
flicker). Each warning: t (when it started), t_end (when it ended; None: still on at the end),
and, at its least σ_min, sigma_min and the singularity's kind there (planar "stretched" /
"folded"; PUMA "elbow", "shoulder", "wrist").
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.analysis.kinematics import singularity

RATE = 100.0       # Hz: σ_min is sampled every 10 ms of the run
LEAVE = 1.2        # a warning ends above LEAVE × threshold


@dataclass(frozen=True, eq=False)
class SigmaTrace:
    t: np.ndarray        # s
    sigma: np.ndarray    # σ_min at t
    kind: tuple[str, ...]

    @property
    def least(self) -> tuple[float, float, str]:
        """(σ_min, its time, the kind there) at the least σ_min."""
        i = int(np.argmin(self.sigma))
        return float(self.sigma[i]), float(self.t[i]), self.kind[i]


def trace(robot, t, Q, rate: float = RATE) -> SigmaTrace:
    """σ_min and the kind at the samples of (t, Q) about `rate` Hz apart, the last one included."""
    t = np.asarray(t, float)
    step = max(1, int(round(1.0 / (rate * np.median(np.diff(t)))))) if t.size > 1 else 1
    idx = np.unique(np.append(np.arange(0, t.size, step), t.size - 1))
    sings = [singularity(robot, Q[i], np.inf) for i in idx]
    return SigmaTrace(t[idx], np.array([s.sigma_min for s in sings]), tuple(s.kind for s in sings))


def warnings(tr: SigmaTrace, threshold: float) -> list[dict]:
    out, on = [], None
    for t, sigma, kind in zip(tr.t, tr.sigma, tr.kind):
        if on is None and sigma < threshold:
            on = {"t": float(t), "t_end": None, "kind": kind, "sigma_min": float(sigma)}
            out.append(on)
        elif on is not None:
            if sigma < on["sigma_min"]:
                on.update(kind=kind, sigma_min=float(sigma))
            if sigma > LEAVE * threshold:
                on["t_end"], on = float(t), None
    return out

"""The error dynamics the laws of course I.4 promise, as closed forms to draw over a simulation.

Feedback linearization with the exact model leaves every joint with
    ë + 2ζω_n ė + ω_n² e = 0,
so from e(0) = e0, ė(0) = 0 (the arm at rest, the motion starting from rest):
    ζ < 1:  e = e0 e^{−ζω_n t} (cos ω_d t + ζω_n/ω_d sin ω_d t),   ω_d = ω_n √(1 − ζ²)
    ζ = 1:  e = e0 (1 + ω_n t) e^{−ω_n t}
    ζ > 1:  e = e0 (r₂ e^{r₁ t} − r₁ e^{r₂ t}) / (r₂ − r₁),  r₁,₂ = −ω_n (ζ ∓ √(ζ² − 1))
and the error overshoots zero by exp(−ζπ/√(1 − ζ²)) of e0 (ζ < 1), never for ζ ≥ 1.
On a sliding surface s = ė + Λe = 0 the error decays as e0 e^{−Λt}.
"""
from __future__ import annotations

import math

import numpy as np


def second_order_error(t, e0, wn, zeta) -> np.ndarray:
    """e(t) of ë + 2ζω_n ė + ω_n² e = 0 from (e0, 0); t (m,), e0, wn, zeta (n,) → (m, n)."""
    t = np.asarray(t, float)[:, None]
    e0, wn, zeta = (np.broadcast_to(np.asarray(x, float), np.shape(e0)) for x in (e0, wn, zeta))
    out = np.empty((t.shape[0], e0.size))
    for k in range(e0.size):
        w, z, tk = wn[k], zeta[k], t[:, 0]
        if abs(z - 1.0) < 1e-9:
            shape = (1 + w * tk) * np.exp(-w * tk)
        elif z < 1.0:
            wd = w * math.sqrt(1 - z * z)
            shape = np.exp(-z * w * tk) * (np.cos(wd * tk) + z * w / wd * np.sin(wd * tk))
        else:
            root = math.sqrt(z * z - 1)
            r1, r2 = -w * (z - root), -w * (z + root)
            shape = (r2 * np.exp(r1 * tk) - r1 * np.exp(r2 * tk)) / (r2 - r1)
        out[:, k] = e0[k] * shape
    return out


def error_overshoot(zeta: float) -> float:
    """How far the error swings past zero, as a fraction of e0 (0 for ζ ≥ 1)."""
    return 0.0 if zeta >= 1 else math.exp(-zeta * math.pi / math.sqrt(1 - zeta * zeta))

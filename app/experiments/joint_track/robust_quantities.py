"""The named numbers of feedback linearization and sliding mode (course I.4.2–I.4.3), for
protocol.QUANTITIES: how far each joint's error swings past zero from its start, the layer's
bound φ/Λ, the error once inside the layer, the switching gain against what the reaching
condition needs, and how much the command chatters (in the run's metrics, chattering.py)."""
from __future__ import annotations

import numpy as np

from app.experiments.base import Quantity
from app.experiments.joint_track.scheduling import loop_along

NO_START = "— (no start error on this joint: e(0) = 0)"
NO_LAYER = "— (sliding mode with φ > 0, a stable run that stays in its layer)"
NO_K = "— (sliding mode, a stable run)"


def _overshoot(k: int):
    """max over the run of −e_k·sign(e_k(0)) / |e_k(0)|: the swing past zero, a fraction of e(0)."""
    def get(a, s):
        if s is None or not s.metrics.get("stable") or k >= s.result.error.shape[1]:
            return None
        e = s.result.error[:, k]
        if abs(e[0]) < 1e-9:
            return None
        return max(0.0, float(np.max(-e * np.sign(e[0]))) / abs(float(e[0])))
    return get


def _joint_metric(key: str, k: int, scale: float = 1.0):
    def get(a, s):
        v = None if s is None else s.metrics.get(key)
        return None if v is None or k >= len(v) or v[k] is None else scale * float(v[k])
    return get


def _sliding(a) -> bool:
    return a.exp.controller == "sliding-mode"


def _layer_bound(a, s):
    """max over the joints of φ/Λ (rad), sliding mode with φ > 0."""
    if not _sliding(a):
        return None
    b = np.asarray(a.exp.phi, float) / np.asarray(a.exp.lam, float)
    return float(np.max(b)) if np.all(b > 0) else None


def _k_margin(a, s):
    """min over the joints of K_k / K_needed,k: ≥ 1 where the reaching condition holds."""
    if not _sliding(a) or s is None or not s.metrics.get("K_needed"):
        return None
    return float(np.min(np.asarray(a.exp.K, float) / np.asarray(s.metrics["K_needed"], float)))


def _worst(key: str):
    return lambda a, s: None if s is None or not s.metrics.get(key) else float(max(s.metrics[key]))


QUANTITIES = tuple(q for k in range(6) for q in (
    Quantity(f"error_overshoot_j{k + 1}", f"how far joint {k + 1}'s error swings past zero, a fraction of e(0)", "",
             "sim", _overshoot(k), undefined=NO_START),
    Quantity(f"error_after_reach_j{k + 1}", f"largest |e| of joint {k + 1} once inside the boundary layer", "rad",
             "sim", _joint_metric("error_after_reach", k), undefined=NO_LAYER),
)) + (
    Quantity("layer_bound", "the boundary layer's bound φ/Λ on |e| (largest over the joints)", "rad", "linear",
             _layer_bound, undefined="— (sliding mode with φ > 0)"),
    Quantity("K_margin", "switching gain over the gain the reaching condition needs (smallest over the joints)", "",
             "sim", _k_margin, undefined=NO_K),
    Quantity("sign_changes", "how often per second the command turns back (the worst joint)", "1/s", "sim",
             _worst("sign_changes")),
    Quantity("control_tv", "total variation of the command per second (the worst joint)", "N·m/s | V/s", "sim",
             _worst("control_tv")),
)


def _loop(what: str, k: int, pick):
    """ω_n or ζ of joint k's reduced loop along q*(t) under the page's gain choice (gain-scheduled)."""
    def get(a, s):
        if a.exp.controller != "gain-scheduled" or k >= a.exp.robot.nq:
            return None
        L = loop_along(a.exp)
        values = getattr(L, what)["scheduled" if a.exp.schedule else "fixed"][:, k]
        return float(pick(values))
    return get


QUANTITIES += tuple(q for k in range(6) for q in (
    Quantity(f"wn_start_j{k + 1}", f"ω_n of joint {k + 1}'s loop at the start of the motion", "rad/s", "linear",
             _loop("wn", k, lambda v: v[0]), undefined="— (the gain-scheduled PD)"),
    Quantity(f"zeta_max_j{k + 1}", f"largest ζ of joint {k + 1}'s loop along the motion", "", "linear",
             _loop("zeta", k, np.max), undefined="— (the gain-scheduled PD)"),
))

"""The named numbers of the PD on the whole arm (course I.4.1), for protocol.QUANTITIES: the
predicted rest error ε per joint (app.experiments.joint_track.rest), how far the run ended from
it, and the Lyapunov function over the hold (app.experiments.joint_track.lyapunov, in the run's
metrics)."""
from __future__ import annotations

import numpy as np

from app.experiments.base import Quantity
from app.experiments.joint_track.rest import rest_error

NO_REST = "— (no rest point: pd or pd-gravity in torque mode after a quintic, K_p large enough)"
NO_V = "— (no Lyapunov function: a stable pd or pd-gravity run in torque mode after a quintic)"


def _rest(k: int):
    def get(a, s):
        eps = rest_error(a.exp)
        return None if eps is None or k >= len(eps) else abs(float(eps[k]))
    return get


def _rest_gap(a, s) -> float | None:
    """Largest |e_k(end) − ε_k| over the joints, rad: how far the run ended from the rest point."""
    eps = rest_error(a.exp)
    if eps is None or s is None or not s.metrics.get("stable", True):
        return None
    return float(np.max(np.abs(np.asarray(s.metrics["final_error"], float) - eps)))


def _metric(key: str):
    return lambda a, s: None if s is None or s.metrics.get(key) is None else float(s.metrics[key])


QUANTITIES = tuple(
    Quantity(f"rest_error_j{k + 1}", f"|ε| of joint {k + 1} at the rest point, K_p ε = g(q* − ε) − ĝ(q* − ε)",
             "rad", "linear", _rest(k), undefined=NO_REST) for k in range(6)
) + (
    Quantity("rest_gap", "largest |e(end) − ε| over the joints: the run's end against the rest point", "rad", "sim",
             _rest_gap, undefined=NO_REST),
    Quantity("V_increase", "largest rise of the Lyapunov function V over the hold", "J", "sim",
             _metric("V_increase"), undefined=NO_V),
    Quantity("V_hold_start", "the Lyapunov function V when q* stops (t = T_move)", "J", "sim",
             _metric("V_hold_start"), undefined=NO_V),
    Quantity("V_end", "the Lyapunov function V at the end of the run", "J", "sim", _metric("V_end"), undefined=NO_V),
)

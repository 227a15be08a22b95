"""The named numbers of the adaptive laws (course I.4.4), for protocol.QUANTITIES: how far the
estimate of the base parameters ended from the simulated arm's values, relative to where it
started; each base parameter's final estimate; and the tracking error of the run's last second
(the run's `error_envelope`, app.experiments.joint_track.chattering).

The estimate's error is measured as the Euclidean length of â − β over all base parameters (SI
units, as app.control.regressor names them), divided by that of â₀ − β: 1 at the start, 0 when
the estimate is exact. It is undefined when â₀ = β (nothing to learn: no payload, mass_scale 1)."""
from __future__ import annotations

import numpy as np

from app.experiments.base import Quantity

NO_ESTIMATE = "— (no estimate: adaptive-slotine-li or adaptive-rls runs it)"
NO_ERROR = "— (no estimate, or â₀ = β: the model is exact, there is nothing to learn)"
PARAMETERS_LISTED = 12      # estimate_1 … estimate_12 (the planar 2R has 9 base parameters)


def estimate_arrays(metrics: dict | None):
    """(true β, initial â₀, final â) of a run's `estimates`, or None."""
    est = None if metrics is None else metrics.get("estimates")
    if not est:
        return None
    return tuple(np.asarray(est[k], float) for k in ("true", "initial", "final"))


def relative_estimate_error(true, initial, estimate) -> float | None:
    """‖â − β‖ / ‖â₀ − β‖, None when ‖â₀ − β‖ is negligible against ‖β‖."""
    start = float(np.linalg.norm(np.asarray(initial) - true))
    if start <= 1e-9 * max(float(np.linalg.norm(true)), 1.0):
        return None
    return float(np.linalg.norm(np.asarray(estimate) - true)) / start


def _estimate_error(a, s) -> float | None:
    arrays = estimate_arrays(None if s is None else s.metrics)
    return None if arrays is None else relative_estimate_error(*arrays)


def _estimate(k: int):
    def get(a, s):
        arrays = estimate_arrays(None if s is None else s.metrics)
        return None if arrays is None or k >= len(arrays[2]) else float(arrays[2][k])
    return get


def last_second_error(metrics: dict | None) -> float | None:
    """Largest |e| of any joint over the run's last second (its error envelope's last row), rad."""
    env = None if metrics is None else metrics.get("error_envelope")
    if not env or not metrics.get("stable", True):
        return None
    return float(np.max(env[-1]))


def torque_limits(robot) -> np.ndarray:
    """Each drive's largest link torque in torque mode, K_m v_max / (R r), N·m."""
    return np.array([a.Km * a.v_max / (a.R * a.r) for a in robot.actuators])


def peak_torque_share(robot, metrics: dict | None) -> float | None:
    """max over the joints of peak |τ_k| / its drive's limit (1: the drive saturated)."""
    if metrics is None or metrics.get("peak_torque") is None:
        return None
    if metrics.get("saturated"):
        return 1.0
    return float(np.max(np.asarray(metrics["peak_torque"], float) / torque_limits(robot)))


QUANTITIES = (
    Quantity("peak_torque_share", "largest share of its drive's limit that any joint's torque reaches "
             "(1 = saturated)", "", "sim",
             lambda a, s: None if s is None or a.exp.mode != "torque" else peak_torque_share(a.exp.robot, s.metrics),
             undefined="— (torque mode only)"),
    Quantity("estimate_error", "‖â − β‖ / ‖â₀ − β‖ at the end of the run (base parameters)", "", "sim",
             _estimate_error, undefined=NO_ERROR),
    Quantity("last_second_error", "largest |q* − q| of any joint over the run's last second", "rad", "sim",
             lambda a, s: None if s is None else last_second_error(s.metrics), undefined="— (the run is unstable)"),
) + tuple(
    Quantity(f"estimate_{k + 1}", f"final estimate of base parameter {k + 1} (readout: its name and unit)", "SI",
             "sim", _estimate(k), undefined=NO_ESTIMATE) for k in range(PARAMETERS_LISTED)
)

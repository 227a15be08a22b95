"""Where the whole arm comes to rest under pd or pd-gravity while q* = q_to holds (course I.4.1,
torque mode): the fixed point ε of K_p ε = g(q* − ε) − ĝ(q* − ε), g the simulated arm's gravity
(payload and mass_scale included), ĝ the controller's model's for pd-gravity and none for pd
(app.analysis.whole_arm.pd_rest_error). Also the same ε over a range of K_p, for both laws."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.analysis.whole_arm import pd_rest_error

LAWS = ("pd", "pd-gravity")


def plant_of(exp):
    """The simulated robot (as app.experiments.joint_track.simulate.robots makes it)."""
    return exp.robot.variant(exp.payload, exp.mass_scale)


def compensated(exp, controller: str | None = None):
    """The robot whose gravity the law adds: the nominal model for pd-gravity, None for pd."""
    return exp.robot.variant() if (controller or exp.controller) == "pd-gravity" else None


def has_rest_point(exp, controller: str | None = None) -> bool:
    """Whether the fixed point describes the run's end: pd or pd-gravity, torque mode, a quintic."""
    return (controller or exp.controller) in LAWS and exp.mode == "torque" and exp.motion == "quintic"


def rest_error(exp, Kp=None, controller: str | None = None) -> np.ndarray | None:
    """ε = q* − q at rest (rad, per joint) of a resolved request (Kp: other gains than its own;
    controller: pd or pd-gravity instead of its own); None where has_rest_point fails or where
    Newton's method finds no rest point near q*."""
    if not has_rest_point(exp, controller):
        return None
    try:
        return pd_rest_error(plant_of(exp), exp.q_to, exp.Kp if Kp is None else Kp,
                             compensated=compensated(exp, controller))
    except ValueError:
        return None


def model_is_exact(exp) -> bool:
    """ĝ = g: the simulated arm is the model (no payload, mass_scale 1)."""
    return exp.payload == 0 and exp.mass_scale == 1


@dataclass(frozen=True)
class RestSweep:
    """The rest error ε [rad] against the gain: kp (n,) the swept K_p of joint 1 (the other joints'
    K_p in the request's proportions), pd and pd_gravity (n, nq), NaN where no rest point is found;
    pd_gravity is None when ĝ = g (then ε = 0 at every K_p)."""

    kp: np.ndarray
    pd: np.ndarray
    pd_gravity: np.ndarray | None


def rest_error_sweep(exp, kp_range: tuple[float, float], n: int = 41) -> RestSweep:
    """ε of both laws over n log-spaced values of K_p in kp_range (joint 1's gain)."""
    kp = np.geomspace(*kp_range, n)
    ratio = np.asarray(exp.Kp, float) / float(exp.Kp[0])

    def sweep(controller):
        rows = []
        for k in kp:
            e = rest_error(exp, k * ratio, controller)
            rows.append(np.full(len(ratio), np.nan) if e is None else e)
        return np.array(rows)

    return RestSweep(kp, sweep("pd"), None if model_is_exact(exp) else sweep("pd-gravity"))


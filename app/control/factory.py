"""Build a controller from a lesson's scenario: make_controller(kind, period, **params)."""
from __future__ import annotations

import inspect
from collections.abc import Callable

from .base import Controller
from .pd import P, PD, PDTacho
from .pid import PID
from .state_feedback import ObserverBasedFeedback, StateFeedback

BUILDERS: dict[str, Callable[..., Controller]] = {
    "p": P,
    "pd": PD,
    "tacho": PDTacho,
    "pid": PID,
    "state_feedback": StateFeedback.from_poles,
    "observer": ObserverBasedFeedback.from_poles,
    "lqr": StateFeedback.from_lqr,
}


def make_controller(kind: str, period: float, **params) -> Controller:
    """kind: one of BUILDERS; params: the keyword arguments of that builder after the period.

    "state_feedback", "observer" and "lqr" take sys, the joint model(s) from
    state_space.joint_state_space (one shared, or a list with one per joint), and
    poles / poles + observer_poles / Q + R.
    """
    if kind not in BUILDERS:
        raise ValueError(f"unknown controller kind {kind!r}; allowed: {', '.join(BUILDERS)}")
    builder = BUILDERS[kind]
    signature = list(inspect.signature(builder).parameters.values())[1:]  # after period
    allowed = [p.name for p in signature]
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ValueError(f"unknown parameter(s) {', '.join(unknown)} for controller kind {kind!r}; "
                         f"allowed: {', '.join(allowed)}")
    missing = [p.name for p in signature if p.default is inspect.Parameter.empty and p.name not in params]
    if missing:
        raise ValueError(f"controller kind {kind!r} needs the parameter(s) {', '.join(missing)}")
    return builder(period, **params)

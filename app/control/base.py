"""One interface for every joint controller.

A controller is a discrete-time system sampled every ``period`` seconds, vectorised over the
n joints it drives (gains are scalars or arrays of shape (n,)). It works in the loop's own
coordinates, which the simulator chooses: motor side (y = θ_m = q/r, u = armature voltage v)
for independent joint control with DC motors (course I.2), link side (y = q, u = τ) for
ideal joint torques (I.4, II).

Each sample the simulator calls, in this order:
    u = ctrl.output(t, y_ref, y_ref_dot, y, y_dot)   # the demand, from the current state
    ctrl.commit(u_applied)                           # after saturation: advance internal states
(the protocol app.physics.law.ControlLaw; a SampleController is called with
output_sample(sample) instead, which carries the whole state and q*, q̇*, q̈*)
so that integrators, filters and observers see the command that was really applied
(anti-windup by back-calculation and observers both need it). commit() advances the states
with the inputs of the latest output() call; output() may be called again before commit()
(it is a function of the state and its arguments), the last call wins. When the simulator
adds a feedforward to u, it commits only this controller's share: u_applied − feedforward.

All arrays have shape (n,). The error is e = y_ref − y. Before t = 0 the loop rests at its
initial reference; reset(n, e0) gets the error just before the first sample, so that a step
at t = 0 produces the impulse of a derivative of the error.

Linear analysis: the controllers with a continuous-time counterpart expose, for one joint
(the first element of vector gains), transfer_function() = C_y(s) and
reference_transfer_function() = C_r(s) in
    U(s) = C_r(s) Y*(s) − C_y(s) Y(s),
so that the loop transfer function is G·C_y, the closed loop is Y/Y* = G C_r / (1 + G C_y),
and C_r = C_y for a controller acting on the error alone.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from app.physics.law import ControlSample


class Controller(ABC):
    period: float
    uses_sample: ClassVar[bool] = False   # True: the simulator calls output_sample instead

    def __init__(self, period: float) -> None:
        if not period > 0:
            raise ValueError(f"controller period must be > 0, got {period!r}")
        self.period = float(period)

    @abstractmethod
    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        """Clear internal states for n joints. e0: the error before t = 0 (default 0)."""

    @abstractmethod
    def output(self, t: float, y_ref: np.ndarray, y_ref_dot: np.ndarray,
               y: np.ndarray, y_dot: np.ndarray) -> np.ndarray:
        """The command demanded at time t (before saturation). Must not change state."""

    def commit(self, u_applied: np.ndarray) -> None:
        """Advance internal states with the command actually applied (after saturation)."""


class SampleController(Controller):
    """A law that needs the whole sample (app.physics.law.ControlSample): measured q, q̇, i and
    the reference q*, q̇*, q̈*, link side and in controller coordinates. Model-based laws are
    given the controller's model of the robot at construction (it may differ from the robot
    that is simulated)."""

    uses_sample: ClassVar[bool] = True

    @abstractmethod
    def output_sample(self, sample: ControlSample) -> np.ndarray:
        """The command demanded at this sample (before saturation). Must not change state."""

    def output(self, t: float, y_ref: np.ndarray, y_ref_dot: np.ndarray,
               y: np.ndarray, y_dot: np.ndarray) -> np.ndarray:
        raise TypeError(f"{type(self).__name__} needs the reference's acceleration and the whole "
                        f"state: call output_sample(sample) (the simulator does)")

"""What the simulator asks of a control law: the protocol on the physics side.

app.physics imports nothing from app.control; app.control.base.Controller satisfies these
protocols (and so can any object with the same methods, e.g. app.control.timing.TimedLaw).

Every sample the simulator calls
    u = law.output(t, y_ref, y_ref_dot, y, y_dot)    # chapter I laws: error and velocity
or, when the law's class says ``uses_sample = True``,
    u = law.output_sample(sample)                     # the whole measured state and reference
and then law.commit(u_applied) with the command after saturation (minus the simulator's own
feedforward, when one is given). The choice is made once per run, so the chapter I path
costs what it always did. A law whose class says ``switches = True`` (a discontinuous law, such
as sliding mode with sign(s)) chatters by design: a bounded oscillation about its target is not
reported as instability (growth still is).
"""
from __future__ import annotations

from typing import Protocol

import numpy as np


class ControlSample:
    """Everything a law may see at one control sample, link side and in controller coordinates.

    Controller coordinates are those of the loop: y = θ_m = q/r (motor side) in voltage mode,
    y = q in torque mode. One object is made per run and updated in place before each call:
    a law that keeps a value beyond the call must copy it, and must not write into them
    (the reference rows are read-only views of the run's precomputed reference).

    t, k: time (s) and index of the control sample.
    q, qd: measured joint position (with the measurement noise) and velocity, link side.
    i: motor currents (A): the state in voltage mode; in torque mode the current an ideal drive
       draws for the command held until now, r τ / K_m.
    q_ref, qd_ref, qdd_ref: the reference q*, q̇*, q̈* (link side).
    y, y_dot, y_ref, y_ref_dot, y_ref_ddot: the same in controller coordinates.
    mode: "voltage" or "torque"; r: the gear ratios (q = r θ_m).
    """

    __slots__ = ("mode", "r", "t", "k", "q", "qd", "i", "q_ref", "qd_ref", "qdd_ref",
                 "y", "y_dot", "y_ref", "y_ref_dot", "y_ref_ddot")

    def __init__(self, mode: str, r: np.ndarray) -> None:
        n = r.size
        self.mode, self.r = mode, r
        self.t, self.k = 0.0, 0
        for name in self.__slots__[4:]:
            setattr(self, name, np.zeros(n))


class ControlLaw(Protocol):
    """A discrete-time law sampled every ``period`` seconds (see app.control.base)."""

    period: float

    def reset(self, n: int, e0: np.ndarray | None = None) -> None: ...

    def output(self, t: float, y_ref: np.ndarray, y_ref_dot: np.ndarray,
               y: np.ndarray, y_dot: np.ndarray) -> np.ndarray: ...

    def commit(self, u_applied: np.ndarray) -> None: ...


class SampleLaw(ControlLaw, Protocol):
    """A law that needs more than the error: the model-based laws of I.3 on. It says so with
    ``uses_sample = True``, and the simulator then calls output_sample instead of output."""

    uses_sample: bool

    def output_sample(self, sample: ControlSample) -> np.ndarray: ...

"""Link-side torques along the reference, for the computed torque method (course I.3.2).

Three ways to get what the feedforward ξ₂ needs, all on the CONTROLLER's model of the robot
(a Robot, possibly a variant that differs from the simulated one):

* NewtonEuler: the inverse dynamic model τ = D(q*) q̈* + C(q*, q̇*) q̇* + g(q*) at each control
  step, by the recursive Newton–Euler algorithm (pinocchio's rnea, O(n) per call);
* LookupTable: the same τ computed offline at N instants of the planned motion and read back by
  linear interpolation in time — the course's answer to the real-time constraint;
* GravityOnly: g(q*), the load the robot feels at rest.

The model holds the links only (armature = 0): the rotor inertia J_m is in the joint's J_eff,
never in these torques, so it is not counted twice. `includes_inertia` says whether the torque
contains D(q*) q̈* (and so the joint's own d_kk q̈*_k, which the caller takes out; see
app.control.computed_torque).
"""
from __future__ import annotations

from typing import Protocol

import numpy as np
import pinocchio as pin

from app.physics.robot import Robot
from app.references import Reference


class InverseDynamics(Protocol):
    includes_inertia: bool

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """The link torque (N·m) of the model along the reference q*, q̇*, q̈* at time t."""
        ...


class NewtonEuler:
    """τ = rnea(q*, q̇*, q̈*) of the model, computed at every call."""

    includes_inertia = True

    def __init__(self, model: Robot) -> None:
        self.model = model.model
        self._data = self.model.createData()   # one per law: a law runs in one thread

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return pin.rnea(self.model, self._data, q, qd, qdd)


class GravityOnly:
    """τ = g(q*) of the model."""

    includes_inertia = False

    def __init__(self, model: Robot) -> None:
        self.model = model.model
        self._data = self.model.createData()

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self._data, q)


class LookupTable:
    """τ(t) of the planned motion at N equally spaced instants of [t_start, t_end], computed
    offline by rnea; torque(t, …) interpolates linearly in t and ignores its other arguments
    (the table is of the reference, known in advance). Before t_start and after t_end it holds
    the end values: exact for a reference at rest there, so t_end defaults to the reference's
    duration (the end of a rest-to-rest motion, where τ has a kink: a node). Where τ is smooth,
    linear interpolation errs by at most h²/8 · max|τ̈| for the spacing h = (t_end − t_start)/(N − 1):
    four times less for twice the points; a kink between nodes would cost O(h) instead."""

    includes_inertia = True

    def __init__(self, model: Robot, reference: Reference, N: int, t_start: float = 0.0,
                 t_end: float | None = None) -> None:
        t_end = reference.duration if t_end is None else t_end
        if N < 2:
            raise ValueError(f"a look-up table needs N >= 2 points, got {N!r}")
        if not (np.isfinite(t_end) and t_end > t_start):
            raise ValueError(f"the table needs a finite t_end > t_start = {t_start!r}, got {t_end!r} "
                             f"(a reference that never rests needs an explicit t_end)")
        self.times = np.linspace(t_start, t_end, N)
        q, qd, qdd = reference.sample_many(self.times)
        data = model.model.createData()
        self.table = np.array([pin.rnea(model.model, data, *row) for row in zip(q, qd, qdd)])
        self._t0, self._h, self._last = float(t_start), (t_end - t_start) / (N - 1), N - 2

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        x = (t - self._t0) / self._h
        if x <= 0.0:
            return self.table[0].copy()
        j = int(x)
        if j > self._last:
            return self.table[-1].copy()
        w = x - j
        return (1.0 - w) * self.table[j] + w * self.table[j + 1]

"""What the computed torque method feeds forward, computed on the controller's model along the
planned motion (no simulation needed): the parts of ξ₂ and the look-up table's error.

The parts of joint k's disturbance along q*(t) (course I.3.2), link side, N·m:
    own inertia   d_kk(q*) q̈*_k                  (what ξ₁ covers with a constant J_eff)
    coupling      Σ_{j≠k} d_kj(q*) q̈*_j
    Coriolis and centrifugal   (C(q*, q̇*) q̇*)_k
    gravity       g_k(q*)
and (ξ₂)_k = (R/K_m) r_k (coupling + Coriolis + gravity) in volts, its sum with the own inertia
being the inverse dynamic model τ = rnea(q*, q̇*, q̈*).

The table: τ(t) at N equally spaced instants of the motion, linearly interpolated (the course's
real-time answer), against Newton–Euler at 2000 instants; its worst error falls as 1/N².
"""
from __future__ import annotations

from dataclasses import dataclass
import threading
from collections import OrderedDict

import numpy as np
import pinocchio as pin

from app.control.inverse_dynamics import LookupTable
from app.experiments.joint_track.simulate import motion, robots
from app.experiments.joint_track.spec import JointTrack

PART_NAMES = ("own inertia", "coupling", "Coriolis and centrifugal", "gravity")
TABLE_SIZES = (5, 10, 20, 50, 100, 200, 500, 1000)
_GRID = 1000          # instants at which a table is compared with Newton–Euler
_SAMPLES = 400        # instants at which the parts are drawn


@dataclass(frozen=True)
class Xi2Parts:
    t: np.ndarray                    # s, over the simulated run
    parts: dict[str, np.ndarray]     # PART_NAMES → (len(t), n) link torques, N·m
    volts_per_nm: np.ndarray         # (n,) R r / K_m: link N·m of d_k → volts of ξ₂

    @property
    def total(self) -> np.ndarray:
        """The inverse dynamic model τ(q*, q̇*, q̈*), N·m: the sum of the four parts."""
        return sum(self.parts.values())

    def xi2(self, gravity_only: bool = False) -> np.ndarray:
        """(ξ₂)_k in volts (the course's definition, d_k without the own inertia)."""
        d = self.parts["gravity"] if gravity_only else \
            self.parts["coupling"] + self.parts["Coriolis and centrifugal"] + self.parts["gravity"]
        return d * self.volts_per_nm


_LOCK = threading.Lock()
_CACHE: OrderedDict = OrderedDict()     # the latest results by (what, motion key): shared, small


def _cached(key: tuple, compute):
    with _LOCK:
        if key in _CACHE:
            _CACHE.move_to_end(key)
            return _CACHE[key]
    value = compute()
    with _LOCK:
        _CACHE[key] = value
        while len(_CACHE) > 32:
            _CACHE.popitem(last=False)
    return value


def _motion_key(exp: JointTrack) -> tuple:
    """What the parts and the table depend on: the model (the robot file), the motion."""
    return (str(exp.robot.source), exp.motion, exp.q_from, exp.q_to, exp.T_move, exp.amplitude, exp.frequency,
            exp.duration)


def xi2_parts(exp: JointTrack) -> Xi2Parts:
    """The parts of ξ₂ along the motion of a resolved request, on its controller's model."""
    return _cached(("parts", _motion_key(exp)), lambda: _parts(exp))


def _parts(exp: JointTrack) -> Xi2Parts:
    _, model = robots(exp)
    ref, total, _ = motion(exp)
    t = np.linspace(0.0, total, _SAMPLES)
    Q, QD, QDD = ref.sample_many(t)
    m, data = model.model, model.model.createData()
    n = model.nq
    parts = {name: np.zeros((len(t), n)) for name in PART_NAMES}
    for i, (q, qd, qdd) in enumerate(zip(Q, QD, QDD)):
        D = pin.crba(m, data, q)
        D = np.triu(D) + np.triu(D, 1).T
        g = pin.computeGeneralizedGravity(m, data, q)
        own = np.diag(D) * qdd
        parts["own inertia"][i] = own
        parts["coupling"][i] = D @ qdd - own
        parts["Coriolis and centrifugal"][i] = pin.nonLinearEffects(m, data, q, qd) - g
        parts["gravity"][i] = g
    acts = model.actuators
    volts = np.array([a.R * a.r / a.Km for a in acts])
    return Xi2Parts(t, parts, volts)


@dataclass(frozen=True)
class TableErrors:
    sizes: tuple[int, ...]
    worst: np.ndarray                # per size: max over the motion and the joints of |τ_table − τ_NE|, N·m
    per_joint: np.ndarray            # (len(sizes), n): max over the motion, N·m


def table_errors(exp: JointTrack, sizes: tuple[int, ...] = TABLE_SIZES) -> TableErrors:
    """How far a table of N points of the motion misses Newton–Euler, for each N of `sizes`."""
    sizes = tuple(int(n) for n in sizes)
    return _cached(("table", _motion_key(exp), sizes), lambda: _table_errors(sizes, exp))


def _table_errors(sizes: tuple[int, ...], exp: JointTrack) -> TableErrors:
    _, model = robots(exp)
    ref, total, t_end = motion(exp)
    t = np.linspace(0.0, t_end, _GRID)
    Q, QD, QDD = ref.sample_many(t)
    m, data = model.model, model.model.createData()
    exact = np.array([pin.rnea(m, data, *row) for row in zip(Q, QD, QDD)])
    per_joint = []
    for n in sizes:
        table = LookupTable(model, ref, n, t_end=t_end)
        # LookupTable.torque's linear interpolation, for every instant at once
        approx = np.column_stack([np.interp(t, table.times, table.table[:, k]) for k in range(model.nq)])
        per_joint.append(np.max(np.abs(approx - exact), axis=0))
    per_joint = np.array(per_joint)
    return TableErrors(sizes, per_joint.max(axis=1), per_joint)

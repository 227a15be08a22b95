"""The logged motion of a joint-step run, evaluated at MOTION_POINTS samples: J_eff(q(t)) of the
stepped joint and the parts of its d_k (coupling, Coriolis/centrifugal, gravity), course I.1."""
from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from app.analysis import coupling

MOTION_POINTS = 90           # samples of a logged motion at which J_eff and d_k are evaluated


@dataclass(frozen=True, eq=False)
class Motion:
    """The logged motion at MOTION_POINTS samples: link side q, q̇ and q̈ (forward differences of
    the logged q̇, which are exactly the accelerations the simulator's symplectic Euler step
    applied), J_eff(q(t)) of the joint and the parts of its d_k (N·m)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    j_eff: np.ndarray
    parts: coupling.DisturbanceParts
    own: np.ndarray              # d_kk(q) q̈_k: the joint's own inertia, the part kept in J_eff


def accelerations(qd: np.ndarray, h: float) -> np.ndarray:
    """Forward differences (q̇[i+1] − q̇[i])/h, one row fewer than qd. Against a smooth q̇(t) the
    error is at most (h/2)·max|q⃛| (Taylor); for the simulator's log it is its own q̈."""
    return np.diff(qd, axis=0) / h


_MOTIONS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def motion(an: Analysis, s: Simulation) -> Motion | None:
    """The motion of s (None when too short); computed once per simulation (views share it)."""
    if s in _MOTIONS:
        return _MOTIONS[s]
    res = s.result
    out = None
    if len(res.t) >= 3:
        h = float(res.t[1] - res.t[0])
        idx = np.unique(np.linspace(0, len(res.t) - 2, min(MOTION_POINTS, len(res.t) - 1)).round().astype(int))
        q, qd = res.q[idx], res.qd[idx]
        qdd = accelerations(res.qd, h)[idx]
        robot, k = an.exp.robot, an.exp.joint
        act = robot.actuators[k]
        j_eff = coupling.j_eff_along(robot, k, q)
        out = Motion(res.t[idx], q, qd, qdd, j_eff, coupling.disturbance_parts(robot, k, q, qd, qdd),
                     (j_eff - act.Jm) / act.r**2 * qdd[:, k])
    _MOTIONS[s] = out
    return out

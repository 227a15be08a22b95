"""The Lyapunov function of the PD on the whole arm (course I.4.1), along a run held at a constant
q* (torque mode, the hold after a quintic):

    V = ½ q̇ᵀ D(q) q̇ + ½ εᵀ K_p ε + U(q) − Û(q),   ε = q* − q,

U the simulated arm's potential energy and Û the potential of the gravity the law adds (the
model's for pd-gravity, none for pd): the gravity the law leaves to the springs K_p is the
gradient of U − Û, zero for pd-gravity with the exact model. Along the arm's motion
dV/dt = −q̇ᵀ (K_d + B) q̇ − (Coulomb friction's power) ≤ 0 (Ḋ − 2C skew-symmetric), so V may only
fall, up to the sampling and the integration step, and its least value is at the rest point
q* − ε (app.experiments.joint_track.rest). D(q) is the simulated arm's, rotors (armature)
included; B = B_m/r² the motors' viscous friction seen at the link."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from app.control.multivariable import RigidModel
from app.experiments.joint_track.rest import LAWS, compensated, rest_error


def lyapunov(plant, t, q, qd, q_star, Kp, with_potential: bool, model_hat=None, parts: bool = False):
    """V at every sample (rows of q, qd) for the constant target q_star and gains Kp (link side);
    with_potential adds U(q) of the plant less Û(q) of `model_hat` (None: Û = 0). parts: return
    (V, the kinetic energy ½ q̇ᵀ D q̇) instead."""
    arm = RigidModel(plant)                       # D(q) with the rotors' J_m/r²
    model, data = arm.model, arm.data
    other = None if model_hat is None else (model_hat.model, model_hat.model.createData())
    Kp = np.broadcast_to(np.asarray(Kp, float), np.asarray(q_star).shape)
    V, T = np.empty(len(t)), np.empty(len(t))
    for k in range(len(t)):
        M = arm.mass(q[k])
        e = q_star - q[k]
        T[k] = 0.5 * qd[k] @ M @ qd[k]
        V[k] = T[k] + 0.5 * e @ (Kp * e)
        if with_potential:
            V[k] += pin.computePotentialEnergy(model, data, q[k])
            if other is not None:
                V[k] -= pin.computePotentialEnergy(*other, q[k])
    return (V, T) if parts else V


def largest_rise(V: np.ndarray) -> float:
    """max over t1 ≤ t2 of V(t2) − V(t1) (0 for a V that never rises)."""
    return float(np.max(V - np.minimum.accumulate(V))) if len(V) else 0.0


def holds_lyapunov(exp, res) -> bool:
    """Whether V above is the run's Lyapunov function: a stable pd or pd-gravity run in torque
    mode along a quintic (then held at q_to)."""
    return exp.controller in LAWS and exp.mode == "torque" and exp.motion == "quintic" and bool(res.stable)


@dataclass(frozen=True)
class HoldV:
    """V over the hold (t ≥ T_move): t [s], V and its kinetic part [J]; V_rest [J], V at the rest
    point q* − ε with q̇ = 0 (its least value; None when no rest point is found)."""

    t: np.ndarray
    V: np.ndarray
    kinetic: np.ndarray
    V_rest: float | None

    @property
    def rise(self) -> float:
        return largest_rise(self.V)


def hold_lyapunov(exp, res, plant, loops) -> HoldV | None:
    """V along the hold of a run that holds_lyapunov (plant: the simulated robot; loops: the
    designed loops, for K_p); None when the hold has fewer than 2 samples."""
    hold = res.t >= exp.T_move
    if hold.sum() < 2:
        return None
    Kp = np.array([lp.Kp for lp in loops])
    q_star = np.asarray(exp.q_to, float)
    hat = compensated(exp)
    V, T = lyapunov(plant, res.t[hold], res.q[hold], res.qd[hold], q_star, Kp, True, hat, parts=True)
    eps = rest_error(exp, Kp)
    V_rest = None if eps is None else float(lyapunov(plant, [0.0], [q_star - eps], [np.zeros_like(q_star)],
                                                     q_star, Kp, True, hat)[0])
    return HoldV(res.t[hold], V, T, V_rest)


def hold_metrics(exp, res, plant, loops) -> dict:
    """{"V_increase": the largest rise of V over the hold, "V_hold_start", "V_end"} of a run that
    holds_lyapunov (plant: the simulated robot); {} when the hold has fewer than 2 samples."""
    h = hold_lyapunov(exp, res, plant, loops)
    if h is None:
        return {}
    return {"V_increase": h.rise, "V_hold_start": float(h.V[0]), "V_end": float(h.V[-1])}

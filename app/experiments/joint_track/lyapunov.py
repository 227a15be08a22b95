"""The Lyapunov function of the PD on the whole arm (course I.4.1), along a run held at a constant
q* (torque mode, the hold after a quintic): V = ½ q̇ᵀ D(q) q̇ + ½ εᵀ K_p ε, ε = q* − q, plus the
potential energy U(q) when the law does not compensate gravity. Along the arm's motion
dV/dt = −q̇ᵀ (K_d + B) q̇ − (Coulomb friction's power) ≤ 0 — with ĝ = g for pd-gravity; so V may only
fall, up to the sampling and the integration step. D(q) is the simulated arm's, rotors
(armature) included."""
from __future__ import annotations

import numpy as np
import pinocchio as pin

LAWS = ("pd", "pd-gravity")


def lyapunov(plant, t, q, qd, q_star, Kp, with_potential: bool) -> np.ndarray:
    """V at every sample (rows of q, qd) for the constant target q_star and gains Kp (link side)."""
    model = plant.model.copy()
    model.armature = np.array([a.armature for a in plant.actuators])
    data = model.createData()
    Kp = np.broadcast_to(np.asarray(Kp, float), np.asarray(q_star).shape)
    V = np.empty(len(t))
    for k in range(len(t)):
        M = pin.crba(model, data, q[k])
        M = np.triu(M) + np.triu(M, 1).T
        e = q_star - q[k]
        V[k] = 0.5 * qd[k] @ M @ qd[k] + 0.5 * e @ (Kp * e)
        if with_potential:
            V[k] += pin.computePotentialEnergy(model, data, q[k])
    return V


def largest_rise(V: np.ndarray) -> float:
    """max over t1 ≤ t2 of V(t2) − V(t1) (0 for a V that never rises)."""
    return float(np.max(V - np.minimum.accumulate(V))) if len(V) else 0.0


def holds_lyapunov(exp, res) -> bool:
    """Whether V above is the run's Lyapunov function: a stable pd or pd-gravity run in torque
    mode along a quintic (then held at q_to)."""
    return exp.controller in LAWS and exp.mode == "torque" and exp.motion == "quintic" and bool(res.stable)


def hold_metrics(exp, res, plant, loops) -> dict:
    """{"V_increase": the largest rise of V over the hold, "V_hold_start", "V_end"} of a run that
    holds_lyapunov (plant: the simulated robot); {} when the hold has fewer than 2 samples."""
    hold = res.t >= exp.T_move
    if hold.sum() < 2:
        return {}
    Kp = np.array([lp.Kp for lp in loops])
    V = lyapunov(plant, res.t[hold], res.q[hold], res.qd[hold], np.asarray(exp.q_to, float), Kp,
                 with_potential=exp.controller == "pd")
    return {"V_increase": largest_rise(V), "V_hold_start": float(V[0]), "V_end": float(V[-1])}

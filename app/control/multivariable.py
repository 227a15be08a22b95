"""Multivariable laws on the whole arm (course I.4.2–I.4.3), torque mode, link side, built on the
controller's model of the robot (which may differ from the simulated one).

The model is RigidModel: D̂(q) with the rotors' reflected inertia J_m/r² on its diagonal
(pinocchio's armature), Ĉ(q, q̇) (the Christoffel form, Ḋ − 2C skew), ĝ(q) and the gears'
viscous friction B̂ = B_m/r², so that the arm the model describes obeys
    D(q) q̈ + C(q, q̇) q̇ + g(q) + B q̇ = τ       (less the Coulomb friction, which no model here has).

FeedbackLinearization (I.4.2), two nested loops, e = q* − q:
    inner  τ = D̂(q) v + Ĉ(q, q̇) q̇ + ĝ(q) + B̂ q̇           (the course's slide writes Ĉ(q, q̇) without
                                                        the q̇ it multiplies)
    outer  v = q̈* + K_d ė + K_p e,   K_p = ω_n², K_d = 2ζω_n per joint.
With the exact model the inner loop leaves q̈ = v, so every joint obeys ë + 2ζω_n ė + ω_n² e = 0.

SlidingMode (I.4.3), per joint the surface s = ė + Λe = q̇_r − q̇ with q̇_r = q̇* + Λe:
    τ = D̂(q) q̈_r + Ĉ(q, q̇) q̇_r + ĝ(q) + B̂ q̇_r + K sat(s/φ)      (K sign(s) when φ = 0),
    q̈_r = q̈* + Λė. Then D ṡ = −(C + B) s − K sat(s/φ) + Δ, with Δ what the model misses, and
d/dt(½ sᵀDs) = −sᵀBs − sᵀK sat(s/φ) + sᵀΔ (Ḋ − 2C skew): outside the layer |s| ≤ φ each s_k
falls once K_k ≥ |Δ_k| + η d_kk (the reaching condition ½ d(s²)/dt ≤ −η|s|). Inside the layer
|s| ≤ φ the error obeys ė + Λe = s, so |e| ends below φ/Λ.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from app.physics.law import ControlSample
from app.physics.robot import Robot

from .base import SampleController
from .gains import joint_vector


class RigidModel:
    """What the controller knows of the arm (see the module docstring); one per law (its own
    pinocchio data: a law runs in one thread)."""

    def __init__(self, robot: Robot) -> None:
        self.model = robot.model.copy()
        self.model.armature = np.array([a.armature for a in robot.actuators])
        self.data = self.model.createData()
        self.b = np.array([a.link_viscous for a in robot.actuators])
        self.nq = robot.nq

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """D̂(q) q̈ + Ĉ(q, q̇) q̇ + ĝ(q) + B̂ q̇ (rnea; the armature is in it)."""
        return pin.rnea(self.model, self.data, q, qd, qdd) + self.b * qd

    def mass(self, q) -> np.ndarray:
        D = pin.crba(self.model, self.data, q)
        return np.triu(D) + np.triu(D, 1).T

    def reference_torque(self, q, qd, qd_r, qdd_r) -> np.ndarray:
        """D̂(q) q̈_r + Ĉ(q, q̇) q̇_r + ĝ(q) + B̂ q̇_r, by three rnea calls: the Christoffel form is
        the symmetric bilinear h(a, b) = C(q, a) b = C(q, b) a, whose h(v, v) = rnea(q, v, 0) − g, so
        C(q, q̇) q̇_r = ¼ [h(q̇ + q̇_r, ·) − h(q̇ − q̇_r, ·)] (g cancels in the difference)."""
        m, d, zero = self.model, self.data, np.zeros(self.nq)
        coriolis = 0.25 * (pin.rnea(m, d, q, qd + qd_r, zero) - pin.rnea(m, d, q, qd - qd_r, zero))
        return pin.rnea(m, d, q, zero, qdd_r) + coriolis + self.b * qd_r


class _TorqueLaw(SampleController):
    """A stateless law at the link in N·m (torque mode only)."""

    def __init__(self, period: float, model: Robot) -> None:
        super().__init__(period)
        self.arm = RigidModel(model)

    def reset(self, n: int, e0=None) -> None:
        if n != self.arm.nq:
            raise ValueError(f"the controller's model has {self.arm.nq} joints, the loop {n}")

    def output_sample(self, s: ControlSample) -> np.ndarray:
        if s.mode != "torque":
            raise ValueError(f"{type(self).__name__} works at the link in N·m: run it in torque mode")
        return self.torque(s)

    def torque(self, s: ControlSample) -> np.ndarray:
        raise NotImplementedError


class FeedbackLinearization(_TorqueLaw):
    """τ = D̂(q)(q̈* + K_d ė + K_p e) + Ĉ(q, q̇) q̇ + ĝ(q) + B̂ q̇ with K_p = ω_n², K_d = 2ζω_n."""

    def __init__(self, period: float, model: Robot, wn, zeta) -> None:
        super().__init__(period, model)
        self.wn = joint_vector("wn", wn, model.nq)
        self.zeta = joint_vector("zeta", zeta, model.nq)
        self.Kp, self.Kd = self.wn**2, 2.0 * self.zeta * self.wn

    def outer(self, s: ControlSample) -> np.ndarray:
        """v, the acceleration the outer loop asks for."""
        return s.qdd_ref + self.Kd * (s.qd_ref - s.qd) + self.Kp * (s.q_ref - s.q)

    def torque(self, s: ControlSample) -> np.ndarray:
        return self.arm.inverse_dynamics(s.q, s.qd, self.outer(s))


class SlidingMode(_TorqueLaw):
    """τ = D̂ q̈_r + Ĉ(q, q̇) q̇_r + ĝ + B̂ q̇_r + K sat(s/φ), s = ė + Λe (φ = 0: K sign(s))."""

    def __init__(self, period: float, model: Robot, lam, K, phi) -> None:
        super().__init__(period, model)
        n = model.nq
        self.lam, self.K, self.phi = (joint_vector(name, v, n) for name, v in (("lambda", lam), ("K", K), ("phi", phi)))
        self.switches = bool(np.any(self.phi == 0))   # sign(s): it chatters by design (app.physics.law)
        # 1/φ; sign(s) as a layer of 1e-12 rad/s, far below what the integration resolves
        self._inv_phi = 1.0 / np.maximum(self.phi, 1e-12)

    def surface(self, s: ControlSample) -> np.ndarray:
        return (s.qd_ref - s.qd) + self.lam * (s.q_ref - s.q)

    def switching(self, sv: np.ndarray) -> np.ndarray:
        """K sat(s/φ), or K sign(s) where φ = 0."""
        return self.K * np.clip(sv * self._inv_phi, -1.0, 1.0)

    def torque(self, s: ControlSample) -> np.ndarray:
        e, e_dot = s.q_ref - s.q, s.qd_ref - s.qd
        qd_r = s.qd_ref + self.lam * e
        return self.arm.reference_torque(s.q, s.qd, qd_r, s.qdd_ref + self.lam * e_dot) + \
            self.switching(e_dot + self.lam * e)

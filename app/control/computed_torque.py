"""Feedforward and the computed torque method, per axis, motor side, in volts (course I.3).

Joint k's reduced model, with its disturbance d_k (course I.2.1 and I.3.2):
    J_eff θ̈ + B_eff θ̇ = (K_m/R) v − r d,        θ = θ_m = q/r.
A chapter I feedback law gives u_fb; these laws add an open-loop voltage ξ = ξ₁ + ξ₂:

ξ₁ (I.3.1), the reference through N(s) = G⁻¹(s) of the reduced model G = (K_m/R)/(J_eff s² + B_eff s):
    ξ₁ = (R/K_m)(J_eff θ̈* + B_eff θ̇*) + K_d θ̇*.
The last term is there only when the feedback's derivative acts on the measured velocity
(tachometer v = K_p(θ* − θ) − K_d θ̇, or a PID with derivative="measurement"): it turns −K_d θ̇
into K_d (θ̇* − θ̇), so that with d = 0 the error ε = θ* − θ obeys
    J_eff ε̈ + (B_eff + K_d K_m/R) ε̇ + K_p (K_m/R) ε = 0     (ε = 0 stays 0: perfect tracking).
A PD on the error already has K_d ε̇ and gets no such term.

ξ₂ (I.3.2) nearly cancels r d_k: (ξ₂)_k = (R/K_m) r_k d_k(q*, q̇*, q̈*), with d the controller's
model's link torque minus what J_eff already covers:
    d_k = τ_k(q*, q̇*, q̈*) − ((J_eff,k − J_m,k)/r_k²) q̈*_k,   τ = D(q*) q̈* + C(q*, q̇*) q̇* + g(q*)
(D, C, g of the links alone: the rotor's J_m is in J_eff, counted once). Where J_eff is the
pose's own J_m + r² d_kk(q*) this is the course's d_k = Σ_{j≠k} d_kj q̈*_j + Σ_l c_kl q̇*_l + g_k;
with a constant (mean or worst-case) J_eff, d_k also carries (d_kk(q*) − (J_eff − J_m)/r²) q̈*_k,
the part of the joint's own inertia the constant misses. Either way ξ₁ + ξ₂ is the whole inverse
dynamics of the model seen at the motor, (R/K_m)(J_m θ̈* + B_eff θ̇* + r τ) (+ K_d θ̇*): J_eff only
decides how it is split between ξ₁ and ξ₂. A gravity-only ξ₂ is (R/K_m) r g(q*).

The feedback law is told only its own share u_applied − ξ, so its integrator and anti-windup
work as without the feedforward. The feedback loop itself is unchanged (ξ is open loop): the
wrapped law's transfer_function() is the loop's C_y.
"""
from __future__ import annotations

import numpy as np

from app.physics.law import ControlSample
from app.physics.robot import Robot

from .base import Controller, SampleController
from .gains import gain, joint_vector
from .inverse_dynamics import InverseDynamics
from .pd import PD, P, PDTacho
from .pid import PID


def velocity_feedback_gain(feedback: Controller) -> np.ndarray:
    """K_d of the part of the feedback that acts on the measured velocity (−K_d θ̇), 0 if none."""
    if isinstance(feedback, PDTacho) or (isinstance(feedback, PID) and feedback.derivative == "measurement"):
        return np.asarray(feedback.Kd, float)
    if isinstance(feedback, (P, PD, PID)):
        return np.zeros(())
    raise TypeError(f"cannot tell whether {type(feedback).__name__} feeds back the measured velocity: "
                    f"pass Kd_tacho (0 if it does not)")


def resolve_j_eff(model: Robot, J_eff: str | float | np.ndarray) -> np.ndarray:
    """J_eff per joint (motor side, kg m²): "mean" or "worst" over the joint limits (as the course
    sets a constant J_eff), or given values."""
    if isinstance(J_eff, str):
        if J_eff not in ("mean", "worst"):
            raise ValueError(f"J_eff must be 'mean', 'worst' or values, got {J_eff!r}")
        return np.array([getattr(model.j_eff_range(k), J_eff) for k in range(model.nq)])
    return joint_vector("J_eff", J_eff, model.nq)


class Feedforward(SampleController):
    """v = u_fb + ξ₁ (course I.3.1): the feedback law plus the reference through G⁻¹(s).

    feedback: a chapter I law in motor coordinates (P, PD, PDTacho, PID, …).
    model: the controller's model of the robot (its actuators give r, R, K_m, J_m, B_eff; its
    links give J_eff when J_eff is "mean" or "worst").
    Kd_tacho: the K_d acting on the measured velocity, found from the feedback law by default.
    """

    def __init__(self, feedback: Controller, model: Robot, J_eff: str | float | np.ndarray = "mean",
                 Kd_tacho: float | np.ndarray | None = None) -> None:
        super().__init__(feedback.period)
        if feedback.uses_sample:
            raise TypeError("the feedback law must be a chapter I law (output(t, y*, ẏ*, y, ẏ))")
        self.feedback, self.model = feedback, model
        acts = model.actuators
        self.r = np.array([a.r for a in acts])
        self.R = np.array([a.R for a in acts])
        self.Km = np.array([a.Km for a in acts])
        self.Jm = np.array([a.Jm for a in acts])
        self.B_eff = np.array([a.B_eff for a in acts])
        self.J_eff = resolve_j_eff(model, J_eff)
        Kd = velocity_feedback_gain(feedback) if Kd_tacho is None else gain("Kd_tacho", Kd_tacho)
        self.Kd_tacho = joint_vector("Kd_tacho", Kd, model.nq)
        # ξ₁ = a θ̈* + b θ̇*
        self._a = self.R / self.Km * self.J_eff
        self._b = self.R / self.Km * self.B_eff + self.Kd_tacho
        self.xi = np.zeros(model.nq)          # the latest ξ (V), what commit() takes out

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        if n != self.r.size:
            raise ValueError(f"the controller's model has {self.r.size} joints, the loop {n}")
        self.feedback.reset(n, e0)

    def xi1(self, s: ControlSample) -> np.ndarray:
        return self._a * s.y_ref_ddot + self._b * s.y_ref_dot

    def feedforward(self, s: ControlSample) -> np.ndarray:
        """ξ (V) at this sample."""
        return self.xi1(s)

    def output_sample(self, s: ControlSample) -> np.ndarray:
        if s.mode != "voltage":
            raise ValueError(f"{type(self).__name__} works motor side in volts: run it in voltage mode")
        self.xi = self.feedforward(s)
        return self.feedback.output(s.t, s.y_ref, s.y_ref_dot, s.y, s.y_dot) + self.xi

    def commit(self, u_applied: np.ndarray) -> None:
        self.feedback.commit(u_applied - self.xi)


class ComputedTorque(Feedforward):
    """v = u_fb + ξ₁ + ξ₂ (course I.3.2), ξ₂ from one of app.control.inverse_dynamics's sources
    built on the controller's model: NewtonEuler(model), LookupTable(model, reference, N)
    or GravityOnly(model)."""

    def __init__(self, feedback: Controller, model: Robot, xi2: InverseDynamics,
                 J_eff: str | float | np.ndarray = "mean", Kd_tacho: float | np.ndarray | None = None) -> None:
        super().__init__(feedback, model, J_eff, Kd_tacho)
        self.source = xi2
        self._c = self.R / self.Km * self.r
        # the link-side share of d_kk that J_eff holds, (J_eff − J_m)/r²; taken out of τ
        self.own_inertia = (self.J_eff - self.Jm) / self.r**2 if xi2.includes_inertia else None

    def d(self, s: ControlSample) -> np.ndarray:
        """The disturbance d (link side, N·m) the model predicts along the reference."""
        tau = self.source.torque(s.t, s.q_ref, s.qd_ref, s.qdd_ref)
        return tau if self.own_inertia is None else tau - self.own_inertia * s.qdd_ref

    def xi2(self, s: ControlSample) -> np.ndarray:
        return self._c * self.d(s)

    def feedforward(self, s: ControlSample) -> np.ndarray:
        return self.xi1(s) + self.xi2(s)

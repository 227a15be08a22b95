"""Feedback in x (course II.2.2–II.2.3, and a first step into contact): laws that measure the
tip x(q) through the controller's geometric model and act with joint torques (torque mode, link
side, N·m).

Task coordinates (TaskFrame): for a planar arm the tip's two coordinates along the arm's plane
axes (E = [e1ᵀ; e2ᵀ], planar2r: world y, z), J_t = E J_v; for the PUMA the tip's position and the
held orientation R*, the error e = [p* − p; log₃(R* Rᵀ)] (world axes) and J_t the whole 6 × 6
LOCAL_WORLD_ALIGNED J. ẋ = J_t q̇; ė = ẋ* − J_t q̇ (R* is held: ω* = 0).

Every law here (e = x* − x):
    InverseJacobian    δq = J⁺_λ e, δq̇ = J⁺_λ ė,  τ = K_p δq + K_d δq̇ (+ ĝ)      the joint loops on J⁻¹ e_x
    TransposeJacobian  F = K_px e − K_dx ẋ,  τ = Jᵀ F (+ ĝ)                         no inversion
    CartesianFL        F = M̂(ẍ* + K_d ė + K_p e) + V̂ + Ĝ,  τ = Jᵀ F                II.2.3, two rates
    Impedance          F = K_px e + K_dx ė,  τ = Jᵀ F (+ ĝ)                         a spring and a damper at the tip
with the damped least-squares inverse J⁺_λ = Jᵀ(J Jᵀ + λ²I)⁻¹ (λ = 0: J⁻¹, the pseudo-inverse
where J is singular), and in CartesianFL the operational-space model of the controller's
dynamic model (RigidModel: rotors and viscous friction included)
    M̂ = J⁺ᵀ D̂ J⁺,   V̂ = J⁺ᵀ(Ĉ q̇ + B̂ q̇) − M̂ J̇q̇,   Ĝ = J⁺ᵀ ĝ,
so that F = M̂(ẍ_c − J̇q̇) + J⁺ᵀ n̂, n̂ = Ĉq̇ + B̂q̇ + ĝ, ẍ_c = ẍ* + K_d ė + K_p e. The part V̂ + Ĝ
that stands for n̂ is applied as the joint torques it stands for (Jᵀ J⁻ᵀ n̂ = n̂):
    τ = Jᵀ M̂ (ẍ_c − J̇q̇) + n̂,
the course's law where J is invertible, and one that damping keeps safe near a singularity: there
M = J⁻ᵀ D J⁻¹ grows like 1/σ_min², while M̂ with λ > 0 stays bounded (its largest eigenvalue
≤ ‖D̂‖/(4λ²)), and gravity is never filtered out with it. With the exact model, λ = 0 and the
model refreshed every sample, τ = D̂ J⁻¹(ẍ_c − J̇q̇) + n̂ leaves the tip ẍ = ẍ_c: ë + K_d ė + K_p e
= 0 on every task axis. The course's two rates: M̂, J̇q̇ and n̂ (so V̂ and Ĝ) are computed every
`model_every` samples and held between; x, J, e and F every sample.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from app.physics.law import ControlSample
from app.physics.robot import Robot

from .base import SampleController
from .gains import joint_vector
from .multivariable import RigidModel


class TaskFrame:
    """The tip as the controller measures it (its geometric model: e.g. a wrong link 1)."""

    def __init__(self, robot: Robot, plane: np.ndarray | None = None, rotation: np.ndarray | None = None) -> None:
        self.model = robot.model.copy()
        self.data = self.model.createData()
        self.fid = self.model.getFrameId(robot.ee_frame)
        self.E = None if plane is None else np.asarray(plane, float)         # (2, 3): planar arm
        self.R_star = None if rotation is None else np.asarray(rotation, float)
        self.m = 2 if self.E is not None else 6

    def task(self, X: np.ndarray) -> np.ndarray:
        """World points (N, 3) → their task coordinates' position part (N, m_pos)."""
        return X @ self.E.T if self.E is not None else X

    def jacobian(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(J_t, the tip's position p, its rotation R) at q."""
        J = pin.computeFrameJacobian(self.model, self.data, q, self.fid, pin.LOCAL_WORLD_ALIGNED)
        M = self.data.oMf[self.fid]
        p, R = M.translation.copy(), M.rotation.copy()
        return (self.E @ J[:3] if self.E is not None else J), p, R

    def error(self, p, R, x_ref: np.ndarray) -> np.ndarray:
        """e = x* − x: x_ref the reference's task coordinates (planar E x*; PUMA [x*; 0])."""
        if self.E is not None:
            return x_ref - self.E @ p
        return np.concatenate([x_ref[:3] - p, pin.log3(self.R_star @ R.T)])

    def drift(self, q, qd) -> np.ndarray:
        """J̇_t q̇: the tip's classical acceleration at q̈ = 0."""
        pin.forwardKinematics(self.model, self.data, q, qd, np.zeros_like(qd))
        a = pin.getFrameClassicalAcceleration(self.model, self.data, self.fid, pin.LOCAL_WORLD_ALIGNED)
        return self.E @ a.linear if self.E is not None else a.vector.copy()


def damped_inverse(J: np.ndarray, lam: float) -> np.ndarray:
    """J⁺_λ = Jᵀ(J Jᵀ + λ² I)⁻¹ (λ = 0 and J singular: the pseudo-inverse)."""
    if lam == 0.0:
        try:
            return np.linalg.inv(J)
        except np.linalg.LinAlgError:
            return np.linalg.pinv(J)
    return J.T @ np.linalg.inv(J @ J.T + lam**2 * np.eye(J.shape[0]))


class TaskReference:
    """x*(t), ẋ*, ẍ* in task coordinates at every control sample k (held after the last)."""

    def __init__(self, frame: TaskFrame, X, Xd, Xdd) -> None:
        pad = np.zeros((len(X), frame.m - (2 if frame.E is not None else 3)))
        self.x, self.xd, self.xdd = (np.hstack([frame.task(np.asarray(a, float)), pad]) for a in (X, Xd, Xdd))
        self.last = len(self.x) - 1

    def at(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k = min(k, self.last)
        return self.x[k], self.xd[k], self.xdd[k]


class _CartesianLaw(SampleController):
    """A law on the tip's error, at the link in N·m."""

    def __init__(self, period: float, frame: TaskFrame, reference: TaskReference, model: Robot,
                 gravity_comp: bool = True) -> None:
        super().__init__(period)
        self.frame, self.reference = frame, reference
        self.arm = RigidModel(model)
        self.gravity_comp = bool(gravity_comp)

    def reset(self, n: int, e0=None) -> None:
        if n != self.arm.nq:
            raise ValueError(f"the controller's model has {self.arm.nq} joints, the loop {n}")

    def gravity(self, q) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.arm.model, self.arm.data, q)

    def output_sample(self, s: ControlSample) -> np.ndarray:
        if s.mode != "torque":
            raise ValueError(f"{type(self).__name__} works at the link in N·m: run it in torque mode")
        J, p, R = self.frame.jacobian(s.q)
        x_ref, xd_ref, xdd_ref = self.reference.at(s.k)
        e = self.frame.error(p, R, x_ref)
        xd = J @ s.qd
        tau = self.torque(s, J, e, xd_ref - xd, xd, xdd_ref)
        return tau + self.gravity(s.q) if self.gravity_comp else tau

    def torque(self, s, J, e, e_dot, xd, xdd_ref) -> np.ndarray:
        raise NotImplementedError


class InverseJacobian(_CartesianLaw):
    """The joint loops on δq = J⁺_λ e_x: τ = K_p δq + K_d J⁺_λ ė (+ ĝ), K_p, K_d per joint."""

    def __init__(self, period, frame, reference, model, Kp, Kd, damping: float = 0.0, gravity_comp=True):
        super().__init__(period, frame, reference, model, gravity_comp)
        self.Kp, self.Kd = joint_vector("Kp", Kp, model.nq), joint_vector("Kd", Kd, model.nq)
        self.damping = float(damping)

    def torque(self, s, J, e, e_dot, xd, xdd_ref):
        Jinv = damped_inverse(J, self.damping)
        return self.Kp * (Jinv @ e) + self.Kd * (Jinv @ e_dot)


class TransposeJacobian(_CartesianLaw):
    """F = K_px e − K_dx ẋ at the tip, τ = Jᵀ F (+ ĝ): no inverse of J anywhere."""

    def __init__(self, period, frame, reference, model, Kp_x, Kd_x, gravity_comp=True):
        super().__init__(period, frame, reference, model, gravity_comp)
        self.Kp_x, self.Kd_x = joint_vector("Kp_x", Kp_x, frame.m), joint_vector("Kd_x", Kd_x, frame.m)

    def torque(self, s, J, e, e_dot, xd, xdd_ref):
        return J.T @ (self.Kp_x * e - self.Kd_x * xd)


class Impedance(_CartesianLaw):
    """A spring K_px and a damper K_dx between the tip and x*(t): τ = Jᵀ(K_px e + K_dx ė) (+ ĝ); the
    tip's inertia is the arm's own (no force sensor, no inertia shaping)."""

    def __init__(self, period, frame, reference, model, Kp_x, Kd_x, gravity_comp=True):
        super().__init__(period, frame, reference, model, gravity_comp)
        self.Kp_x, self.Kd_x = joint_vector("Kp_x", Kp_x, frame.m), joint_vector("Kd_x", Kd_x, frame.m)

    def torque(self, s, J, e, e_dot, xd, xdd_ref):
        return J.T @ (self.Kp_x * e + self.Kd_x * e_dot)


class CartesianFL(_CartesianLaw):
    """F = M̂(ẍ* + K_d ė + K_p e) + V̂ + Ĝ, τ = Jᵀ F (K_p = ω_n², K_d = 2ζω_n per task axis); M̂, V̂, Ĝ
    from the samples k with k mod model_every = 0, held between (see the module docstring)."""

    def __init__(self, period, frame, reference, model, wn, zeta, damping: float = 0.0, model_every: int = 1):
        super().__init__(period, frame, reference, model, gravity_comp=False)
        m = frame.m
        self.wn, self.zeta = joint_vector("wn", wn, m), joint_vector("zeta", zeta, m)
        self.Kp, self.Kd = self.wn**2, 2.0 * self.zeta * self.wn
        self.damping = float(damping)
        if int(model_every) < 1:
            raise ValueError(f"model_every must be a whole number >= 1, got {model_every!r}")
        self.model_every = int(model_every)
        self._held: tuple | None = None

    def reset(self, n: int, e0=None) -> None:
        super().reset(n, e0)
        self._held = None

    def operational_model(self, q, qd, J) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M̂ = J⁺ᵀ D̂ J⁺, J̇q̇, n̂ = Ĉq̇ + B̂q̇ + ĝ) at (q, q̇): the held model."""
        Jinv = damped_inverse(J, self.damping)
        M = Jinv.T @ self.arm.mass(q) @ Jinv
        return M, self.frame.drift(q, qd), self.arm.inverse_dynamics(q, qd, np.zeros_like(qd))

    def torque(self, s, J, e, e_dot, xd, xdd_ref):
        if self._held is None or s.k % self.model_every == 0:
            self._held = self.operational_model(s.q, s.qd, J)
        M, drift, n = self._held
        return J.T @ (M @ (xdd_ref + self.Kd * e_dot + self.Kp * e - drift)) + n

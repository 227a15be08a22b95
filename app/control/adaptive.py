"""Adaptive control of the whole arm (course I.4.4): the control law changes while it runs.

Torque mode, link side (τ in N·m), on the model linear in its base parameters β
(app.control.regressor): D q̈ + C q̇ + g + I_a q̈ + F_v q̇ = Y_b(q, q̇, q̈) β.

* SlotineLi — adjust the parameters so that the tracking error vanishes (a Lyapunov design):
      e = q* − q,  q̇_r = q̇* + Λ e,  q̈_r = q̈* + Λ ė,  s = ė + Λ e = q̇_r − q̇,
      τ = Y_b(q, q̇, q̇_r, q̈_r) â + K_D s,   dâ/dt = Γ Y_bᵀ s.
  With ã = â − β and D' = D + I_a the loop is D' ṡ + (C + F_v + K_D) s = −Y_b ã, and
  V = ½ sᵀ D' s + ½ ãᵀ Γ⁻¹ ã has V̇ = −sᵀ (K_D + F_v) s ≤ 0 (Ḋ − 2C skew): s → 0, so e → 0;
  â → β only when the motion is persistently exciting. Γ sets how fast each direction of ã
  dies, about Γ M with M = mean of Y_bᵀ K_D⁻¹ Y_b along the motion (excitation()): Γ = γ M⁻¹
  of an exciting reference gives every direction the rate γ.
* RLSComputedTorque — identify the system while it runs, then cancel it: recursive least
  squares on τ = Y_b β, feeding τ = D̂(q)(q̈* + K_d ė + K_p e) + Ĉ q̇ + ĝ = Y_b(q, q̇, v) â.
* GainScheduledPD (voltage mode, one motor per joint, course I.2) — the PD's gains follow
  J_eff(q) = J_m + r² d_kk(q) along the measured motion, so that ω_n and ζ stay put.

The estimate advances in commit(), once per control period, with the inputs of the latest
output_sample() call (which changes no state). `history` holds (t, â) per sample (every
`history_every`-th): what a page draws against the true β = base.of(parameter_vector(robot)).
"""
from __future__ import annotations

import numpy as np

from app.physics.law import ControlSample
from app.physics.robot import Robot
from app.references import Reference

from .base import SampleController
from .gains import joint_vector
from .regressor import BaseParameters, Regressor, base_parameters


def _gain_matrix(name: str, value, r: int) -> np.ndarray:
    """A scalar, an (r,) diagonal or an (r, r) matrix as an (r, r) matrix."""
    arr = np.array(value, float)
    if arr.ndim == 2:
        if arr.shape != (r, r):
            raise ValueError(f"{name} must be {r} x {r}, got shape {arr.shape}")
        return arr
    return np.diag(joint_vector(name, arr, r))


def excitation(model: Robot, reference: Reference, duration: float, KD=1.0,
               base: BaseParameters | None = None, friction: bool = True, dt: float = 0.01) -> np.ndarray:
    """M = mean over t ∈ [0, duration) of Y_bᵀ K_D⁻¹ Y_b at (q*, q̇*, q̈*)(t), shape (r, r).

    Its small eigenvalues are the directions the reference hardly excites (zero: never);
    Γ = γ M⁻¹ of a persistently exciting reference balances SlotineLi's adaptation."""
    reg = Regressor(model, friction)
    base = base_parameters(reg) if base is None else base
    w = 1.0 / joint_vector("KD", KD, reg.n)
    Q, V, A = reference.sample_many(np.arange(0.0, duration, dt))
    Ys = [base.select(reg(q, v, a)) for q, v, a in zip(Q, V, A)]
    return sum(Y.T @ (w[:, None] * Y) for Y in Ys) / len(Ys)


class _AdaptiveLaw(SampleController):
    """Common part: the regressor on the controller's model, the estimate and its history.

    model: the controller's model of the robot (its kinematics give Y; its inertial values,
    rotors and friction give the initial estimate â₀ = base.of(π(model)) unless a0 is given).
    base: the base parameters to adapt (default: found numerically on the model)."""

    def __init__(self, model: Robot, period: float, a0: np.ndarray | None = None,
                 base: BaseParameters | None = None, friction: bool = True, history_every: int = 1) -> None:
        super().__init__(period)
        self.model = model
        self.regressor = Regressor(model, friction)
        self.base = base_parameters(self.regressor) if base is None else base
        self.names = self.base.names
        self.a0 = self.base.of(self.regressor.parameters()) if a0 is None else np.array(a0, float)
        if self.a0.shape != self.base.columns.shape:
            raise ValueError(f"a0 has {self.a0.size} values for {self.base.columns.size} base parameters")
        if int(history_every) < 1:
            raise ValueError(f"history_every must be an integer >= 1, got {history_every!r}")
        self.history_every = int(history_every)
        self.estimate = self.a0.copy()
        self._times: list[float] = []
        self._rows: list[np.ndarray] = []
        self._pending: tuple | None = None

    @property
    def n(self) -> int:
        return self.regressor.n

    def true_parameters(self, robot: Robot) -> np.ndarray:
        """β of the robot that is simulated, in this law's base parameters."""
        return self.base.of(self.regressor.parameters(robot))

    @property
    def history(self) -> tuple[np.ndarray, np.ndarray]:
        """(t, â): the sample times and the estimate after each recorded commit, one row each."""
        return np.array(self._times), np.array(self._rows).reshape(-1, self.a0.size)

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        if n != self.n:
            raise ValueError(f"the controller's model has {self.n} joints, the loop {n}")
        self.estimate = self.a0.copy()
        self._times, self._rows = [], []
        self._pending = None

    def _check(self, s: ControlSample) -> None:
        if s.mode != "torque":
            raise ValueError(f"{type(self).__name__} works at the link in N·m: run it in torque mode")

    def _record(self, t: float, k: int) -> None:
        if k % self.history_every == 0:
            self._times.append(t)
            self._rows.append(self.estimate.copy())


class SlotineLi(_AdaptiveLaw):
    """τ = Y_b(q, q̇, q̇_r, q̈_r) â + K_D s,  â ← â + T Γ Y_bᵀ s per period T (module docstring).

    Lambda, KD: scalars or one value per joint; Gamma: a scalar, one value per base parameter
    or an r x r positive definite matrix (Γ = 0: the fixed-model law with â₀)."""

    def __init__(self, model: Robot, period: float, Lambda, KD, Gamma, **kw) -> None:
        super().__init__(model, period, **kw)
        self.Lambda = joint_vector("Lambda", Lambda, self.n)
        self.KD = joint_vector("KD", KD, self.n)
        self.Gamma = _gain_matrix("Gamma", Gamma, self.a0.size)

    def output_sample(self, s: ControlSample) -> np.ndarray:
        self._check(s)
        e, ed = s.q_ref - s.q, s.qd_ref - s.qd
        qd_r = s.qd_ref + self.Lambda * e
        qdd_r = s.qdd_ref + self.Lambda * ed
        sv = ed + self.Lambda * e
        Y = self.base.select(self.regressor.slotine_li(s.q, s.qd, qd_r, qdd_r))
        self._pending = (s.t, s.k, Y, sv)
        return Y @ self.estimate + self.KD * sv

    def commit(self, u_applied: np.ndarray) -> None:
        if self._pending is None:
            return
        t, k, Y, sv = self._pending
        self.estimate = self.estimate + self.period * (self.Gamma @ (Y.T @ sv))
        self._pending = None
        self._record(t, k)


class RLSComputedTorque(_AdaptiveLaw):
    """Computed torque on a model identified while running (recursive least squares).

    τ = Y_b(q, q̇, v) â,  v = q̈* + K_d ė + K_p e  (= D̂ v + Ĉ q̇ + ĝ + Î_a v + F̂_v q̇).

    Identification, once per period T, on the interval [t_{k−1}, t_k] that just ended, over
    which the applied torque u_{k−1} (passed to commit) was held: the measurement
        τ = u_{k−1} = Y_b(q̄, q̄̇, q̈̄) β,   q̄ = (q_k + q_{k−1})/2, q̄̇ = (q̇_k + q̇_{k−1})/2,
        q̈̄ = (q̇_k − q̇_{k−1})/T    (central differences of the measured q̇: O(T²) at the midpoint),
    and with Φ = Y_b(q̄, q̄̇, q̈̄), forgetting factor λ ∈ (0, 1]:
        G = P Φᵀ (λ I + Φ P Φᵀ)⁻¹,  â ← â + G (τ − Φ â),  P ← (P − G Φ P)/λ.
    P0: the initial covariance (scalar, diagonal or matrix), the weight of the data against â₀.
    λ < 1 forgets old data; without excitation P then grows (λ⁻ᵏ): keep λ near 1."""

    def __init__(self, model: Robot, period: float, Kp, Kd, forgetting: float = 1.0, P0=1.0, **kw) -> None:
        super().__init__(model, period, **kw)
        if not 0 < forgetting <= 1:
            raise ValueError(f"the forgetting factor must be in (0, 1], got {forgetting!r}")
        self.Kp = joint_vector("Kp", Kp, self.n)
        self.Kd = joint_vector("Kd", Kd, self.n)
        self.forgetting = float(forgetting)
        self.P0 = _gain_matrix("P0", P0, self.a0.size)
        self.P = self.P0.copy()
        self._last: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        super().reset(n, e0)
        self.P = self.P0.copy()
        self._last = None

    def output_sample(self, s: ControlSample) -> np.ndarray:
        self._check(s)
        e, ed = s.q_ref - s.q, s.qd_ref - s.qd
        v = s.qdd_ref + self.Kd * ed + self.Kp * e
        self._pending = (s.t, s.k, s.q.copy(), s.qd.copy())
        return self.base.select(self.regressor(s.q, s.qd, v)) @ self.estimate

    def commit(self, u_applied: np.ndarray) -> None:
        if self._pending is None:
            return
        t, k, q, qd = self._pending
        if self._last is not None:
            q0, qd0, u0 = self._last
            Phi = self.base.select(self.regressor((q + q0) / 2, (qd + qd0) / 2, (qd - qd0) / self.period))
            self._update(Phi, u0)
        self._last = (q, qd, np.array(u_applied, float))
        self._pending = None
        self._record(t, k)

    def _update(self, Phi: np.ndarray, tau: np.ndarray) -> None:
        lam, P = self.forgetting, self.P
        PPhiT = P @ Phi.T
        G = np.linalg.solve(lam * np.eye(Phi.shape[0]) + Phi @ PPhiT, PPhiT.T).T
        self.estimate = self.estimate + G @ (tau - Phi @ self.estimate)
        P = (P - G @ PPhiT.T) / lam
        self.P = (P + P.T) / 2


class GainScheduledPD(SampleController):
    """Tachometer PD per joint, motor side in volts (course I.2.2), v = K_p (θ* − θ) − K_d θ̇,
    with the gains set from J_eff so that every joint's reduced loop
        J_eff θ̈ + (B_eff + K_d K_m/R) θ̇ + K_p (K_m/R) θ = K_p (K_m/R) θ*
    has the design ω_n and ζ:
        K_p = ω_n² J_eff R / K_m,   K_d = (2 ζ ω_n J_eff − B_eff) R / K_m.
    schedule=True: J_eff = J_m + r² d_kk(q) of the model at the measured q, every sample (gain
    scheduling, I.4.4); False: the model's worst-case J_eff over the joint limits, fixed (then
    ω_n and ζ are the design values only where J_eff is the worst, and higher and lower
    elsewhere: ω_n √(J_worst/J_eff), ζ √(J_worst/J_eff) roughly).
    `gains(q)` gives (K_p, K_d) at a pose; `last_gains` those of the latest sample."""

    def __init__(self, model: Robot, period: float, wn, zeta, schedule: bool = True) -> None:
        super().__init__(period)
        self.model, self.schedule = model, schedule
        n = model.nq
        self.wn, self.zeta = joint_vector("wn", wn, n), joint_vector("zeta", zeta, n)
        acts = model.actuators
        self._R_Km = np.array([a.R / a.Km for a in acts])
        self.B_eff = np.array([a.B_eff for a in acts])
        self._Jm, self._r2 = np.array([a.Jm for a in acts]), np.array([a.r**2 for a in acts])
        self.J_worst = np.array([model.j_eff_range(k).worst for k in range(n)])
        self.last_gains = self.gains(model.q_home())
        self._pending: tuple[np.ndarray, np.ndarray] | None = None

    def j_eff(self, q: np.ndarray) -> np.ndarray:
        if not self.schedule:
            return self.J_worst
        return self._Jm + self._r2 * np.diag(self.model.mass_matrix(q))    # J_m + r² d_kk(q), every joint

    def gains(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        J = self.j_eff(q)
        Kp = self.wn**2 * J * self._R_Km
        Kd = (2 * self.zeta * self.wn * J - self.B_eff) * self._R_Km
        return Kp, Kd

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        if n != self.model.nq:
            raise ValueError(f"the controller's model has {self.model.nq} joints, the loop {n}")

    def output_sample(self, s: ControlSample) -> np.ndarray:
        if s.mode != "voltage":
            raise ValueError(f"{type(self).__name__} works motor side in volts: run it in voltage mode")
        Kp, Kd = self._pending = self.gains(s.q)
        return Kp * (s.y_ref - s.y) - Kd * s.y_dot

    def commit(self, u_applied: np.ndarray) -> None:
        if self._pending is not None:
            self.last_gains, self._pending = self._pending, None

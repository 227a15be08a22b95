"""Proportional, PD and tachometer-feedback joint controllers (course I.2.2)."""
from __future__ import annotations

import control as ct
import numpy as np

from .base import Controller
from .gains import first, gain, joint_vector, reset_first


def filtered_difference(Kd: np.ndarray, tau: np.ndarray, T: float, e: np.ndarray,
                        e_prev: np.ndarray, d_prev: np.ndarray) -> np.ndarray:
    """Backward-Euler discretisation of D(s) = Kd s / (1 + τ s) acting on e.

    τ ḋ + d = Kd ė with ḋ ≈ (d_k − d_{k−1})/T, ė ≈ (e_k − e_{k−1})/T gives
    d_k = (τ d_{k−1} + Kd (e_k − e_{k−1})) / (τ + T), i.e. Kd (1 − z⁻¹) / (τ + T − τ z⁻¹).
    With τ = 0 it is the plain backward difference Kd (e_k − e_{k−1}) / T.
    """
    return (tau * d_prev + Kd * (e - e_prev)) / (tau + T)


class P(Controller):
    """u = Kp e."""

    def __init__(self, period: float, Kp: float | np.ndarray) -> None:
        super().__init__(period)
        self.Kp = gain("Kp", Kp)

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        joint_vector("Kp", self.Kp, n)

    def output(self, t: float, y_ref: np.ndarray, y_ref_dot: np.ndarray,
               y: np.ndarray, y_dot: np.ndarray) -> np.ndarray:
        return self.Kp * (np.asarray(y_ref) - y)

    def transfer_function(self) -> ct.TransferFunction:
        return ct.tf([first(self.Kp)], [1.0])

    reference_transfer_function = transfer_function


class PD(Controller):
    """PD on the error: D(s) = Kp + Kd s / (1 + τ s), τ = 0 for the ideal D_PD = k(1 + T_d s).

    τ filters the derivative term only (the filtered-derivative reading). The course's
    phase-lead D_PhLead = k(1 + T_d s)/(1 + τ s) is the same structure with
    Kp = k, Kd = k (T_d − τ): use PD.phase_lead.

    The derivative is the backward difference of the sampled error, so a step of the reference
    of size A at t = 0 gives the first sample u_0 = Kp A + Kd A / (τ + T): the sampled impulse
    of Kd ė that the tachometer law avoids.
    """

    def __init__(self, period: float, Kp: float | np.ndarray, Kd: float | np.ndarray,
                 tau: float | np.ndarray = 0.0) -> None:
        super().__init__(period)
        self.Kp, self.Kd, self.tau = gain("Kp", Kp), gain("Kd", Kd), gain("tau", tau)
        if np.any(self.tau < 0):
            raise ValueError(f"derivative filter time constant tau must be >= 0, got {tau!r}")
        self._e_prev: np.ndarray | None = None
        self._d_prev: np.ndarray | None = None
        self._pending: tuple[np.ndarray, np.ndarray] | None = None

    @classmethod
    def phase_lead(cls, period: float, k: float | np.ndarray, Td: float | np.ndarray,
                   tau: float | np.ndarray) -> PD:
        """D_PhLead(s) = k (1 + T_d s) / (1 + τ s) (course I.2.2), as Kp + Kd s/(1 + τ s)."""
        k, Td, tau = np.asarray(k, float), np.asarray(Td, float), np.asarray(tau, float)
        return cls(period, Kp=k, Kd=k * (Td - tau), tau=tau)

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        for name in ("Kp", "Kd", "tau"):
            joint_vector(name, getattr(self, name), n)
        self._e_prev = joint_vector("e0", 0.0 if e0 is None else e0, n)
        self._d_prev = np.zeros(n)
        self._pending = None

    def output(self, t: float, y_ref: np.ndarray, y_ref_dot: np.ndarray,
               y: np.ndarray, y_dot: np.ndarray) -> np.ndarray:
        if self._e_prev is None:
            raise reset_first(self)
        e = np.asarray(y_ref, float) - y
        d = filtered_difference(self.Kd, self.tau, self.period, e, self._e_prev, self._d_prev)
        self._pending = (e, d)
        return self.Kp * e + d

    def commit(self, u_applied: np.ndarray) -> None:
        if self._pending is not None:
            self._e_prev, self._d_prev = self._pending
            self._pending = None

    def transfer_function(self) -> ct.TransferFunction:
        Kp, Kd, tau = first(self.Kp), first(self.Kd), first(self.tau)
        return ct.tf([Kp * tau + Kd, Kp], [tau, 1.0])

    reference_transfer_function = transfer_function


class PDTacho(Controller):
    """Tachometer (velocity) feedback, the course's PD law: v = Kp (θ* − θ) − Kd θ̇.

    The derivative acts on the measured velocity y_dot, never on the reference, so a step
    of θ* produces no impulse; in closed loop F_PD(s) = F_TACHO(s)(1 + T_d s).
    """

    def __init__(self, period: float, Kp: float | np.ndarray, Kd: float | np.ndarray) -> None:
        super().__init__(period)
        self.Kp, self.Kd = gain("Kp", Kp), gain("Kd", Kd)

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        joint_vector("Kp", self.Kp, n)
        joint_vector("Kd", self.Kd, n)

    def output(self, t: float, y_ref: np.ndarray, y_ref_dot: np.ndarray,
               y: np.ndarray, y_dot: np.ndarray) -> np.ndarray:
        return self.Kp * (np.asarray(y_ref) - y) - self.Kd * np.asarray(y_dot)

    def transfer_function(self) -> ct.TransferFunction:
        """C_y(s) = Kp + Kd s (improper: fine for margins and feedback, not for ct.ss)."""
        return ct.tf([first(self.Kd), first(self.Kp)], [1.0])

    def reference_transfer_function(self) -> ct.TransferFunction:
        return ct.tf([first(self.Kp)], [1.0])

"""State-space joint models and gain design (course I.2.4): placement, LQR, Luenberger observer.

All designs are for one joint, a single-input single-output model; the controllers in
state_feedback.py stack one design per joint when the joints differ.
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from ..physics.motor import Actuator


def joint_state_space(Jeff: float, Beff: float, Km_over_R: float) -> ct.StateSpace:
    """Reduced joint model of course I.2.1: x = [θ, θ̇], u = v, y = θ.

    J_eff θ̈ + B_eff θ̇ = (K_m/R) v, i.e. Θ/V = (K_m/R) / (s (B_eff + J_eff s)). Motor side as in the
    course; for the link side with torque input (y = q, u = τ) pass Km_over_R = 1.
    """
    A = [[0.0, 1.0], [0.0, -Beff / Jeff]]
    B = [[0.0], [Km_over_R / Jeff]]
    return ct.ss(A, B, [[1.0, 0.0]], [[0.0]])


def joint_state_space_with_current(actuator: Actuator, Jeff: float) -> ct.StateSpace:
    """Third-order motor-side model x = [θ_m, θ̇_m, i_a], u = v, y = θ_m (load torque left out).

    J_eff θ̈ = −B_m θ̇ + K_m i,  L di/dt = v − R i − K_b θ̇; its transfer function is
    Actuator.tf_theta_v(Jeff). Only θ is measured: use it with an observer.
    """
    a = actuator
    A = [[0.0, 1.0, 0.0],
         [0.0, -a.Bm / Jeff, a.Km / Jeff],
         [0.0, -a.Kb / a.L, -a.R / a.L]]
    B = [[0.0], [0.0], [1.0 / a.L]]
    return ct.ss(A, B, [[1.0, 0.0, 0.0]], [[0.0]])


def _siso(sys: ct.StateSpace) -> None:
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"joint designs are single-input single-output, got {sys.ninputs} inputs "
                         f"and {sys.noutputs} outputs")


def _place(A: np.ndarray, B: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """ct.place, or Ackermann's formula when poles repeat (ct.place refuses a pole repeated more
    than rank(B) = 1 times, and the course's ζ = 1 tuning asks exactly for a double pole)."""
    poles = np.asarray(poles, dtype=complex).ravel()
    if len(poles) != A.shape[0]:
        raise ValueError(f"need {A.shape[0]} poles for a {A.shape[0]}-state model, got {len(poles)}")
    close = np.isclose(poles[:, None], poles[None, :], rtol=1e-9, atol=1e-12)
    repeated = np.count_nonzero(close) > len(poles)
    K = ct.acker(A, B, poles) if repeated else ct.place(A, B, poles)
    return np.real(np.asarray(K, dtype=complex)).ravel()


def place_gains(sys: ct.StateSpace, poles) -> np.ndarray:
    """K of shape (nx,) such that eig(A − B K) = poles."""
    _siso(sys)
    return _place(sys.A, sys.B, poles)


def lqr_gains(sys: ct.StateSpace, Q, R) -> np.ndarray:
    """K of shape (nx,) minimising ∫ xᵀQx + R u² dt (continuous-time LQR, ct.lqr)."""
    _siso(sys)
    K, _, _ = ct.lqr(sys, np.atleast_2d(Q), np.atleast_2d(R))
    return np.asarray(K).ravel()


def reference_gain(sys: ct.StateSpace, K: np.ndarray) -> float:
    """N = −1 / (C (A − B K)⁻¹ B): unit DC gain from y* to y under u = N y* − K x.

    For the type-1 joint (a free integrator from θ̇ to θ) N = K[0].
    """
    _siso(sys)
    Acl = sys.A - sys.B @ np.atleast_2d(K)
    return float(-1.0 / (sys.C @ np.linalg.solve(Acl, sys.B)).item())


@dataclass(frozen=True)
class Observer:
    """Discrete Luenberger observer of one joint in predictor form, at the controller period:

        x̂_{k+1} = Ad x̂_k + Bd u_k + L (y_k − Cd x̂_k),   e_{k+1} = (Ad − L Cd) e_k.

    Ad, Bd, Cd: zero-order-hold model (Bd, Cd, L of shape (nx,)). Ed (shape (nx,), or None): the
    column of a known input w held over the period, e.g. a load computed from the measured y; the
    update then adds Ed w_k.
    """

    period: float
    Ad: np.ndarray
    Bd: np.ndarray
    Cd: np.ndarray
    L: np.ndarray
    Ed: np.ndarray | None = None

    def poles(self) -> np.ndarray:
        """z-plane eigenvalues of the estimation error dynamics Ad − L Cd."""
        return np.linalg.eigvals(self.Ad - np.outer(self.L, self.Cd))


def design_observer(sys: ct.StateSpace, period: float, poles, E=None) -> Observer:
    """Observer for the continuous joint model sys, its poles given in continuous time.

    The plant is discretised by ZOH (ct.c2d) and the poles mapped by z = exp(s T); L comes from
    pole placement on the dual pair (Adᵀ, Cdᵀ). E (shape (nx,)): the column of a known input of
    the model, ẋ = A x + B u + E w, discretised with B (w held over the period as u is).
    """
    _siso(sys)
    B = np.asarray(sys.B)
    if E is not None:
        B = np.column_stack([B, np.asarray(E, dtype=float).ravel()])
    d = ct.c2d(ct.ss(sys.A, B, sys.C, np.zeros((1, B.shape[1]))), period, method="zoh")
    z = np.exp(np.asarray(poles, dtype=complex).ravel() * period)
    L = _place(d.A.T, d.C.T, z)
    Bd = np.asarray(d.B)
    return Observer(period=float(period), Ad=np.asarray(d.A), Bd=Bd[:, 0].copy(), Cd=np.asarray(d.C).ravel(),
                    L=L, Ed=None if E is None else Bd[:, 1].copy())

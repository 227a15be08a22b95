"""PID joint controller in the parallel parametrisation, with anti-windup (course I.2.3).

Course law: V = Kp E + (Ki/s) E − Kd s Θ, the derivative acting on the measurement.
For the standard or series forms, convert first: PID(T, **asdict(form.to_parallel())).
"""
from __future__ import annotations

from typing import Literal

import control as ct
import numpy as np

from .base import Controller
from .gains import first, gain, joint_vector, reset_first
from .pd import filtered_difference

Derivative = Literal["measurement", "error"]
AntiWindup = Literal["none", "clamp", "backcalc"]
DERIVATIVES = ("measurement", "error")
ANTIWINDUPS = ("none", "clamp", "backcalc")


def default_tracking_time(Kp: np.ndarray, Ki: np.ndarray, Kd: np.ndarray, period: float) -> np.ndarray:
    """Åström–Hägglund's back-calculation time Tt = √(Ti Td), or Tt = Ti for a PI, never below T.

    Ti = Kp/Ki and Td = Kd/Kp are the standard-form times. Joints without integral action get
    Tt = ∞ (nothing to unwind). The floor at one period keeps the discrete tracking loop,
    whose pole is 1 − T/Tt, from oscillating.
    """
    if np.any((Ki != 0) & (Kp <= 0)):
        raise ValueError("the default back-calculation time Tt = sqrt(Ti Td) needs Kp > 0 "
                         "(Ti = Kp/Ki, Td = Kd/Kp): pass Tt explicitly")
    with np.errstate(divide="ignore", invalid="ignore"):
        Ti = Kp / Ki
        Td = np.where(Kp > 0, Kd / Kp, 0.0)
        Tt = np.where(Td > 0, np.sqrt(np.abs(Ti) * Td), np.abs(Ti))
    return np.where(Ki != 0, np.maximum(Tt, period), np.inf)


class PID(Controller):
    """u = Kp e + I + D in the parallel form.

    I is the integral term itself (units of u), forward Euler: I_{k+1} = I_k + T Ki e_k, advanced
    in commit(), so u_k does not contain e_k through I (discrete integral Ki T/(z − 1)).
    D = −Kd ẏ (derivative="measurement", the course's law, y_dot measured, no filter) or
    D = Kd s/(1 + τ s) on the error by backward Euler (derivative="error", see PD).

    Anti-windup, judged from commit(u_applied) against the demand of output():
      "none":     integrate always;
      "clamp":    conditional integration: freeze I while the drive saturates and Ki e pushes
                  further into the saturation;
      "backcalc": I_{k+1} = I_k + T (Ki e_k + (u_applied − u_demand)/Tt); with a constant error
                  in saturation I settles where u_demand − u_applied = Tt Ki e.
    """

    def __init__(self, period: float, Kp: float | np.ndarray, Ki: float | np.ndarray,
                 Kd: float | np.ndarray = 0.0, tau: float | np.ndarray = 0.0,
                 derivative: Derivative = "measurement", antiwindup: AntiWindup = "none",
                 Tt: float | np.ndarray | None = None) -> None:
        super().__init__(period)
        if derivative not in DERIVATIVES:
            raise ValueError(f"unknown derivative {derivative!r}; allowed: {', '.join(DERIVATIVES)}")
        if antiwindup not in ANTIWINDUPS:
            raise ValueError(f"unknown antiwindup {antiwindup!r}; allowed: {', '.join(ANTIWINDUPS)}")
        self.Kp, self.Ki, self.Kd, self.tau = (gain(n, v) for n, v in
                                               (("Kp", Kp), ("Ki", Ki), ("Kd", Kd), ("tau", tau)))
        if np.any(self.tau < 0):
            raise ValueError(f"derivative filter time constant tau must be >= 0, got {tau!r}")
        if derivative == "measurement" and np.any(self.tau != 0):
            raise ValueError("tau filters the difference of the error; with derivative='measurement' "
                             "the measured velocity is used as is: use derivative='error' or tau=0")
        self.Tt: np.ndarray | None = None
        if antiwindup == "backcalc":
            if Tt is None:
                Tt = default_tracking_time(self.Kp, self.Ki, self.Kd, self.period)
            elif np.any(gain("Tt", Tt) < self.period):
                raise ValueError(f"back-calculation time Tt must be >= the period T = {self.period} "
                                 f"(the discrete tracking loop has the pole 1 − T/Tt), got {Tt!r}")
            self.Tt = gain("Tt", Tt)
        elif Tt is not None:
            raise ValueError("Tt is the back-calculation tracking time: it needs antiwindup='backcalc'")
        self.derivative, self.antiwindup = derivative, antiwindup
        self.integral: np.ndarray | None = None
        # what the integral term holds when reset: a loop starting at rest under a load starts
        # with the integrator already carrying it (see app.experiments.rest_state)
        self.integral0: np.ndarray | None = None
        self._e_prev: np.ndarray | None = None
        self._d_prev: np.ndarray | None = None
        self._pending: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        for name in ("Kp", "Ki", "Kd", "tau") + (("Tt",) if self.Tt is not None else ()):
            joint_vector(name, getattr(self, name), n)
        self.integral = np.zeros(n) if self.integral0 is None else joint_vector("integral0", self.integral0, n)
        self._TKi = self.period * self.Ki
        self._e_prev = joint_vector("e0", 0.0 if e0 is None else e0, n)
        self._d_prev = np.zeros(n)
        self._pending = None

    def output(self, t: float, y_ref: np.ndarray, y_ref_dot: np.ndarray,
               y: np.ndarray, y_dot: np.ndarray) -> np.ndarray:
        if self.integral is None:
            raise reset_first(self)
        e = y_ref - y
        if self.derivative == "measurement":
            u = self.Kp * e + self.integral
            d = None
            u -= self.Kd * y_dot
        else:
            d = filtered_difference(self.Kd, self.tau, self.period, e, self._e_prev, self._d_prev)
            u = self.Kp * e + self.integral + d
        self._pending = (e, d, u)
        return u

    def commit(self, u_applied: np.ndarray) -> None:
        if self._pending is None:
            return
        e, d, u = self._pending
        step = self._TKi * e
        if self.antiwindup == "clamp":
            tol = 1e-9 * (1.0 + np.abs(u))
            pushes_further = ((u - u_applied > tol) & (step > 0)) | ((u_applied - u > tol) & (step < 0))
            step = np.where(pushes_further, 0.0, step)
        elif self.antiwindup == "backcalc":
            step = step + self.period * (u_applied - u) / self.Tt
        self.integral += step
        if d is not None:
            self._e_prev, self._d_prev = e, d
        self._pending = None

    def transfer_function(self) -> ct.TransferFunction:
        """C_y(s) = Kp + Ki/s + Kd s [/(1 + τ s) for derivative="error"]; improper when unfiltered."""
        s = ct.tf("s")
        Kp, Ki, Kd, tau = first(self.Kp), first(self.Ki), first(self.Kd), first(self.tau)
        return Kp + Ki / s + Kd * s / (1 + tau * s)

    def reference_transfer_function(self) -> ct.TransferFunction:
        """C_r(s) = Kp + Ki/s with the derivative on the measurement, else C_y(s)."""
        if self.derivative == "error":
            return self.transfer_function()
        s = ct.tf("s")
        return first(self.Kp) + first(self.Ki) / s

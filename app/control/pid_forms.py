"""The three PID configurations of course I.2.3, their conversions, and the symmetric optimum.

    standard  D(s) = k (1 + 1/(Ti s) + Td s)
    parallel  D(s) = Kp + Ki/s + Kd s
    series    D(s) = k'/(Ti' s) (1 + Ti' s)(1 + Td' s)

They are not equivalent: the series form has real zeros only, so a standard or parallel PID
with complex zeros (Ti < 4 Td) has no series counterpart. The forms are ideal (improper)
transfer functions: python-control accepts them for frequency responses, margins and
feedback() with a strictly proper plant, but refuses ct.ss, ct.c2d and time responses of
the controller alone. These forms need integral action (finite Ti > 0); a PD is a PD.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np


def _check_times(form: str, Ti: float, Td: float) -> None:
    if not (0 < Ti < math.inf):
        raise ValueError(f"{form} PID needs a finite integral time Ti > 0, got Ti = {Ti!r}")
    if not Td >= 0:
        raise ValueError(f"{form} PID needs a derivative time Td >= 0, got Td = {Td!r}")


@dataclass(frozen=True)
class PIDStandard:
    """k (1 + 1/(Ti s) + Td s)."""

    k: float
    Ti: float
    Td: float = 0.0

    def __post_init__(self) -> None:
        _check_times("standard", self.Ti, self.Td)

    def transfer_function(self) -> ct.TransferFunction:
        return ct.tf([self.k * self.Ti * self.Td, self.k * self.Ti, self.k], [self.Ti, 0.0])

    def zeros(self) -> np.ndarray:
        return np.roots([self.Ti * self.Td, self.Ti, 1.0])

    def to_standard(self) -> PIDStandard:
        return self

    def to_parallel(self) -> PIDParallel:
        return PIDParallel(Kp=self.k, Ki=self.k / self.Ti, Kd=self.k * self.Td)

    def to_series(self) -> PIDSeries:
        """Ti' + Td' = Ti, Ti' Td' = Ti Td, k'/Ti' = k/Ti; Ti' ≥ Td' (the integral zero is the slower one)."""
        Ti, Td = self.Ti, self.Td
        discriminant = Ti * (Ti - 4.0 * Td)
        if discriminant < 0:
            raise ValueError("the series form has real zeros only; this PID's zeros are complex "
                             f"(Ti < 4 Td: Ti = {Ti!r}, Td = {Td!r})")
        Ti_s = 0.5 * (Ti + math.sqrt(discriminant))
        return PIDSeries(k=self.k * Ti_s / Ti, Ti=Ti_s, Td=Ti * Td / Ti_s)


@dataclass(frozen=True)
class PIDParallel:
    """Kp + Ki/s + Kd s."""

    Kp: float
    Ki: float
    Kd: float = 0.0

    def transfer_function(self) -> ct.TransferFunction:
        return ct.tf([self.Kd, self.Kp, self.Ki], [1.0, 0.0])

    def zeros(self) -> np.ndarray:
        return np.roots([self.Kd, self.Kp, self.Ki])

    def to_standard(self) -> PIDStandard:
        """k = Kp, Ti = Kp/Ki, Td = Kd/Kp (needs Kp ≠ 0 and Ki ≠ 0)."""
        if self.Kp == 0 or self.Ki == 0:
            raise ValueError(f"the standard form needs Kp != 0 and Ki != 0, got Kp = {self.Kp!r}, Ki = {self.Ki!r}")
        return PIDStandard(k=self.Kp, Ti=self.Kp / self.Ki, Td=self.Kd / self.Kp)

    def to_parallel(self) -> PIDParallel:
        return self

    def to_series(self) -> PIDSeries:
        return self.to_standard().to_series()


@dataclass(frozen=True)
class PIDSeries:
    """k'/(Ti' s) (1 + Ti' s)(1 + Td' s), fields k = k', Ti = Ti', Td = Td'."""

    k: float
    Ti: float
    Td: float = 0.0

    def __post_init__(self) -> None:
        _check_times("series", self.Ti, self.Td)

    def transfer_function(self) -> ct.TransferFunction:
        num = np.polymul([self.Ti, 1.0], [self.Td, 1.0]) * self.k
        return ct.tf(num, [self.Ti, 0.0])

    def zeros(self) -> np.ndarray:
        return np.array([-1.0 / self.Ti] + ([-1.0 / self.Td] if self.Td > 0 else []))

    def to_standard(self) -> PIDStandard:
        """k = k'(Ti' + Td')/Ti', Ti = Ti' + Td', Td = Ti' Td'/(Ti' + Td')."""
        Ti = self.Ti + self.Td
        return PIDStandard(k=self.k * Ti / self.Ti, Ti=Ti, Td=self.Ti * self.Td / Ti)

    def to_parallel(self) -> PIDParallel:
        return self.to_standard().to_parallel()

    def to_series(self) -> PIDSeries:
        return self


def symmetric_optimum(Kv: float, T1: float, a: float = 2.0, T2: float = 0.0) -> PIDSeries:
    """Symmetric-optimum PI (T2 = 0) or PID for the plant G(s) = Kv / (s (1 + T1 s)(1 + T2 s)).

    The derivative zero cancels the lag T2 (Td' = T2); the PI part k'(1 + Ti' s)/(Ti' s) then
    faces Kv/(s(1 + T1 s)), and the open loop L = k' Kv (1 + Ti' s)/(Ti' s² (1 + T1 s)) has the
    phase −π + atan(ω Ti') − atan(ω T1), maximal at ω = 1/√(Ti' T1). Choosing Ti' = a² T1 puts
    that maximum at ω_c = 1/(a T1), |L(jω_c)| = k' Kv a T1 = 1 makes ω_c the crossover:
        k' = 1/(a Kv T1),  phase margin = atan(a) − atan(1/a) = atan((a² − 1)/(2a)),
    the Bode plot being symmetric about ω_c. a = 2 is the classic choice (36.9°).

    Joint model of course I.2.1 on the motor side: Kv = K_m/(R B_eff), T1 = J_eff/B_eff.
    """
    if not a > 1:
        raise ValueError(f"symmetric optimum needs a > 1 (phase margin atan((a²−1)/(2a)) > 0), got a = {a!r}")
    if not (Kv > 0 and T1 > 0 and T2 >= 0):
        raise ValueError(f"symmetric optimum needs Kv > 0, T1 > 0, T2 >= 0, got {Kv!r}, {T1!r}, {T2!r}")
    return PIDSeries(k=1.0 / (a * Kv * T1), Ti=a * a * T1, Td=T2)

"""The full third-order motor against the reduced second-order one (course I.1).

Compared on the speed Ω_m/V (the position adds the same integrator to both):
    full     Ω_m/V = K_m / (K_b K_m + (R + L s)(B_m + J s))
    reduced  Ω_m/V = (K_m/R) / (B_eff + J s),   B_eff = B_m + K_b K_m / R,
which agree when the electrical time constant L/R is far below the mechanical ones.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import control as ct
import numpy as np

from app.analysis.joint_loop import reduction_check
from app.physics.motor import Actuator


@dataclass(frozen=True)
class MotorComparison:
    t: np.ndarray                 # s
    speed_full: np.ndarray        # θ̇_m (rad/s) for a 1 V step
    speed_reduced: np.ndarray
    omega: np.ndarray             # rad/s
    mag_full_db: np.ndarray       # |Θ_m/V| in dB
    mag_reduced_db: np.ndarray
    phase_full_deg: np.ndarray
    phase_reduced_deg: np.ndarray
    ratio: float                  # (L/R)/(J/B_m), the notes' criterion
    holds: bool                   # the reduction is valid (see joint_loop.reduction_check)
    poles_full: np.ndarray
    pole_reduced: float
    max_speed_gap: float          # max |full − reduced| / final speed over the step

    @property
    def final_speed(self) -> float:
        return float(self.speed_reduced[-1])


def speed_tfs(a: Actuator, J: float) -> tuple[ct.TransferFunction, ct.TransferFunction]:
    s = ct.tf("s")
    full = a.Km / (a.Kb * a.Km + (a.R + a.L * s) * (a.Bm + J * s))
    reduced = (a.Km / a.R) / (a.B_eff + J * s)
    return full, reduced


def compare_motor_models(a: Actuator, J: float | None = None, n: int = 400) -> MotorComparison:
    """Step (1 V) and Bode of both models with J = J_m (or a given J_eff)."""
    J = a.Jm if J is None else J
    full, reduced = speed_tfs(a, J)
    poles = np.sort_complex(ct.poles(full))
    slow = min(abs(p.real) for p in poles)
    t = np.linspace(0.0, 6.0 / slow, n)
    y_full = ct.step_response(full, T=t).outputs
    y_red = ct.step_response(reduced, T=t).outputs
    fast = max(abs(p) for p in poles)
    omega = np.logspace(math.log10(slow / 100), math.log10(fast * 100), 300)
    integrator = ct.tf([1.0], [1.0, 0.0])
    rf = ct.frequency_response(full * integrator, omega)
    rr = ct.frequency_response(reduced * integrator, omega)
    check = reduction_check(a, J)
    final = float(y_red[-1])
    return MotorComparison(
        t=t, speed_full=np.asarray(y_full), speed_reduced=np.asarray(y_red), omega=omega,
        mag_full_db=20 * np.log10(np.abs(rf.complex)), mag_reduced_db=20 * np.log10(np.abs(rr.complex)),
        phase_full_deg=np.degrees(np.unwrap(np.angle(rf.complex))),
        phase_reduced_deg=np.degrees(np.unwrap(np.angle(rr.complex))),
        ratio=check.ratio, holds=check.holds, poles_full=poles, pole_reduced=-a.B_eff / J,
        max_speed_gap=float(np.max(np.abs(np.asarray(y_full) - np.asarray(y_red))) / final))

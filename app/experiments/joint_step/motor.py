"""The motor of the stepped joint (course I.1): the full third-order model against the reduced
second-order one (fast), the rotor without back-emf, and the closed loop with the full model."""
from __future__ import annotations

import dataclasses
import functools
import math

import control as ct
import numpy as np

from app.analysis import linear
from app.analysis.joint_loop import reduction_check
from app.analysis.motor_models import MotorComparison
from app.analysis.step import step_response
from app.physics.motor import Actuator


@functools.lru_cache(maxsize=64)
def motor_comparison(a: Actuator, J: float, n: int = 400) -> MotorComparison:
    """What app.analysis.motor_models.compare_motor_models(a, J, n) returns — the same time and
    frequency grids, the same numbers (a unit test compares them) — fifty times faster: the
    speed steps by one matrix exponential (model.step_response) and the Bode diagram by
    evaluating the polynomials at jω, instead of python-control's general routines."""
    den = np.array([a.L * J, a.L * a.Bm + a.R * J, a.R * a.Bm + a.Kb * a.Km])   # Ω_m/V = K_m/den
    poles = np.sort_complex(np.roots(den).astype(complex))
    slow = min(abs(p.real) for p in poles)
    fast = max(abs(p) for p in poles)
    t = np.linspace(0.0, 6.0 / slow, n)
    y_full = step_response(ct.tf([a.Km], den), t)
    y_red = (a.Km / a.R) / a.B_eff * -np.expm1(-a.B_eff / J * t)
    omega = np.logspace(math.log10(slow / 100), math.log10(fast * 100), 300)
    s = 1j * omega
    h_full = a.Km / (np.polyval(den, s) * s)                       # Θ_m/V = Ω_m/(V s)
    h_red = (a.Km / a.R) / ((J * s + a.B_eff) * s)
    check = reduction_check(a, J)
    return MotorComparison(
        t=t, speed_full=y_full, speed_reduced=y_red, omega=omega,
        mag_full_db=20 * np.log10(np.abs(h_full)), mag_reduced_db=20 * np.log10(np.abs(h_red)),
        phase_full_deg=np.degrees(np.unwrap(np.angle(h_full))),
        phase_reduced_deg=np.degrees(np.unwrap(np.angle(h_red))),
        ratio=check.ratio, holds=check.holds, poles_full=poles, pole_reduced=-a.B_eff / J,
        max_speed_gap=float(np.max(np.abs(y_full - y_red)) / y_red[-1]))


def final_speed(a: Actuator) -> float:
    """Ω_m/V at s = 0 for 1 V: K_m/(R B_m + K_b K_m) = (K_m/R)/B_eff [rad/s] (both models)."""
    return a.Km / (a.R * a.Bm + a.Kb * a.Km)


def speed_without_back_emf(a: Actuator, J: float, t: np.ndarray) -> np.ndarray:
    """θ̇_m(t) for 1 V if the rotor made no back-emf (K_b = 0, L → 0): J θ̈ + B_m θ̇ = K_m/R."""
    if a.Bm == 0:
        return a.Km / (a.R * J) * t
    return a.Km / (a.R * a.Bm) * -np.expm1(-a.Bm / J * t)


@functools.lru_cache(maxsize=64)
def full_model_loop(loop: linear.JointLoop) -> tuple[np.ndarray, bool]:
    """Closed-loop poles and stability of the same loop with the full (R, L) motor model."""
    full = dataclasses.replace(loop, model="full")
    return linear.closed_loop_poles(full), linear.is_stable(full)

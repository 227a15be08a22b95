"""Effective inertia and coupling along a motion (course I.1 and I.3.2).

For joint k the notes split the link torque into τ_k = d_kk(q) q̈_k + d_k, with
    d_k = Σ_{j≠k} d_kj(q) q̈_j + Σ_l c_kl(q, q̇) q̇_l + g_k(q),
and on the motor side (J_m + r² d_kk(q)) θ̈_m + B_eff θ̇_m = (K_m/R) v − r d_k. These functions
evaluate both along a logged motion, and show how the gear ratio r shrinks the variation of
J_eff and the weight of r d_k.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DisturbanceParts:
    """The three parts of d_k along a motion (link side, N·m), and their sum."""

    coupling: np.ndarray   # Σ_{j≠k} d_kj q̈_j: the other joints' accelerations
    velocity: np.ndarray   # Σ_l c_kl q̇_l: Coriolis and centrifugal
    gravity: np.ndarray    # g_k

    @property
    def total(self) -> np.ndarray:
        return self.coupling + self.velocity + self.gravity


def j_eff_along(robot, k: int, q: np.ndarray) -> np.ndarray:
    """J_m + r² d_kk(q(t)) for every row of q (motor side, kg·m²)."""
    return np.array([robot.j_eff(k, qi) for qi in q])


def disturbance_parts(robot, k: int, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> DisturbanceParts:
    """d_k split into coupling, velocity and gravity terms, for every row of (q, q̇, q̈)."""
    coupling, velocity, gravity = (np.empty(len(q)) for _ in range(3))
    others = np.arange(robot.nq) != k
    for i, (qi, vi, ai) in enumerate(zip(q, qd, qdd)):
        D = robot.mass_matrix(qi)
        coupling[i] = D[k, others] @ ai[others]
        velocity[i] = robot.coriolis(qi, vi)[k] @ vi
        gravity[i] = robot.gravity(qi)[k]
    return DisturbanceParts(coupling, velocity, gravity)


@dataclass(frozen=True)
class GearSweep:
    """Against the gear ratio r: the relative spread of J_eff(q) over the joint ranges,
    (max − min)/mean, and the share of the rotor in J_eff at its mean, J_m / J_eff."""

    r: np.ndarray
    spread: np.ndarray
    rotor_share: np.ndarray


def gear_sweep(robot, k: int, r_values: np.ndarray) -> GearSweep:
    """J_eff = J_m + r² d_kk: d_kk's range is taken once from the robot, then scaled by r²."""
    rng = robot.j_eff_range(k)
    a = robot.actuators[k]
    d_min, d_max, d_mean = ((x - a.Jm) / a.r**2 for x in (rng.min, rng.worst, rng.mean))
    r = np.asarray(r_values, float)
    mean = a.Jm + r**2 * d_mean
    return GearSweep(r, r**2 * (d_max - d_min) / mean, a.Jm / mean)

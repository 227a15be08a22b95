"""Dry friction at a joint held by a position loop (motor side, the course's convention θ = θ_m).

At rest (θ̇ = 0, the current settled at i = v/R) the motor gives τ_m = K_m v / R, and the joint
stays at rest while what it must hold is within its static friction:

    −T_s− ≤ K_m v / R − r d ≤ T_s+

(r d: the load the motor carries, gravity at rest). A P or PD law gives v = K_p ε at rest (the
derivative term vanishes with θ̇), so the joint can stop anywhere in the **dead band**

    (r d − T_s−) R / (K_p K_m)  ≤  ε  ≤  (r d + T_s+) R / (K_p K_m),

around the gravity error ε_pos = r d R/(K_p K_m) of the course; with T_s = T_c this is the
Coulomb dead band T_c/(K_p K_m/R). A stuck joint breaks away when v leaves
[(r d − T_s−) R/K_m, (r d + T_s+) R/K_m]: an integral action winds v up until it does, and when
T_s > T_c the joint then jumps (the friction drops to T_c), overshoots, sticks on the other side,
and the integral winds back: the stick–slip limit cycle called hunting.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class JointFriction:
    """Motor-side magnitudes (N·m): Coulomb tc_pos (θ̇ > 0), tc_neg (θ̇ < 0); static ts_pos, ts_neg."""

    tc_pos: float
    tc_neg: float
    ts_pos: float
    ts_neg: float

    @classmethod
    def of(cls, actuator, coulomb: float = 1.0, stiction: float = 1.0) -> "JointFriction":
        """An actuator's friction (app.physics.motor.Actuator) scaled as the simulator does it."""
        cp, cn = coulomb * abs(actuator.tau_c_pos), coulomb * abs(actuator.tau_c_neg)
        return cls(cp, cn, stiction * cp, stiction * cn)

    @property
    def any(self) -> bool:
        return self.ts_pos > 0 or self.ts_neg > 0


def breakaway_voltages(fr: JointFriction, R: float, Km: float, r_d: float = 0.0) -> tuple[float, float]:
    """(v_lo, v_hi): the armature voltages at rest between which static friction holds the joint."""
    return (r_d - fr.ts_neg) * R / Km, (r_d + fr.ts_pos) * R / Km


def sliding_voltages(fr: JointFriction, R: float, Km: float, r_d: float = 0.0) -> tuple[float, float]:
    """(v_lo, v_hi) at rest for the Coulomb friction: the voltage a slow motion needs."""
    return (r_d - fr.tc_neg) * R / Km, (r_d + fr.tc_pos) * R / Km


def dead_band(fr: JointFriction, Kp: float, R: float, Km: float, r_d: float = 0.0) -> tuple[float, float] | None:
    """(ε_lo, ε_hi) [motor rad]: the errors at which a P/PD loop's joint can stay at rest; None
    without proportional action."""
    if not Kp > 0:
        return None
    lo, hi = breakaway_voltages(fr, R, Km, r_d)
    return lo / Kp, hi / Kp


def breakaways(stuck: np.ndarray) -> np.ndarray:
    """Indices k at which a stuck joint starts to slide (stuck[k−1] and not stuck[k])."""
    s = np.asarray(stuck, bool)
    return np.flatnonzero(s[:-1] & ~s[1:]) + 1


def stuck_spells(t: np.ndarray, stuck: np.ndarray) -> list[tuple[float, float]]:
    """[(t_start, t_end)] of the spells during which the joint is stuck."""
    s = np.asarray(stuck, bool)
    if not s.any():
        return []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], s.astype(np.int8), [0]])))
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    return [(float(t[a]), float(t[b - 1]) + dt) for a, b in zip(edges[0::2], edges[1::2])]


def hunting_period(t: np.ndarray, stuck: np.ndarray, direction: np.ndarray) -> float | None:
    """The period [s] of a hunting cycle: the mean spacing of the break-aways in the same
    direction (direction[k] = sign of the velocity just after step k), over the second half of
    the run; None with fewer than two such spacings."""
    k = breakaways(stuck)
    k = k[k >= len(t) // 2]
    if k.size < 3:
        return None
    d = np.sign(direction[k])
    spacings = [np.diff(t[k[d == s]]) for s in (1.0, -1.0)]
    spacings = np.concatenate([x for x in spacings if x.size])
    return float(np.mean(spacings)) if spacings.size >= 2 else None

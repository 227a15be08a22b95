"""The actuated joint of course chapter I.1: a permanent-magnet DC motor behind a gear.

Course conventions: θ_s = q = r·θ_m (r = 1 for direct drive), the motor obeys
    J_m θ̈_m = −B_m θ̇_m + τ_m − r τ_l,   τ_m = K_m i_a,   L di_a/dt + R i_a = v − K_b θ̇_m.
Seen from the link, the rotor adds the inertia J_m/r² and the viscous friction B_m/r², and
the motor torque arrives as K_m i_a / r.
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct


@dataclass(frozen=True)
class Actuator:
    """Motor + gear data of one joint, motor-side values, SI units.

    tau_c_pos / tau_c_neg: motor-side Coulomb friction torque for θ̇_m > 0 / θ̇_m < 0
    (tau_c_neg is stored as a positive magnitude or a negative signed value; only |·| is used).
    v_max: armature voltage limit (the drive saturates at ±v_max).
    illustrative: True when the electrical values are plausible choices, not published data.
    """

    R: float
    L: float
    Km: float
    Kb: float
    Jm: float
    Bm: float
    r: float = 1.0
    v_max: float = 24.0
    tau_c_pos: float = 0.0
    tau_c_neg: float = 0.0
    illustrative: bool = False

    def __post_init__(self) -> None:
        for name in ("R", "L", "Km", "Kb", "Jm", "r", "v_max"):
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"actuator field {name} must be > 0, got {value!r}")
        if self.Bm < 0:
            raise ValueError(f"actuator field Bm must be >= 0, got {self.Bm!r}")
        if self.r > 1:
            raise ValueError(f"gear ratio r = θ_s/θ_m must be <= 1 (r = 1 is direct drive), got {self.r!r}")

    @property
    def B_eff(self) -> float:
        """Effective friction B_eff = B_m + K_b K_m / R (the back-emf 'physical feedback')."""
        return self.Bm + self.Kb * self.Km / self.R

    @property
    def armature(self) -> float:
        """Rotor inertia reflected to the link side, J_m / r²."""
        return self.Jm / self.r**2

    @property
    def link_viscous(self) -> float:
        """Motor friction reflected to the link side, B_m / r²."""
        return self.Bm / self.r**2

    @property
    def link_coulomb(self) -> tuple[float, float]:
        """Coulomb friction magnitudes on the link side (q̇ > 0, q̇ < 0): |T_c±| / r."""
        return abs(self.tau_c_pos) / self.r, abs(self.tau_c_neg) / self.r

    @property
    def electrical_time_constant(self) -> float:
        return self.L / self.R

    def reduction_ratio(self, J: float | None = None) -> float:
        """(L/R) / (J/B_m): the reduced second-order model holds when this is << 1.

        J defaults to J_m; pass J_eff to judge the loaded motor.
        """
        J = self.Jm if J is None else J
        return (self.L / self.R) * self.Bm / J  # = 0 without friction: J/B_m is then infinite

    def voltage_for_link_torque(self, tau_link: float) -> float:
        """Steady armature voltage that makes the motor hold a link torque (θ̇_m = 0): v = R r τ / K_m."""
        return self.R * self.r * tau_link / self.Km

    # --- transfer functions (python-control), motor side, θ = θ_m -------------------------
    def tf_theta_v(self, J: float | None = None) -> ct.TransferFunction:
        """Full third-order Θ_m(s)/V(s) = K_m / (s (K_b K_m + (R + L s)(B_m + J s)))."""
        J = self.Jm if J is None else J
        den = _poly_mul([self.L, self.R], [J, self.Bm])
        den[-1] += self.Kb * self.Km
        return ct.tf([self.Km], den + [0.0])

    def tf_theta_load(self, J: float | None = None) -> ct.TransferFunction:
        """Full third-order Θ_m(s)/τ_l(s) = −r (R + L s) / (s (K_b K_m + (R + L s)(B_m + J s)))."""
        J = self.Jm if J is None else J
        den = _poly_mul([self.L, self.R], [J, self.Bm])
        den[-1] += self.Kb * self.Km
        return ct.tf([-self.r * self.L, -self.r * self.R], den + [0.0])

    def tf_theta_v_reduced(self, J: float | None = None) -> ct.TransferFunction:
        """Reduced second-order Θ_m/V = (K_m/R) / (s (B_eff + J s)), valid when L/R << J/B_m."""
        J = self.Jm if J is None else J
        return ct.tf([self.Km / self.R], [J, self.B_eff, 0.0])

    def tf_theta_load_reduced(self, J: float | None = None) -> ct.TransferFunction:
        """Reduced Θ_m/τ_l = −r / (s (B_eff + J s))."""
        J = self.Jm if J is None else J
        return ct.tf([-self.r], [J, self.B_eff, 0.0])


def _poly_mul(a: list[float], b: list[float]) -> list[float]:
    out = [0.0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out

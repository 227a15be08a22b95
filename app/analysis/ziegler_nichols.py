"""The Ziegler–Nichols ultimate-gain rules (an empirical tuning method, course I.2.3): from the gain
K_u at which the proportional loop oscillates steadily and the period P_u of that oscillation,
the gains of a P, PI or PID controller in standard form k(1 + 1/(T_i s) + T_d s), and the same in
the course's parallel gains K_p = k, K_i = k/T_i, K_d = k T_d.

    P     k = 0.5 K_u
    PI    k = 0.45 K_u,  T_i = P_u/1.2
    PID   k = 0.6 K_u,   T_i = P_u/2,  T_d = P_u/8
"""
from __future__ import annotations

import math
from dataclasses import dataclass

RULES = {"P": (0.5, None, None), "PI": (0.45, 1 / 1.2, None), "PID": (0.6, 0.5, 0.125)}


@dataclass(frozen=True)
class Tuning:
    kind: str
    k: float
    Ti: float          # s (inf: no integral action)
    Td: float          # s

    @property
    def Kp(self) -> float:
        return self.k

    @property
    def Ki(self) -> float:
        return 0.0 if math.isinf(self.Ti) else self.k / self.Ti

    @property
    def Kd(self) -> float:
        return self.k * self.Td


def tunings(Ku: float, Pu: float) -> dict[str, Tuning]:
    """The three rules at the ultimate gain Ku [V/rad] and period Pu [s]."""
    if not (Ku > 0 and Pu > 0):
        raise ValueError(f"Ziegler–Nichols needs K_u > 0 and P_u > 0, got {Ku!r}, {Pu!r}")
    out = {}
    for kind, (a, ti, td) in RULES.items():
        out[kind] = Tuning(kind, a * Ku, math.inf if ti is None else ti * Pu, 0.0 if td is None else td * Pu)
    return out


def deviation(Kp: float, Ki: float, Kd: float, target: Tuning) -> float:
    """The largest relative difference between the gains set and the rule's (0 when equal)."""
    pairs = [(Kp, target.Kp), (Ki, target.Ki), (Kd, target.Kd)]
    return max(abs(x - y) / abs(y) if y else abs(x) for x, y in pairs)

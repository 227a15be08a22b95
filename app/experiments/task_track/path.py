"""The Cartesian motion x*(t): a straight line or a half circle from A to B, timed by a quintic.

    line     x(s) = A + s (B − A)
    circle   the half circle of diameter AB: x(s) = c − ρ cos(π s) d + ρ sin(π s) w,
             c = (A + B)/2, ρ = |B − A|/2, d = (B − A)/|B − A|, w ⊥ d in the circle's plane,
             taken on the side of +z (the arc passes above the chord; for a vertical AB, on the
             side of `side`).

The circle's plane is the arm's plane for a planar arm (normal: its joint axis) and the
vertical plane through A and B for the PUMA (normal d × z; the x–z plane for a vertical AB).
s(t) = 10τ³ − 15τ⁴ + 6τ⁵, τ = t/T_move clipped to [0, 1] (app.references.Quintic): the motion
starts and ends at rest (ṡ = s̈ = 0) and its speed peaks at τ = 1/2 at 15/8 · length / T_move.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from app.references import Quintic

_Z = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True, eq=False)
class CartesianPath:
    kind: str              # "line" or "circle"
    A: np.ndarray          # world, m
    B: np.ndarray
    T_move: float          # s
    w: np.ndarray | None = None   # circle: the unit vector from the chord's middle to the arc's

    @classmethod
    def line(cls, A, B, T_move: float) -> CartesianPath:
        return cls("line", np.asarray(A, float), np.asarray(B, float), T_move)

    @classmethod
    def circle(cls, A, B, T_move: float, normal, side) -> CartesianPath:
        """The half circle of diameter AB in the plane of unit normal `normal` (⊥ AB)."""
        A, B = np.asarray(A, float), np.asarray(B, float)
        d = (B - A) / np.linalg.norm(B - A)
        w = np.cross(normal, d)
        w /= np.linalg.norm(w)
        up = w @ _Z
        if up < -1e-12 or (abs(up) <= 1e-12 and w @ side < 0):
            w = -w
        return cls("circle", A, B, T_move, w)

    @property
    def length(self) -> float:
        chord = float(np.linalg.norm(self.B - self.A))
        return chord if self.kind == "line" else math.pi * chord / 2

    @property
    def timing(self) -> Quintic:
        return Quintic(0.0, 1.0, T=self.T_move)

    def at(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, dx/ds, d²x/ds²) at every s of the array `s`, each of shape (len(s), 3)."""
        s = np.asarray(s, float)[:, None]
        if self.kind == "line":
            D = self.B - self.A
            return self.A + s * D, np.broadcast_to(D, (s.shape[0], 3)).copy(), np.zeros((s.shape[0], 3))
        c, rho = (self.A + self.B) / 2, float(np.linalg.norm(self.B - self.A)) / 2
        d = (self.B - self.A) / (2 * rho)
        phi = math.pi * s
        cos, sin = np.cos(phi), np.sin(phi)
        x = c - rho * cos * d + rho * sin * self.w
        dx = math.pi * rho * (sin * d + cos * self.w)
        ddx = math.pi**2 * rho * (cos * d - sin * self.w)
        return x, dx, ddx

    def sample(self, ts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x*, ẋ*, ẍ*) at every time of ts (m, m/s, m/s², world), each (len(ts), 3)."""
        s, sd, sdd = (a[:, 0] for a in self.timing.sample_many(np.asarray(ts, float)))
        x, dx, ddx = self.at(s)
        return x, dx * sd[:, None], ddx * (sd**2)[:, None] + dx * sdd[:, None]

    def s_of(self, t: float) -> float:
        return float(self.timing.sample(t)[0][0])

    def t_of(self, s: float) -> float:
        """The time at which the motion is at s (0 ≤ s ≤ 1)."""
        if s <= 0.0 or s >= 1.0:
            return 0.0 if s <= 0.0 else self.T_move
        return brentq(lambda t: self.s_of(t) - s, 0.0, self.T_move, xtol=1e-12)

    def off_path(self, X) -> np.ndarray:
        """The distance (m) of each point of X (n, 3) from the path (the segment, or the arc)."""
        X = np.atleast_2d(np.asarray(X, float))
        if self.kind == "line":
            D = self.B - self.A
            s = np.clip((X - self.A) @ D / (D @ D), 0.0, 1.0)
            return np.linalg.norm(X - (self.A + s[:, None] * D), axis=1)
        c, rho = (self.A + self.B) / 2, float(np.linalg.norm(self.B - self.A)) / 2
        d = (self.B - self.A) / (2 * rho)
        rel = X - c
        u, v = -(rel @ d), rel @ self.w                  # in-plane, from the centre: A at (ρ, 0)
        off = np.linalg.norm(rel - np.outer(-u, d) - np.outer(v, self.w), axis=1)
        on_arc = v >= 0                                   # the angle atan2(v, u) within [0, π]
        to_circle = np.hypot(np.hypot(u, v) - rho, off)
        to_ends = np.minimum(np.linalg.norm(X - self.A, axis=1), np.linalg.norm(X - self.B, axis=1))
        return np.where(on_arc, to_circle, to_ends)

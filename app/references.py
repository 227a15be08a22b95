"""Reference motions with their derivatives: step, ramp, sine (and a sum of sines), quintic and
trapezoidal point-to-point.

Every reference is vectorised over joints (q0, q1 are arrays of shape (n,) or scalars) and
returns (value, first derivative, second derivative) at time t. Before its start time t0 a
reference rests at q0, which is also what the controllers assume "just before" t = 0.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
import math

import numpy as np


class Reference(ABC):
    @abstractmethod
    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q*, q̇*, q̈*) at time t."""

    def sample_many(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q*, q̇*, q̈*) at every time of ts, each of shape (len(ts), n). Subclasses vectorise."""
        rows = [self.sample(float(t)) for t in ts]
        return tuple(np.array([r[k] for r in rows]) for k in range(3))

    @property
    @abstractmethod
    def duration(self) -> float:
        """Time after which the reference is at rest (inf for a ramp)."""


def _arr(x) -> np.ndarray:
    return np.atleast_1d(np.asarray(x, dtype=float))


@dataclass(frozen=True)
class Step(Reference):
    """q0 before t0, q1 from t0 on. Its derivative is a Dirac at t0, which is not sampled:
    a controller differentiating the error sees the jump through its own difference."""

    q0: np.ndarray
    q1: np.ndarray
    t0: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "q0", _arr(self.q0))
        object.__setattr__(self, "q1", _arr(self.q1) + 0 * _arr(self.q0))

    def sample(self, t: float):
        q = self.q1 if t >= self.t0 else self.q0
        z = np.zeros_like(q)
        return q.copy(), z, z.copy()

    def sample_many(self, ts):
        after = (np.asarray(ts, float) >= self.t0)[:, None]
        q = np.where(after, self.q1, self.q0)
        return q, np.zeros_like(q), np.zeros_like(q)

    @property
    def duration(self) -> float:
        return self.t0


@dataclass(frozen=True)
class FilteredStep(Reference):
    """The step q0 → q1 at t0 seen through the prefilter 1/(1 + T s): q0 + (q1 − q0)(1 − e^(−(t − t0)/T))
    for t ≥ t0. T = 0 is the plain step."""

    q0: np.ndarray
    q1: np.ndarray
    T: float
    t0: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "q0", _arr(self.q0))
        object.__setattr__(self, "q1", _arr(self.q1) + 0 * _arr(self.q0))
        if not (math.isfinite(self.T) and self.T >= 0):
            raise ValueError(f"prefilter time constant T must be finite and >= 0, got {self.T!r}")

    def sample(self, t: float):
        q, qd, qdd = self.sample_many(np.array([t]))
        return q[0], qd[0], qdd[0]

    def sample_many(self, ts):
        s = np.asarray(ts, float)[:, None] - self.t0
        after = s >= 0
        if self.T == 0:
            return np.where(after, self.q1, self.q0), np.zeros((s.shape[0], self.q0.size)), np.zeros((s.shape[0], self.q0.size))
        e = np.where(after, np.exp(-np.maximum(s, 0.0) / self.T), 1.0)
        dq = self.q1 - self.q0
        return self.q0 + dq * (1 - e), np.where(after, dq * e / self.T, 0.0), np.where(after, -dq * e / self.T**2, 0.0)

    @property
    def duration(self) -> float:
        """Within e⁻⁵ (0.7 %) of q1 after five time constants."""
        return self.t0 + 5 * self.T


@dataclass(frozen=True)
class Ramp(Reference):
    """q0 + rate·(t − t0) for t ≥ t0 (the course's θ*(t) = θ̇_1 t Γ(t))."""

    q0: np.ndarray
    rate: np.ndarray
    t0: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "q0", _arr(self.q0))
        object.__setattr__(self, "rate", _arr(self.rate) + 0 * _arr(self.q0))

    def sample(self, t: float):
        if t < self.t0:
            z = np.zeros_like(self.q0)
            return self.q0.copy(), z, z.copy()
        return self.q0 + self.rate * (t - self.t0), self.rate.copy(), np.zeros_like(self.q0)

    def sample_many(self, ts):
        dt = np.maximum(np.asarray(ts, float) - self.t0, 0.0)[:, None]
        moving = (dt > 0) | (np.asarray(ts, float)[:, None] == self.t0)
        return self.q0 + self.rate * dt, np.where(moving, self.rate, 0.0), np.zeros((dt.shape[0], self.q0.size))

    @property
    def duration(self) -> float:
        return math.inf


@dataclass(frozen=True)
class Sine(Reference):
    """q0 + A sin(ω (t − t0)) for t ≥ t0, ω = 2π·frequency, with the exact derivatives
    A ω cos(ω (t − t0)) and −A ω² sin(ω (t − t0)). Per joint: amplitude and frequency are
    scalars or arrays of shape (n,). It starts at q0 with the velocity A ω (a joint at rest
    must catch up), and it never comes to rest."""

    q0: np.ndarray
    amplitude: np.ndarray
    frequency: np.ndarray
    t0: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "q0", _arr(self.q0))
        object.__setattr__(self, "amplitude", _arr(self.amplitude) + 0 * self.q0)
        object.__setattr__(self, "frequency", _arr(self.frequency) + 0 * self.q0)
        if not np.all(self.frequency > 0):
            raise ValueError(f"sine frequency must be > 0 Hz, got {self.frequency!r}")

    def sample(self, t: float):
        q, v, a = self.sample_many(np.array([t]))
        return q[0], v[0], a[0]

    def sample_many(self, ts):
        ts = np.asarray(ts, float)[:, None]
        w = 2 * np.pi * self.frequency
        phase = w * np.maximum(ts - self.t0, 0.0)
        on = ts >= self.t0
        A = self.amplitude
        return (self.q0 + A * np.sin(phase), np.where(on, A * w * np.cos(phase), 0.0),
                -A * w**2 * np.sin(phase))

    @property
    def duration(self) -> float:
        return math.inf


class SumOfSines(Reference):
    """q0 + Σ_i A_i sin(2π f_i t) per joint, with the exact derivatives: a motion rich in
    frequencies (persistently exciting, for the adaptive laws). terms: (amplitude, frequency)
    pairs, each a scalar or one value per joint."""

    def __init__(self, q0, terms) -> None:
        self.q0 = _arr(q0)
        self.parts = [Sine(self.q0, amplitude=A, frequency=f) for A, f in terms]

    def sample_many(self, ts):
        rows = [p.sample_many(ts) for p in self.parts]
        return (sum(r[0] - self.q0 for r in rows) + self.q0, sum(r[1] for r in rows), sum(r[2] for r in rows))

    def sample(self, t: float):
        q, v, a = self.sample_many(np.array([t]))
        return q[0], v[0], a[0]

    @property
    def duration(self) -> float:
        return math.inf


@dataclass(frozen=True)
class Quintic(Reference):
    """Rest-to-rest quintic from q0 to q1 in T seconds: s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, τ = (t − t0)/T."""

    q0: np.ndarray
    q1: np.ndarray
    T: float
    t0: float = 0.0

    def __post_init__(self) -> None:
        if not self.T > 0:
            raise ValueError(f"quintic duration T must be > 0, got {self.T!r}")
        object.__setattr__(self, "q0", _arr(self.q0))
        object.__setattr__(self, "q1", _arr(self.q1) + 0 * _arr(self.q0))

    def sample(self, t: float):
        q, v, a = self.sample_many(np.array([t]))
        return q[0], v[0], a[0]

    def sample_many(self, ts):
        tau = np.clip((np.asarray(ts, float) - self.t0) / self.T, 0.0, 1.0)[:, None]
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        ds = 30 * tau**2 * (1 - tau) ** 2 / self.T
        dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / self.T**2
        dq = self.q1 - self.q0
        return self.q0 + s * dq, ds * dq, dds * dq

    @property
    def duration(self) -> float:
        return self.t0 + self.T


@dataclass(frozen=True)
class Trapezoid(Reference):
    """Trapezoidal velocity profile from q0 to q1 with peak speed v_max and acceleration a_max
    (per joint, the slowest joint sets a common duration so all joints arrive together).
    Falls back to a triangular profile when the distance is too short to reach v_max."""

    q0: np.ndarray
    q1: np.ndarray
    v_max: float
    a_max: float
    t0: float = 0.0
    _ta: float = field(init=False, repr=False)
    _T: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not (self.v_max > 0 and self.a_max > 0):
            raise ValueError("trapezoid v_max and a_max must be > 0")
        object.__setattr__(self, "q0", _arr(self.q0))
        object.__setattr__(self, "q1", _arr(self.q1) + 0 * _arr(self.q0))
        D = float(np.max(np.abs(self.q1 - self.q0)))  # the joint that travels furthest
        if D * self.a_max <= self.v_max**2:          # triangular: never reaches v_max
            ta = math.sqrt(D / self.a_max)
            T = 2 * ta
        else:
            ta = self.v_max / self.a_max
            T = D / self.v_max + ta
        object.__setattr__(self, "_ta", ta)
        object.__setattr__(self, "_T", T)

    def sample(self, t: float):
        dq = self.q1 - self.q0
        ta, T = self._ta, self._T
        tt = t - self.t0
        if T == 0 or tt <= 0:
            z = np.zeros_like(self.q0)
            return self.q0.copy(), z, z.copy()
        # normalised profile s(t) in [0, 1]: acceleration phase, cruise, deceleration
        a = 1.0 / (ta * (T - ta))  # normalised acceleration
        if tt < ta:
            s, ds, dds = 0.5 * a * tt**2, a * tt, a
        elif tt < T - ta:
            s, ds, dds = a * ta * (tt - ta / 2), a * ta, 0.0
        elif tt < T:
            rem = T - tt
            s, ds, dds = 1 - 0.5 * a * rem**2, a * rem, -a
        else:
            s, ds, dds = 1.0, 0.0, 0.0
        return self.q0 + s * dq, ds * dq, dds * dq

    @property
    def duration(self) -> float:
        return self.t0 + self._T


def make_reference(kind: str, q0, q1=None, **params) -> Reference:
    """Build a reference by name: step, ramp (rate=…), sine (amplitude=…, frequency=…),
    quintic (T=…), trapezoid (v_max=…, a_max=…)."""
    kinds = {"step": Step, "ramp": Ramp, "sine": Sine, "quintic": Quintic, "trapezoid": Trapezoid}
    if kind not in kinds:
        raise ValueError(f"unknown reference kind {kind!r}; allowed: {', '.join(kinds)}")
    if kind in ("ramp", "sine"):
        return kinds[kind](q0, **params)
    return kinds[kind](q0, q1, **params)

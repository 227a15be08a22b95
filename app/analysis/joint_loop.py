"""The model of ONE joint's loop and its algebra (course I.2.2–I.2.3), in the course's coordinates.

Motor side throughout: θ = θ_m [rad], the input u = armature voltage v [V], the link-side
disturbance d [N·m] entering the motor as r·d (Θ(s) = P(s) V(s) + P_d(s) d(s)). Gains: K_p
[V/rad], K_d [V·s/rad], K_i [V/(rad·s)]. Controller structures:

    "pd"        V = C(s)(Θ* − Θ),                  C = K_p + K_d s        (zero at −1/T_d)
    "tacho"     V = K_p (Θ* − Θ) − K_d s Θ          (velocity feedback, the notes' law)
    "pid"       V = (K_p + K_i/s)(Θ* − Θ) − K_d s Θ (the course's PID law)
    "pid_error" V = C(s)(Θ* − Θ),                  C = K_p + K_i/s + K_d s
For "pd"/"pid_error", tau > 0 filters the derivative term, K_d s/(1 + τ s), exactly as the
controllers of app/control do (PD, PID with derivative="error"). The notes' phase lead
k(1 + T_d s)/(1 + τ s) is the same controller with K_p = k, K_d = k (T_d − τ). In every case V = C_r(s) Θ* − C_y(s) Θ; the loop is broken at the
plant input, L = C_y P, and 1 + L = 0 is the characteristic equation.

Everything is computed on exact polynomial coefficients (highest power first). The full model
is divided by R so that its characteristic polynomial tends to the notes' reduced one as L → 0.
Results are frozen dataclasses of floats / numpy arrays; "undefined" is None (or math.inf
for margins and times), never NaN.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import control as ct
import numpy as np

from app.analysis import poly
from app.analysis.routh import RouthResult, routh_array
from app.physics.motor import Actuator

STRUCTURES = ("pd", "tacho", "pid", "pid_error")
MODELS = ("reduced", "full")
GAINS = ("Kp", "Kd", "Ki")
REDUCTION_LIMIT = 0.1  # the "<<" of the notes' L/R << J/B_m, and of the pole separation


@dataclass(frozen=True)
class JointLoop:
    """One joint's loop. J_eff: design inertia, motor side, J_m + r² d_kk [kg·m²]."""

    actuator: Actuator
    J_eff: float
    Kp: float
    Kd: float = 0.0
    Ki: float = 0.0
    structure: str = "tacho"
    tau: float = 0.0
    model: str = "reduced"

    def __post_init__(self) -> None:
        if self.structure not in STRUCTURES:
            raise ValueError(f"structure must be one of {STRUCTURES}, got {self.structure!r}")
        if self.model not in MODELS:
            raise ValueError(f"model must be one of {MODELS}, got {self.model!r}")
        if not (math.isfinite(self.J_eff) and self.J_eff > 0):
            raise ValueError(f"J_eff must be finite and > 0, got {self.J_eff!r}")
        for name in GAINS:
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")
        if self.Ki != 0 and self.structure not in ("pid", "pid_error"):
            raise ValueError(f"Ki needs structure 'pid' or 'pid_error', not {self.structure!r}")
        if not (math.isfinite(self.tau) and self.tau >= 0):
            raise ValueError(f"tau must be finite and >= 0, got {self.tau!r}")
        if self.tau > 0 and self.structure not in ("pd", "pid_error"):
            raise ValueError(f"tau filters an error controller ('pd', 'pid_error'), not {self.structure!r}")

    @property
    def integrating(self) -> bool:
        """True when the loop has an integrator (K_i ≠ 0); with K_i = 0 a PID is a PD/tacho."""
        return self.Ki != 0


# --- polynomials -----------------------------------------------------------------------------
def _trim(p: np.ndarray) -> np.ndarray:
    p = poly.trim(p, "f")
    return p if p.size else np.zeros(1)


def _add(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return _trim(poly.add(a, b))


def _mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return _trim(poly.mul(a, b))


def _frozen(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    """Read-only arrays: what the caches below hand out is shared by every caller."""
    for x in arrays:
        x.setflags(write=False)
    return arrays


# The algebra below is a pure function of a frozen JointLoop: cached, so that the page's many
# views of one loop (poles, Routh, ζ, Bode, prediction, loci) build each polynomial once.
_CACHE = 1024


def _plant_polys(loop: JointLoop) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(n, dn, nd): P = n/dn (Θ/V) and P_d = nd/dn (Θ/d), from the Actuator's own models."""
    return _plant_polys_of(loop.actuator, loop.J_eff, loop.model)


@functools.lru_cache(maxsize=_CACHE)
def _plant_polys_of(a: Actuator, J: float, model: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if model == "reduced":
        P, Pd, scale = a.tf_theta_v_reduced(J), a.tf_theta_load_reduced(J), 1.0
    else:
        P, Pd, scale = a.tf_theta_v(J), a.tf_theta_load(J), a.R
    return _frozen(P.num[0][0] / scale, P.den[0][0] / scale, Pd.num[0][0] / scale)


def _controller_gains(Kp: float, Kd: float, Ki: float, structure: str, tau: float,
                      integrator: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(c_y, c_r, c_d): C_y = c_y/c_d acts on Θ, C_r = c_r/c_d on Θ*; linear in (Kp, Kd, Ki).

    C_y = K_p + K_i/s + K_d s/(1 + τ s) over the common denominator c_d = s^[integrator] (1 + τ s).
    """
    filt = np.array([tau, 1.0])
    pi = np.array([Kp, Ki]) if integrator else np.array([Kp])
    d = np.array([Kd, 0.0, 0.0]) if integrator else np.array([Kd, 0.0])
    c_y = poly.add(poly.mul(pi, filt), d)
    c_d = poly.mul(np.array([1.0, 0.0]) if integrator else np.array([1.0]), filt)
    if structure in ("tacho", "pid"):  # derivative on the measurement only (tau is 0 there)
        c_r = poly.mul(pi, filt)
    else:
        c_r = c_y
    return c_y, c_r, c_d


def _controller(loop: JointLoop, integrator: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return _controller_gains(loop.Kp, loop.Kd, loop.Ki, loop.structure, loop.tau, integrator)


@functools.lru_cache(maxsize=_CACHE)
def characteristic_affine(loop: JointLoop, gain: str) -> tuple[np.ndarray, np.ndarray]:
    """(a0, a1) with characteristic polynomial a0(s) + K a1(s), K = the loop's value of `gain`.

    1 + K a1/a0 = 0 is then a root locus against K of G = a1/a0.
    """
    if gain not in GAINS:
        raise ValueError(f"gain must be one of {GAINS}, got {gain!r}")
    if gain == "Ki" and loop.structure not in ("pid", "pid_error"):
        raise ValueError("Ki varies only in a 'pid' or 'pid_error' loop")
    integrator = loop.integrating or gain == "Ki"
    n, dn, _ = _plant_polys(loop)
    gains = {"Kp": loop.Kp, "Kd": loop.Kd, "Ki": loop.Ki}
    rest_gains = {**gains, gain: 0.0}
    unit_gains = {k: (1.0 if k == gain else 0.0) for k in gains}
    rest, _, c_d = _controller_gains(**rest_gains, structure=loop.structure, tau=loop.tau, integrator=integrator)
    unit, _, _ = _controller_gains(**unit_gains, structure=loop.structure, tau=loop.tau, integrator=integrator)
    return _frozen(_add(poly.mul(c_d, dn), poly.mul(rest, n)), _mul(unit, n))


# --- transfer functions ----------------------------------------------------------------------
def plant(loop: JointLoop) -> ct.TransferFunction:
    """Θ/V with J = J_eff: (K_m/R)/(s(J_eff s + B_eff)), or the full third-order model."""
    n, dn, _ = _plant_polys(loop)
    return ct.tf(n, dn)


def plant_disturbance(loop: JointLoop) -> ct.TransferFunction:
    """Θ/d: −r/(s(J_eff s + B_eff)), or −r(R + L s)/(s(K_b K_m + (R + L s)(B_m + J_eff s)))."""
    _, dn, nd = _plant_polys(loop)
    return ct.tf(nd, dn)


@functools.lru_cache(maxsize=_CACHE)
def characteristic_polynomial(loop: JointLoop) -> np.ndarray:
    """Closed-loop characteristic polynomial, highest power first.

    Reduced PD/tacho: J_eff s² + (B_eff + K_d K_m/R) s + K_p K_m/R.
    """
    n, dn, _ = _plant_polys(loop)
    c_y, _, c_d = _controller(loop, loop.integrating)
    return _frozen(_add(poly.mul(c_d, dn), poly.mul(c_y, n)))[0]


@functools.lru_cache(maxsize=_CACHE)
def open_loop(loop: JointLoop) -> ct.TransferFunction:
    """L(s) = C_y(s) P(s), C_y = K_p + K_d s (+ K_i/s) (/(1 + τ s)).

    PD and tacho share this L, hence the same characteristic equation 1 + L = 0 and the same
    poles; they differ only in the zeros of Θ/Θ* (F_PD = F_TACHO (1 + T_d s)).
    """
    n, dn, _ = _plant_polys(loop)
    c_y, _, c_d = _controller(loop, loop.integrating)
    return ct.tf(_mul(c_y, n), _mul(c_d, dn))


@functools.lru_cache(maxsize=_CACHE)
def closed_loop_reference(loop: JointLoop) -> ct.TransferFunction:
    """Θ/Θ* = C_r P/(1 + C_y P); reduced tacho: (K_p K_m/R)/characteristic_polynomial."""
    n, _, _ = _plant_polys(loop)
    _, c_r, _ = _controller(loop, loop.integrating)
    return ct.tf(_mul(c_r, n), characteristic_polynomial(loop))


@functools.lru_cache(maxsize=_CACHE)
def closed_loop_disturbance(loop: JointLoop) -> ct.TransferFunction:
    """Θ/d = P_d/(1 + C_y P); reduced PD/tacho: −r/characteristic_polynomial."""
    _, _, nd = _plant_polys(loop)
    _, _, c_d = _controller(loop, loop.integrating)
    return ct.tf(_mul(nd, c_d), characteristic_polynomial(loop))


# --- poles, damping, stability ---------------------------------------------------------------
@functools.lru_cache(maxsize=_CACHE)
def closed_loop_poles(loop: JointLoop) -> np.ndarray:
    """Roots of the characteristic polynomial [rad/s], sorted by real part, then imaginary."""
    return _frozen(np.sort_complex(np.roots(characteristic_polynomial(loop)).astype(complex)))[0]


def damping(loop: JointLoop) -> list[tuple[complex, float, float]]:
    """(pole, ζ = −Re p/|p|, ω_n = |p|) per pole; a pole at the origin gets ζ = 0, ω_n = 0."""
    out = []
    for p in closed_loop_poles(loop):
        wn = abs(p)
        out.append((complex(p), float(-p.real / wn) if wn > 0 else 0.0, float(wn)))
    return out


def _zeta_wn_of_quadratic(a2: float, a1: float, a0: float) -> tuple[float, float] | None:
    if a0 / a2 <= 0:
        return None
    wn = math.sqrt(a0 / a2)
    return float(a1 / (2.0 * a2 * wn)), float(wn)


def zeta_wn(loop: JointLoop) -> tuple[float, float] | None:
    """(ζ, ω_n) of the dominant second-order factor; None where undefined.

    Degree 2: exactly those of the polynomial, ω_n² = a0/a2, 2ζω_n = a1/a2 (ζ > 1 when
    overdamped; None if a0/a2 ≤ 0). Higher degree: the rightmost pole decides — its complex
    pair, or, if the two rightmost poles are real, the quadratic (s − p1)(s − p2) they form (so
    an overdamped full model gives nearly the reduced ζ > 1). A real rightmost pole followed by a
    complex pair is first-order dominant: no ζ describes that response, None (dominant_pole
    tells which pole it is).
    """
    a = characteristic_polynomial(loop)
    if a.size == 3:
        return _zeta_wn_of_quadratic(*a)
    poles = sorted(closed_loop_poles(loop), key=lambda p: (-p.real, -abs(p.imag)))
    p1, p2 = poles[0], poles[1]
    if p1.imag != 0 or p2.imag == 0:
        return _zeta_wn_of_quadratic(1.0, float(-(p1 + p2).real), float((p1 * p2).real))
    return None


def dominant_pole(loop: JointLoop) -> complex:
    """The rightmost closed-loop pole (the upper one of a complex pair)."""
    return complex(max(closed_loop_poles(loop), key=lambda p: (p.real, p.imag)))


@functools.lru_cache(maxsize=_CACHE)
def routh(loop: JointLoop) -> RouthResult:
    """Routh test of the characteristic polynomial (reduced PD: all coefficients > 0)."""
    return routh_array(characteristic_polynomial(loop))


def is_stable(loop: JointLoop) -> bool:
    return routh(loop).stable


def _jw_parts(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """c(jω) = R(ω²) + jω I(ω²): the polynomials R and I in x = ω², highest power first."""
    asc = c[::-1]
    re = [asc[k] * (-1) ** (k // 2) for k in range(0, asc.size, 2)]
    im = [asc[k] * (-1) ** ((k - 1) // 2) for k in range(1, asc.size, 2)]
    return np.array(re[::-1] or [0.0]), np.array(im[::-1] or [0.0])


def axis_crossings(loop: JointLoop, gain: str = "Kp") -> list[tuple[float, float]]:
    """Every real value K of `gain` (others as in the loop) for which a closed-loop pole sits
    on the jω axis, as (K, ω ≥ 0), sorted by K. Exact: a0(jω) + K a1(jω) = 0 splits into
    Im(a0 · conj a1) = 0, a polynomial in ω² solved for its real non-negative roots.
    """
    a0, a1 = characteristic_affine(loop, gain)
    out = []
    if np.polyval(a1, 0.0) != 0:
        out.append((float(-np.polyval(a0, 0.0) / np.polyval(a1, 0.0)) + 0.0, 0.0))  # no −0.0
    r0, i0 = _jw_parts(a0)
    r1, i1 = _jw_parts(a1)
    h = poly.sub(poly.mul(i0, r1), poly.mul(r0, i1))
    h = poly.trim(h, "fb")  # roots x = 0 are the ω = 0 case above
    for x in (np.roots(h) if h.size > 1 else []):
        if x.real <= 0 or abs(x.imag) > 1e-9 * abs(x):
            continue
        w = math.sqrt(x.real)
        num, den = np.polyval(a0, 1j * w), np.polyval(a1, 1j * w)
        if den == 0:
            continue
        k = -num / den
        if abs(k.imag) <= 1e-7 * abs(k):
            out.append((float(k.real), w))
    return sorted(out)


def critical_gain(loop: JointLoop, gain: str = "Kp") -> float | None:
    """The smallest K > 0 of `gain` (others as in the loop) where a closed-loop pole crosses
    the jω axis — the stability limit (an upper bound for K_i in a PID or K_p in the full PD
    model, a lower bound for K_p in a reduced PID) — or None if there is none."""
    positive = [k for k, _ in axis_crossings(loop, gain) if k > 0]
    return min(positive) if positive else None


def stable_intervals(loop: JointLoop, gain: str = "Kp") -> tuple[tuple[float, float], ...]:
    """The ranges (lo, hi) of `gain` > 0, the other gains as in the loop, over which the closed
    loop is stable; hi may be math.inf. The jω crossings split the positive axis; each piece is
    tested (Routh) at one gain inside it, and touching stable pieces are joined. Reduced PD: one
    range (0, ∞); the full model (with L): (0, K_crit); a reduced PID: (K_p,min, ∞)."""
    cuts = sorted({k for k, _ in axis_crossings(loop, gain) if k > 0})
    edges = [0.0, *cuts, math.inf]
    out: list[list[float]] = []
    for lo, hi in zip(edges, edges[1:]):
        inside = 0.5 * (lo + hi) if math.isfinite(hi) else (2.0 * lo if lo > 0 else 1.0)
        if is_stable(dataclasses.replace(loop, **{gain: inside})):
            if out and out[-1][1] == lo:
                out[-1][1] = hi
            else:
                out.append([lo, hi])
    return tuple((float(lo), float(hi)) for lo, hi in out)


# --- tuning (reduced model) ------------------------------------------------------------------
@dataclass(frozen=True)
class CriticalDamping:
    """value: the gain giving ζ = 1; clamped: True if K_d had to be clamped at 0 because
    B_eff alone already overdamps the loop (then ζ > 1 at K_d = 0)."""

    value: float
    clamped: bool


def kd_for_critical_damping(actuator: Actuator, J_eff: float, Kp: float) -> CriticalDamping:
    """K_d with ζ = 1 on the reduced model: K_d = (2 sqrt(K_p K_m/R · J_eff) − B_eff) R/K_m."""
    if Kp <= 0:
        raise ValueError(f"ζ = 1 needs Kp > 0, got {Kp!r}")
    k = actuator.Km / actuator.R
    kd = (2.0 * math.sqrt(Kp * k * J_eff) - actuator.B_eff) / k
    return CriticalDamping(0.0, True) if kd < 0 else CriticalDamping(kd, False)


def kp_for_critical_damping(actuator: Actuator, J_eff: float, Kd: float) -> CriticalDamping:
    """K_p with ζ = 1 on the reduced model: K_p = (B_eff + K_d K_m/R)² / (4 J_eff K_m/R)."""
    k = actuator.Km / actuator.R
    a1 = actuator.B_eff + Kd * k
    if a1 <= 0:
        raise ValueError(f"B_eff + Kd Km/R must be > 0 for a stable ζ = 1, got {a1!r}")
    return CriticalDamping(a1**2 / (4.0 * J_eff * k), False)


def zero_of_pd(loop: JointLoop) -> float | None:
    """−1/T_d = −K_p/K_d, the zero of D_PD = K_p(1 + T_d s) (a zero of F_PD, not of F_TACHO);
    None when K_d = 0 (zero at infinity)."""
    return -loop.Kp / loop.Kd if loop.Kd != 0 else None


# --- accuracy --------------------------------------------------------------------------------
def eps_pos(loop: JointLoop, d0: float) -> float | None:
    """Steady position error ε = θ* − θ for a constant θ* and d = d0 Γ(t) [rad, motor side].

    ε_pos = r d0/(K_p K_m/R) for PD/tacho (full model too), 0 with an integrator;
    None if the loop is not asymptotically stable (no steady state).
    """
    if not is_stable(loop):
        return None
    if loop.integrating:
        return 0.0
    return loop.actuator.r * d0 / (loop.Kp * loop.actuator.Km / loop.actuator.R)


def eps_vel(loop: JointLoop, d0: float, rate: float) -> float | None:
    """Steady error for θ* = rate·t Γ(t) and d = d0 Γ(t) [rad, motor side].

    Tacho (and "pid" with K_i = 0): ε_vel = ((K_d K_m/R + B_eff)·rate + r d0)/(K_p K_m/R), the
    notes' formula — velocity feedback −K_d θ̇ brakes the ramp. With the derivative on the error
    ("pd", "pid_error" with K_i = 0) the reference ramp feeds K_d·rate forward, which cancels
    that term: 1 − F = (1 + τs) s (J s + B_eff)/char, so ε_vel = (B_eff·rate + r d0)/(K_p K_m/R).
    0 with an integrator (type 2 for the ramp, type 1 for d); None if not stable.
    """
    if not is_stable(loop):
        return None
    if loop.integrating:
        return 0.0
    a = loop.actuator
    k = a.Km / a.R
    brake = a.B_eff + (loop.Kd * k if loop.structure in ("tacho", "pid") else 0.0)
    return (brake * rate + a.r * d0) / (loop.Kp * k)


# --- validity of the reduced model -----------------------------------------------------------
@dataclass(frozen=True)
class ReductionCheck:
    """ratio: the notes' (L/R)/(J_eff/B_m) (Actuator.reduction_ratio).
    pole_ratio: |mechanical pole|/|electrical pole| of the open-loop motor
        (L J s² + (L B_m + R J) s + R B_m + K_b K_m, J = J_eff); 1.0 when they are complex.
    holds: both < REDUCTION_LIMIT = 0.1. The pole test is needed besides the notes' ratio:
        with small B_m but strong back-emf, J/B_eff (not J/B_m) is the mechanical time constant.
    electrical_pole, mechanical_pole [rad/s]: the fast and the slow root (complex if L is large).
    """

    ratio: float
    pole_ratio: float
    holds: bool
    electrical_pole: complex
    mechanical_pole: complex


def reduction_check(actuator: Actuator, J_eff: float) -> ReductionCheck:
    a = actuator
    qa, qb, qc = a.L * J_eff, a.L * a.Bm + a.R * J_eff, a.R * a.Bm + a.Kb * a.Km
    disc = qb * qb - 4.0 * qa * qc
    if disc >= 0:  # cancellation-free quadratic formula: the roots differ by orders of magnitude
        q = -0.5 * (qb + math.sqrt(disc))
        fast, slow = complex(q / qa), complex(qc / q)
        pole_ratio = abs(slow) / abs(fast)
    else:
        fast = slow = complex(-qb / (2 * qa), math.sqrt(-disc) / (2 * qa))
        pole_ratio = 1.0
    ratio = a.reduction_ratio(J_eff)
    return ReductionCheck(ratio, pole_ratio, ratio < REDUCTION_LIMIT and pole_ratio < REDUCTION_LIMIT,
                          fast, slow)


def clear_caches() -> None:
    """Forget every cached result of the loop algebra (benchmarks start cold with it)."""
    for f in (_plant_polys_of, characteristic_affine, characteristic_polynomial, open_loop, closed_loop_reference,
              closed_loop_disturbance, closed_loop_poles, routh):
        f.cache_clear()

"""Responses of one joint's loop, as data for figures: step, Bode, root locus; and the JSON
prediction. Same coordinates as app.analysis.joint_loop (motor side, θ = θ_m [rad], u = v [V]).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np

from app.analysis import poly
from app.analysis.joint_loop import (
    JointLoop,
    characteristic_affine,
    axis_crossings,
    closed_loop_poles,
    closed_loop_reference,
    eps_pos,
    open_loop,
    routh,
    zeta_wn,
)

_MIN_POINTS, _MAX_POINTS = 2000, 20000


def _finite_or_inf(x: float) -> float:
    return float(x) if math.isfinite(x) else math.inf


# --- step response ---------------------------------------------------------------------------
@dataclass(frozen=True)
class StepMetrics:
    """θ(t) for θ* = step·Γ(t) [rad, motor side], d = 0, measured with ct.step_info.

    Metrics are None when the loop is not asymptotically stable (stable=False); t, y then hold
    the diverging (or oscillating) response over a short horizon, always finite.
    settling_time (2 % band) / rise_time (10→90 %) are math.inf if not reached within t.
    """

    final_value: float | None
    overshoot_pct: float | None
    settling_time: float | None
    rise_time: float | None
    peak: float | None
    peak_time: float | None
    stable: bool
    t: np.ndarray
    y: np.ndarray


def _time_vector(poles: np.ndarray, stable: bool) -> np.ndarray:
    """0 … t_end with t_end = 8/|Re p| of the slowest pole (stable: the slowest mode has
    decayed to e^-8), or 6/Re p of the fastest-growing one. The step is a tenth of the fastest
    non-stiff time constant (|p| < 1000 × the slowest), within 2000 … 20000 points; a stiff
    pole (the electrical one) is left unresolved: a linear step response is exact at the samples."""
    mags = np.abs(poles)
    nonzero = mags[mags > 1e-9 * mags.max()]  # a rounded root at the origin counts as 0
    w_lo = nonzero.min() if nonzero.size else 1.0
    w_hi = nonzero[nonzero < 1e3 * w_lo].max() if nonzero.size else 1.0
    growth = float(np.max(poles.real))
    if stable:
        t_end = 8.0 / float(np.min(-poles.real))
    elif growth > 1e-9 * w_hi:
        t_end = 6.0 / growth
    else:  # marginal: some periods of the slowest mode
        t_end = 40.0 / w_lo
    t_end = min(t_end, 2000.0 / w_lo)
    dt = float(np.clip(0.1 / w_hi, t_end / _MAX_POINTS, t_end / _MIN_POINTS))
    return np.linspace(0.0, t_end, int(round(t_end / dt)) + 1)


def step_metrics(loop: JointLoop, step: float = 1.0, T: np.ndarray | None = None) -> StepMetrics:
    if step == 0 or not math.isfinite(step):
        raise ValueError(f"step amplitude must be finite and non-zero, got {step!r}")
    stable = routh(loop).stable
    t = _time_vector(closed_loop_poles(loop), stable) if T is None else np.asarray(T, dtype=float)
    F = closed_loop_reference(loop)
    y = step * np.asarray(ct.step_response(F, T=t).outputs, dtype=float)
    finite = np.isfinite(y)
    if not finite.all():  # an overflow in a diverging response: keep the finite prefix
        keep = int(np.argmin(finite))
        t, y = t[:keep], y[:keep]
    if not stable:
        return StepMetrics(None, None, None, None, None, None, False, t, y)
    final = step * float(np.real(ct.dcgain(F)))
    info = ct.step_info(y, timepts=t, final_output=final)
    return StepMetrics(
        final_value=final,
        overshoot_pct=float(info["Overshoot"]),
        settling_time=_finite_or_inf(info["SettlingTime"]),
        rise_time=_finite_or_inf(info["RiseTime"]),
        peak=float(info["Peak"]),
        peak_time=float(info["PeakTime"]),
        stable=True,
        t=t,
        y=y,
    )


# --- Bode ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BodeData:
    """Open loop L(jω) broken at the plant input (joint_loop.open_loop).

    omega [rad/s]; mag = |L|; mag_db; phase_deg unwrapped, placed so that it starts near −90°
    per open-loop integrator. gm: gain margin as a ratio, pm [deg]; wcg: phase-crossover
    frequency (where gm is read), wcp: gain-crossover frequency (where pm is read) — the names
    of ct.margin. math.inf where there is no crossing (never NaN).
    """

    omega: np.ndarray
    mag: np.ndarray
    mag_db: np.ndarray
    phase_deg: np.ndarray
    gm: float
    pm: float
    wcg: float
    wcp: float


def _count_origin_roots(p: np.ndarray) -> int:
    p = poly.trim(p, "f")
    return p.size - poly.trim(p, "b").size


def bode_data(loop: JointLoop, omega: np.ndarray | None = None) -> BodeData:
    """omega=None: 600 log-spaced points two decades beyond the open loop's corner
    frequencies. Raises ValueError for a zero controller (nothing to draw)."""
    L = open_loop(loop)
    num, den = L.num[0][0], L.den[0][0]
    if not np.any(num):
        raise ValueError("the controller is zero (Kp = Kd = Ki = 0): there is no loop to draw")
    if omega is None:
        corners = np.abs(np.concatenate([np.roots(num), np.roots(den)]))
        corners = corners[corners > 0]
        lo, hi = (corners.min() / 100, corners.max() * 100) if corners.size else (1e-2, 1e2)
        omega = np.geomspace(lo, hi, 600)
    fr = ct.frequency_response(L, np.asarray(omega, dtype=float))
    mag = np.asarray(fr.magnitude, dtype=float)
    phase = np.unwrap(np.asarray(fr.phase, dtype=float))
    start = -0.5 * math.pi * (_count_origin_roots(den) - _count_origin_roots(num))
    phase -= 2 * math.pi * round((phase[0] - start) / (2 * math.pi))
    # margins on L with common roots at the origin cancelled (K_p = 0 gives L = K_d s P):
    # the same L(jω) for ω > 0, without the 0/0 that stability_margins would meet at ω = 0
    common = min(_count_origin_roots(num), _count_origin_roots(den))
    reduced = ct.tf(num[: num.size - common], den[: den.size - common]) if common else L
    gm, pm, _, wpc, wgc, _ = ct.stability_margins(reduced)
    return BodeData(
        omega=np.asarray(fr.omega, dtype=float),
        mag=mag,
        mag_db=20.0 * np.log10(mag),
        phase_deg=np.degrees(phase),
        gm=_finite_or_inf(gm),
        pm=_finite_or_inf(pm),
        wcg=_finite_or_inf(wpc),
        wcp=_finite_or_inf(wgc),
    )


# --- root locus ------------------------------------------------------------------------------
@dataclass(frozen=True)
class RootLocus:
    """Closed-loop poles against one gain K, the other gains as in the loop: the roots of
    a0(s) + K a1(s), i.e. the root locus of K·G(s) with G = a1/a0 (locus_roots: the same roots
    as ct.root_locus_map, all gains in one batched eigenvalue call, branches matched optimally).
    For the notes' "effect of K_p for K_d = 0", pass a loop with Kd = 0.

    gain: "Kp", "Kd" or "Ki". gains: (n,) ≥ 0, sorted; they include 0, the loop's value (if
    ≥ 0) and the crossing and breakaway gains. loci: (n, n_poles) complex, branch-continuous.
    crossings: (K > 0, ω ≥ 0) where a branch meets the jω axis (exact, axis_crossings).
    breakaways: (K > 0, s) real points where branches meet or leave the real axis (exact:
    the real roots of a0' a1 − a0 a1' = 0, K = −a0/a1 there).
    start: roots of a0 (K = 0); ends: roots of a1 (finite ends of the branches).
    centroid, angles_deg: the asymptotes of the branches going to infinity (None if none).
    current: closed-loop poles at the loop's value (equal to closed_loop_poles(loop)).
    """

    gain: str
    gains: np.ndarray
    loci: np.ndarray
    crossings: list[tuple[float, float]]
    breakaways: list[tuple[float, float]]
    start: np.ndarray
    ends: np.ndarray
    centroid: float | None
    angles_deg: list[float]
    current: np.ndarray


def _breakaways(a0: np.ndarray, a1: np.ndarray) -> list[tuple[float, float]]:
    b = poly.trim(poly.sub(poly.mul(np.polyder(a0), a1), poly.mul(a0, np.polyder(a1))), "f")
    out = []
    for s in (np.roots(b) if b.size > 1 else []):
        if abs(s.imag) > 1e-9 * max(abs(s), 1e-300):
            continue
        den = np.polyval(a1, s.real)
        if den != 0:
            k = -np.polyval(a0, s.real) / den
            if k > 0:
                out.append((float(k), float(s.real)))
    return sorted(out)


def locus_roots(a0: np.ndarray, a1: np.ndarray, gains: np.ndarray) -> np.ndarray:
    """The roots of a0(s) + K a1(s) for every K of `gains` (deg a1 ≤ deg a0): (len(gains),
    deg a0) complex, each column one branch. All companion matrices go to one batched
    eigenvalue call; consecutive rows are matched by the assignment of least total distance
    (python-control's root_locus_map takes the nearest root greedily, one at a time). A row
    whose degree drops (a0 + K a1 loses its leading term) gets its missing roots at ∞, as there."""
    from scipy.optimize import linear_sum_assignment

    a0, a1 = poly.trim(a0, "f"), poly.trim(a1, "f")
    deg = a0.size - 1
    gains = np.asarray(gains, dtype=float)
    if deg < 1:
        return np.zeros((gains.size, 0), complex)
    if a1.size > a0.size:
        raise ValueError("the locus needs deg a1 ≤ deg a0 (a proper loop)")
    c = a0[None, :] + gains[:, None] * np.pad(a1, (a0.size - a1.size, 0))[None, :]
    lead = c[:, 0]
    ok = np.abs(lead) > 1e-12 * np.abs(c).max(axis=1)
    comp = np.zeros((gains.size, deg, deg))
    comp[:, 0, :] = -c[:, 1:] / np.where(ok, lead, 1.0)[:, None]
    comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
    roots = np.linalg.eigvals(comp).astype(complex)
    for i in np.flatnonzero(~ok):                  # the degree drops: finite roots, the rest at ∞
        r = np.roots(c[i])
        roots[i] = np.concatenate([r, np.full(deg - r.size, np.inf)])
    out = np.empty_like(roots)
    out[0] = roots[0][np.lexsort((roots[0].imag, roots[0].real))]
    for i in range(1, gains.size):
        prev, cur = out[i - 1], roots[i]
        d = np.abs(prev[:, None] - cur[None, :])
        d[~np.isfinite(d)] = 1e300
        _, cols = linear_sum_assignment(d)
        out[i] = cur[cols]
    return out


def _natural_gain(a0: np.ndarray, a1: np.ndarray) -> float:
    """A gain that moves the poles by their own size: |a0(jρ)|/|a1(jρ)|, ρ = the largest pole."""
    roots = np.abs(np.roots(a0)) if a0.size > 1 else np.zeros(0)
    rho = roots.max() if roots.size and roots.max() > 0 else 1.0
    den = abs(np.polyval(a1, 1j * rho))
    return float(abs(np.polyval(a0, 1j * rho)) / den) if den > 0 else 1.0


def root_locus(loop: JointLoop, gain: str = "Kp", gains: np.ndarray | None = None,
               points: int = 300) -> RootLocus:
    """gains=None: `points` log-spaced gains two decades either side of the special gains;
    given gains are used as they are, with 0 and the special gains added, negative ones dropped."""
    a0, a1 = characteristic_affine(loop, gain)
    value = getattr(loop, gain)
    crossings = [(k, w) for k, w in axis_crossings(loop, gain) if k > 0]
    breakaways = _breakaways(a0, a1)
    special = [k for k, _ in crossings] + [k for k, _ in breakaways] + ([value] if value > 0 else [])
    if gains is None:
        scale = special or [_natural_gain(a0, a1)]
        gains = np.geomspace(min(scale) / 100, max(scale) * 100, points)
    grid = np.unique(np.concatenate([[0.0], np.asarray(gains, dtype=float), special,
                                     [value] if value >= 0 else []]))
    grid = grid[grid >= 0]
    loci = locus_roots(a0, a1, grid)
    start, ends = np.roots(a0).astype(complex), np.roots(a1).astype(complex)
    excess = start.size - ends.size
    centroid = float((start.sum() - ends.sum()).real / excess) if excess > 0 else None
    angles = [180.0 * (2 * q + 1) / excess for q in range(excess)]
    # = closed_loop_poles(loop), except that a K_i locus keeps the integrator's pole when K_i = 0
    current = np.sort_complex(np.roots(poly.add(a0, value * a1)).astype(complex))
    return RootLocus(gain, grid, loci, crossings, breakaways, start, ends, centroid, angles, current)


def root_locus_kp(loop: JointLoop, gains: np.ndarray | None = None) -> RootLocus:
    return root_locus(loop, "Kp", gains)


def root_locus_kd(loop: JointLoop, gains: np.ndarray | None = None) -> RootLocus:
    return root_locus(loop, "Kd", gains)


# --- the CLI's JSON --------------------------------------------------------------------------
def prediction(loop: JointLoop, d0: float = 0.0, step: float = 1.0) -> dict:
    """Plain Python values only (floats, bools, None for undefined; math.inf possible for
    settling/rise times not reached). Poles as [re, im] pairs [rad/s]; eps_pos [rad, motor
    side] for d = d0 [N·m, link side]; step metrics for θ* = step [rad, motor side]."""
    r = routh(loop)
    zw = zeta_wn(loop)
    sm = step_metrics(loop, step)
    return {
        "poles": [[float(p.real), float(p.imag)] for p in closed_loop_poles(loop)],
        "zeta": zw[0] if zw else None,
        "wn": zw[1] if zw else None,
        "eps_pos": eps_pos(loop, d0),
        "stable": r.stable,
        "marginal": r.marginal,
        "final_value": sm.final_value,
        "overshoot_pct": sm.overshoot_pct,
        "settling_time": sm.settling_time,
        "rise_time": sm.rise_time,
    }

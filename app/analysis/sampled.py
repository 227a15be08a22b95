"""The joint's loop as the page simulates it: the motor model (reduced or full, with L) held by a
zero-order hold, the controller sampled every T with the very difference equations of app/control
(velocity feedback on the measured θ̇; on the error, the backward difference of PD and PID; the
integral by forward Euler, I_{k+1} = I_k + T K_i e_k). Its closed loop is a matrix x_{k+1} = A x_k,
stable when every eigenvalue lies inside the unit circle — the discrete counterpart of the Routh
test, which the sampling makes stricter: the hold delays the command by about T/2.

Motor side, as app.analysis.joint_loop: θ [rad], v [V]; the load d does not change stability.
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import scipy.linalg

from app.analysis.joint_loop import JointLoop, stable_intervals as continuous_intervals

GRID = 80           # gains of the scan for the stability limits (log-spaced), then bisection
REL_TOL = 1e-3      # of a limit, relative


def _plant(loop: JointLoop) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the motor with its load, x = [θ, θ̇] (reduced) or [θ, θ̇, i] (full), u = v."""
    a, J = loop.actuator, loop.J_eff
    if loop.model == "reduced":
        k = a.Km / a.R
        return np.array([[0.0, 1.0], [0.0, -a.B_eff / J]]), np.array([0.0, k / J])
    A = np.array([[0.0, 1.0, 0.0], [0.0, -a.Bm / J, a.Km / J], [0.0, -a.Kb / a.L, -a.R / a.L]])
    return A, np.array([0.0, 0.0, 1.0 / a.L])


@functools.lru_cache(maxsize=256)
def _held_plant(a, J: float, model: str, T: float) -> tuple[np.ndarray, np.ndarray]:
    loop = JointLoop(a, J, 0.0, model=model)
    A, B = _plant(loop)
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A * T, B * T
    E = scipy.linalg.expm(M)
    return E[:n, :n], E[:n, n]


def closed_loop_matrix(loop: JointLoop, T: float) -> np.ndarray:
    """The sampled closed loop with θ* = 0: z_{k+1} = A z_k, z = [x, controller states]. Controller
    states: the integral I (with K_i), the previous error and derivative term (error derivative)."""
    Ad, Bd = _held_plant(loop.actuator, loop.J_eff, loop.model, T)
    n = Ad.shape[0]
    integ = loop.Ki != 0
    diff = loop.structure in ("pd", "pid_error")
    names = ["I"] * integ + ["e_prev", "d_prev"] * diff
    m = n + len(names)
    # u_k = c · z_k, with e_k = −θ_k
    c = np.zeros(m)
    c[0] = -loop.Kp
    idx = {name: n + i for i, name in enumerate(names)}
    d_row = np.zeros(m)            # d_k = (τ d_prev + K_d (e_k − e_prev))/(τ + T)
    if diff:
        g = 1.0 / (loop.tau + T)
        d_row[0] = -loop.Kd * g
        d_row[idx["e_prev"]] = -loop.Kd * g
        d_row[idx["d_prev"]] = loop.tau * g
        c += d_row
    else:
        c[1] -= loop.Kd            # velocity feedback on the measured θ̇
    if integ:
        c[idx["I"]] = 1.0
    A = np.zeros((m, m))
    A[:n, :n] = Ad
    A[:n, :] += np.outer(Bd, c)
    if integ:
        A[idx["I"], idx["I"]] = 1.0
        A[idx["I"], 0] = -T * loop.Ki
    if diff:
        A[idx["e_prev"], 0] = -1.0
        A[idx["d_prev"], :] = d_row
    return A


def continuous_limits(loop: JointLoop, gain: str = "Kp") -> tuple[float, ...]:
    """The finite, positive ends of the continuous model's stable ranges of `gain`: where the scan
    of the sampled loop looks (its limits lie near them)."""
    return tuple(k for iv in continuous_intervals(loop, gain) for k in iv if 0 < k < math.inf)


def _grid(loop: JointLoop, gain: str, around: tuple[float, ...]) -> np.ndarray:
    scale = [k for k in around if 0 < k < math.inf] or [max(getattr(loop, gain), 1e-3)]
    return np.geomspace(min(scale) / 100, max(scale) * 100, GRID)


def searched_top(loop: JointLoop, gain: str = "Kp", around: tuple[float, ...] = ()) -> float:
    """The largest gain stable_intervals tries."""
    return float(_grid(loop, gain, around)[-1])


def spectral_radius(loop: JointLoop, T: float) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(closed_loop_matrix(loop, T)))))


def is_stable(loop: JointLoop, T: float) -> bool:
    return spectral_radius(loop, T) < 1.0


@functools.lru_cache(maxsize=256)
def stable_intervals(loop: JointLoop, T: float, gain: str = "Kp",
                     around: tuple[float, ...] = ()) -> tuple[tuple[float, float], ...]:
    """The ranges (lo, hi) of `gain` > 0 (the others as in the loop; hi may be inf) over which the
    sampled loop is stable, found on a log grid spanning the gains `around` (e.g. the continuous
    model's limits) by a factor 100 either way, each limit refined by bisection. A range still
    stable at the grid's top ends at inf: no limit below searched_top(loop, around) — a sampled
    loop always has one somewhere above."""
    ks = _grid(loop, gain, around)
    ok = [is_stable(dataclasses.replace(loop, **{gain: float(k)}), T) for k in ks]

    def limit(k_lo: float, k_hi: float, stable_lo: bool) -> float:
        while k_hi - k_lo > REL_TOL * k_hi:
            mid = math.sqrt(k_lo * k_hi)
            if is_stable(dataclasses.replace(loop, **{gain: mid}), T) == stable_lo:
                k_lo = mid
            else:
                k_hi = mid
        return 0.5 * (k_lo + k_hi)

    out = []
    start = 0.0 if ok[0] else None
    for i in range(1, GRID):
        if ok[i] and not ok[i - 1]:
            start = limit(ks[i - 1], ks[i], False)
        elif ok[i - 1] and not ok[i]:
            out.append((start, limit(ks[i - 1], ks[i], True)))
            start = None
    if start is not None:
        out.append((start, math.inf))
    return tuple((float(lo), float(hi)) for lo, hi in out)


def ultimate(loop: JointLoop, T: float, gain: str = "Kp", around: tuple[float, ...] = ()) -> tuple[float, float] | None:
    """(K_u, ω_u): the least upper limit of `gain` for the sampled loop (the first range that ends
    below inf), and the frequency [rad/s] of the oscillation it sustains there, from the angle of
    the eigenvalue on the unit circle, λ = e^{jω_u T}. None when no range ends."""
    for _, hi in stable_intervals(loop, T, gain, around):
        if math.isfinite(hi):
            lam = np.linalg.eigvals(closed_loop_matrix(dataclasses.replace(loop, **{gain: hi}), T))
            edge = lam[np.argmin(np.abs(np.abs(lam) - 1.0))]
            return hi, float(abs(np.angle(edge)) / T)
    return None

"""The controllers a lesson compares with its own: the three state-space designs at the page's
slider values, the loop's PID gains in the three forms, the PI of the symmetric optimum."""
from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, replace

import numpy as np

from app.analysis import linear
from app.control.pid_forms import PIDParallel, symmetric_optimum
from app.experiments.joint_step.analysis import Analysis, _metrics_horizon, _predicted_metrics, reference_response
from app.experiments.joint_step.design import resolve
from app.experiments.joint_step.simulate import make_joint_controller, run_job
from app.experiments.joint_step.spec import STATE_SPACE, JointStep
from app.figures.data import LoopModels, PIDForms, SymmetricOptimum


@dataclass(frozen=True)
class Design:
    """One state-space design of the stepped joint on the reduced model x = [θ, θ̇]:
    K = [K₁, K₂], eig(A − B K) and, for the observer, its poles mapped back to s = ln(z)/T."""

    kind: str
    exp: JointStep                      # resolved
    loops: tuple                        # every joint's linear.JointLoop under this design
    K: np.ndarray
    poles: np.ndarray
    observer_poles: np.ndarray | None


def designs(a: Analysis) -> dict[str, Design]:
    """The three designs (pole placement, observer, LQR) at the page's slider values. The
    lesson's own design is the analysis's; placement and observer share their gains K."""
    out = {}
    resolved: dict[str, tuple] = {a.exp.controller: (a.exp, list(a.loops))}
    for kind in STATE_SPACE:
        twin = {"state_feedback": "observer", "observer": "state_feedback"}.get(kind)
        if kind in resolved:
            exp, loops = resolved[kind]
        elif twin in resolved:
            exp, loops = replace(resolved[twin][0], controller=kind), resolved[twin][1]
        else:
            exp, loops = resolve(replace(a.exp, controller=kind))
        resolved[kind] = (exp, loops)
        k = exp.joint
        K = np.array([loops[k].Kp, loops[k].Kd])
        obs = None
        if kind == "observer":
            ctrl = make_joint_controller(exp, loops)
            z = np.linalg.eigvals(ctrl.Ad[k] - np.outer(ctrl.L[k], ctrl.Cd[k]))
            obs = np.sort_complex(np.log(z.astype(complex)) / exp.period)
        out[kind] = Design(kind, exp, tuple(loops), K, linear.closed_loop_poles(loops[k]), obs)
    return out


OBSERVER_FACTORS = (1.0, 2.0, 5.0, 10.0)      # the observer_factors view's runs
_GAPS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def observer_jobs(a: Analysis, factors=None) -> list[tuple]:
    """(exp, loops) of the measured-state feedback, then of the observer-based law at each factor
    (default: the analysis' own obs_factor), all on the placement's gains."""
    ds = designs(a)
    sf, ob = ds["state_feedback"], ds["observer"]
    factors = (ob.exp.obs_factor,) if factors is None else factors
    return [(sf.exp, sf.loops)] + [(replace(ob.exp, obs_factor=float(f)), ob.loops) for f in factors]


def gap_pct(sf_theta: np.ndarray, theta: np.ndarray, step: float) -> float:
    """max_t |θ(t) − θ_sf(t)| in % of the step."""
    n = min(len(sf_theta), len(theta))
    return float(100 * np.max(np.abs(theta[:n] - sf_theta[:n])) / abs(step))


def observer_gap(a: Analysis) -> float | None:
    """How far the observer-based step strays from the measured-state feedback's (same K, same
    step): max_t |θ_obs − θ_sf| in % of the step, at the analysis' obs_factor and observer model.
    None when either run is unstable. Simulated once per analysis."""
    if a not in _GAPS:
        (sf, _, m_sf), (ob, _, m_ob) = (run_job(e, lp) for e, lp in observer_jobs(a))
        ok = m_sf["stable"] and m_ob["stable"] and a.exp.step
        k = a.exp.joint
        _GAPS[a] = gap_pct(sf.q[:, k], ob.q[:, k], a.exp.step * sf.r[k]) if ok else None
    return _GAPS[a]


def pid_forms(a: Analysis) -> PIDForms:
    """The loop's C_y = K_p + K_i/s + K_d s (the course's PID law, derivative on θ) as the
    parallel form, converted to the standard and series forms where they exist."""
    loop = a.loop
    par = PIDParallel(Kp=loop.Kp, Ki=loop.Ki, Kd=loop.Kd)
    try:
        std = par.to_standard()
    except ValueError as exc:
        return PIDForms(par, None, None, str(exc))
    try:
        return PIDForms(par, std, std.to_series(), None)
    except ValueError as exc:
        return PIDForms(par, std, None, str(exc))


def _margin(loop: linear.JointLoop) -> tuple[float | None, float | None]:
    try:
        b = linear.bode_data(loop)
    except ValueError:
        return None, None
    return (float(b.pm), float(b.wcp)) if math.isfinite(b.pm) else (None, None)


def _overshoot(a: Analysis, loop: linear.JointLoop) -> float | None:
    if not linear.is_stable(loop):
        return None
    m = _predicted_metrics(loop, a.exp.step, _metrics_horizon(linear.closed_loop_poles(loop), a.exp.duration),
                           reference_response(a.exp, loop))
    return m.overshoot_pct


def loop_models(a: Analysis) -> LoopModels:
    """The analysed loop on the reduced model (the analysis' own) and with the inductance L."""
    full = replace(a.loop, model="full")
    pm_r, wc_r = _margin(a.loop)
    pm_f, wc_f = _margin(full)
    os_r = a.metrics.overshoot_pct if a.stable else None
    return LoopModels(pm_r, wc_r, pm_f, wc_f, os_r, _overshoot(a, full), a.exp.prefilter == "on")


def symmetric_optimum_of(a: Analysis, factor: float) -> SymmetricOptimum:
    """The symmetric-optimum PI with ω_c = 1/(a T_1), a = factor, on the joint's reduced model."""
    act, J = a.actuator, a.loop.J_eff
    Kv, T1 = act.Km / (act.R * act.B_eff), J / act.B_eff
    so = symmetric_optimum(Kv, T1, a=factor)
    pm = math.degrees(math.atan((factor**2 - 1) / (2 * factor)))
    return SymmetricOptimum(factor, Kv, T1, so, so.to_parallel(), 1 / (factor * T1), pm)

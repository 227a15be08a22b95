"""The controllers a lesson compares with its own: the three state-space designs at the page's
slider values, the loop's PID gains in the three forms, the PI of the symmetric optimum."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from app.analysis import linear
from app.control.pid_forms import PIDParallel, symmetric_optimum
from app.experiments.joint_step.analysis import Analysis
from app.experiments.joint_step.design import resolve
from app.experiments.joint_step.simulate import make_joint_controller
from app.experiments.joint_step.spec import STATE_SPACE, JointStep
from app.figures.data import PIDForms, SymmetricOptimum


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


def symmetric_optimum_of(a: Analysis, factor: float) -> SymmetricOptimum:
    """The symmetric-optimum PI with ω_c = 1/(a T_1), a = factor, on the joint's reduced model."""
    act, J = a.actuator, a.loop.J_eff
    Kv, T1 = act.Km / (act.R * act.B_eff), J / act.B_eff
    so = symmetric_optimum(Kv, T1, a=factor)
    pm = math.degrees(math.atan((factor**2 - 1) / (2 * factor)))
    return SymmetricOptimum(factor, Kv, T1, so, so.to_parallel(), 1 / (factor * T1), pm)

"""The loops beside the analysed one (course I.2.2): the same gains with the derivative moved
(error PD ↔ velocity feedback), the loop with some gains held (e.g. K_d = 0), their predicted
step responses, the zero −1/T_d of the error PD, and the course's steady-error formulas."""
from __future__ import annotations

import dataclasses
import functools

import numpy as np

from app.analysis import linear
from app.analysis.step import step_response
from app.experiments.joint_step.analysis import Analysis

# the other structure with the same gains: derivative on the error ↔ on the measurement
COUNTERPART = {"tacho": "pd", "pd": "tacho", "pid": "pid_error", "pid_error": "pid"}
ERROR_STRUCTURES = ("pd", "pid_error")            # derivative on the error (τ filters it)


def counterpart_controller(controller: str) -> str:
    """The experiment controller with the derivative moved (pd ↔ tacho, pid_error ↔ pid)."""
    if controller not in COUNTERPART:
        raise ValueError(f"controller {controller!r} has no PD/velocity-feedback counterpart")
    return COUNTERPART[controller]


def counterpart_loop(loop: linear.JointLoop, tau: float) -> linear.JointLoop:
    """The same gains with the other structure; τ filters only an error derivative."""
    other = COUNTERPART[loop.structure]
    return dataclasses.replace(loop, structure=other, tau=tau if other in ERROR_STRUCTURES else 0.0)


def prediction(a: Analysis, loop: linear.JointLoop) -> np.ndarray:
    """θ(t) − θ*(0⁻) of `loop` on the analysis' times, as joint_step.analyse predicts its own loop:
    step·y_F(t) − ε_pos (ε_pos does not depend on where the derivative acts). The analysed
    loop's own is a.theta; another is computed once per setting (the views' linear() and
    simulated() both draw it)."""
    if loop == a.loop:
        return a.theta
    d0 = 0.0 if a.exp.gravity_ff else a.d0
    return _prediction(loop, float(a.exp.step), d0, float(a.t[-1]), int(a.t.size))


@functools.lru_cache(maxsize=64)
def _prediction(loop: linear.JointLoop, step: float, d0: float, t_end: float, n: int) -> np.ndarray:
    t = np.linspace(0.0, t_end, n)
    eps = linear.eps_pos(loop, d0) or 0.0
    y = step * step_response(linear.closed_loop_reference(loop), t) - eps
    y.setflags(write=False)
    return y


def zero_of_pd(loop: linear.JointLoop) -> float | None:
    """−1/T_d of the error-PD numerator, filter included: K_p(1 + τ s) + K_d s = 0 gives
    s = −K_p/(K_p τ + K_d) (= −K_p/K_d = −1/T_d when τ = 0); None when there is no finite zero."""
    tau = loop.tau if loop.structure in ERROR_STRUCTURES else 0.0
    den = loop.Kp * tau + loop.Kd
    return -loop.Kp / den if den > 0 else None


def pd_and_tacho(a: Analysis) -> tuple[linear.JointLoop, linear.JointLoop]:
    """(error-PD loop, velocity-feedback loop) of the analysis, whichever the lesson runs."""
    here = a.loop
    other = counterpart_loop(here, a.exp.tau)
    return (here, other) if here.structure in ERROR_STRUCTURES else (other, here)


def held_analysis(a: Analysis, hold: dict[str, float]) -> Analysis:
    """The analysis with some gains of the stepped joint's loop replaced (e.g. K_d = 0):
    loop, poles, stability and (ζ, ω_n) of the held loop; the rest unchanged."""
    k = a.exp.joint
    loop = dataclasses.replace(a.loop, **hold)
    loops = a.loops[:k] + (loop,) + a.loops[k + 1:]
    return dataclasses.replace(a, loops=loops, poles=linear.closed_loop_poles(loop),
                               stable=linear.is_stable(loop), zeta_wn=linear.zeta_wn(loop))


# --- the course's steady errors against K_p ---------------------------------------------------
def eps_pos_formula(actuator, Kp: np.ndarray, d0: float) -> np.ndarray:
    """The course's ε_pos = r d_0/(K_p K_m/R) [rad, motor side]."""
    return actuator.r * d0 / (np.asarray(Kp, float) * actuator.Km / actuator.R)


def eps_vel_formula(actuator, Kp: np.ndarray, Kd: float, rate: float, d0: float) -> np.ndarray:
    """The course's ε_vel = ((K_d K_m/R + B_eff) θ̇_1 + r d_0)/(K_p K_m/R) (velocity feedback)."""
    k = actuator.Km / actuator.R
    return ((Kd * k + actuator.B_eff) * rate + actuator.r * d0) / (np.asarray(Kp, float) * k)


def gain_grid(lo: float, hi: float, n: int = 120) -> np.ndarray:
    return np.geomspace(max(lo, 1e-6), max(hi, 2 * max(lo, 1e-6)), n)

"""The linear analysis of a resolved joint-step (cheap, shown at once) and the simulated run as
the page draws it (a moment later). Pure data: no viser here, so tests and the benchmark call
the same functions the page does. Motor side throughout (θ = θ_m = q/r), the course's
convention: angles of the plots are θ − θ*(0⁻), the motor angle measured from the reference
before the step.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from functools import cached_property

import control as ct
import numpy as np

from app.analysis import linear
from app.analysis.step import step_response
from app.experiments.joint_step.design import end_load, prefilter_time, resolve
from app.experiments.joint_step.simulate import run_job
from app.experiments.joint_step.spec import JointStep
from app.physics.robot import Robot, load_robot
from app.physics.simulator import SimResult

PREDICTION_POINTS = 501      # samples of the linear step response drawn over the simulation
LOCUS_POINTS = 80            # gains per root locus (plus the special ones python-control adds)


@dataclass(frozen=True)
class JEff:
    """J_eff = J_m + r² d_kk(q) of the stepped joint over the joint ranges, at the current r."""

    min: float
    mean: float
    worst: float


def j_eff_range(robot: Robot, k: int) -> JEff:
    """d_kk does not depend on r: sample it once (with the robot file's gear) and rescale."""
    base = load_robot(robot.name)
    rng = base.j_eff_range(k)
    a0, a = base.actuators[k], robot.actuators[k]
    scale = (a.r / a0.r) ** 2
    f = lambda J: a.Jm + (J - a0.Jm) * scale  # noqa: E731
    return JEff(f(rng.min), f(rng.mean), f(rng.worst))


@dataclass(frozen=True, eq=False)
class Analysis:
    """The linear model of the stepped joint at the resolved experiment, and its prediction.

    t, theta: the prediction drawn over the simulation, θ(t) − θ*(0⁻) = step·y_F(t) − ε_pos
    (y_F the unit step response of Θ/Θ*, ε_pos the rest error under the load d0 before the
    step; 0 with an integrator). metrics: step metrics of the linear model (None if unstable).
    """

    exp: JointStep
    loops: tuple[linear.JointLoop, ...]
    d0: float
    q0: np.ndarray
    stable: bool
    poles: np.ndarray
    zeta_wn: tuple[float, float] | None
    eps_pos: float | None
    t: np.ndarray
    theta: np.ndarray
    metrics: linear.StepMetrics
    j_eff: JEff

    @property
    def loop(self) -> linear.JointLoop:
        return self.loops[self.exp.joint]

    @property
    def actuator(self):
        return self.exp.robot.actuators[self.exp.joint]

    def locus(self, gain: str, model: str | None = None) -> linear.RootLocus:
        """The root locus against `gain`, the other gains as set (model: the loop's own, or
        "reduced" / "full"). It does not depend on the value of `gain` itself, so dragging that
        slider reuses it (only the poles move)."""
        return _locus(dataclasses.replace(self.loop, **{gain: 0.0}, model=model or self.loop.model), gain)

    @cached_property
    def bode(self) -> linear.BodeData | None:
        """None when there is no loop (K_p = K_d = K_i = 0)."""
        try:
            return linear.bode_data(self.loop)
        except ValueError:
            return None


@functools.lru_cache(maxsize=256)
def _locus(loop: linear.JointLoop, gain: str) -> linear.RootLocus:
    return linear.root_locus(loop, gain, points=LOCUS_POINTS)



def reference_response(exp: JointStep, loop: linear.JointLoop) -> ct.TransferFunction:
    """Θ/Θ* of the loop, after the prefilter 1/(1 + T s) when it is on (design.prefilter_time)."""
    F = linear.closed_loop_reference(loop)
    T = prefilter_time(exp)
    return F * ct.tf([1.0], [T, 1.0]) if T > 0 else F


def _predicted_metrics(loop: linear.JointLoop, step: float, t: np.ndarray,
                       F: ct.TransferFunction | None = None) -> linear.StepMetrics:
    """linear.step_metrics on the times t of Θ/Θ* = F (default: the loop's, without prefilter),
    with the fast step response above. A joint that is not stepped (step 0, e.g. a lesson's other joint moving) has no overshoot, settling or rise
    time: those are None (their ratios to the final value are not defined)."""
    F = linear.closed_loop_reference(loop) if F is None else F
    y = step * step_response(F, t)
    final = step * float(np.real(ct.dcgain(F)))
    if step == 0 or final == 0 or not math.isfinite(final):
        return linear.StepMetrics(final, None, None, None, None, None, True, t, y)
    info = ct.step_info(y, timepts=t, final_output=final)
    inf = lambda x: float(x) if math.isfinite(x) else math.inf  # noqa: E731
    return linear.StepMetrics(final, float(info["Overshoot"]), inf(info["SettlingTime"]), inf(info["RiseTime"]),
                              float(info["Peak"]), float(info["PeakTime"]), True, t, y)


def _metrics_horizon(poles: np.ndarray, duration: float) -> np.ndarray:
    slow = float(np.min(-poles.real)) if poles.size else 1.0
    t_end = min(max(duration, 10.0 / max(slow, 1e-6)), 200.0)
    return np.linspace(0.0, t_end, 1001)


def analyse(exp: JointStep) -> Analysis:
    """Resolve the experiment and run the linear analysis (ms; the root loci and the Bode
    diagram are computed when first asked for)."""
    exp, loops = resolve(exp)
    k = exp.joint
    loop = loops[k]
    q0 = exp.robot.q_home()
    d0, d_loop = end_load(exp)
    stable = linear.is_stable(loop)
    poles = linear.closed_loop_poles(loop)
    eps = linear.eps_pos(loop, d_loop)
    t = np.linspace(0.0, exp.duration, PREDICTION_POINTS)
    F = reference_response(exp, loop)
    theta = exp.step * step_response(F, t) - (eps or 0.0)
    metrics = _predicted_metrics(loop, exp.step, _metrics_horizon(poles, exp.duration), F) if stable else \
        linear.StepMetrics(None, None, None, None, None, None, False, t, theta)
    return Analysis(exp, tuple(loops), d0, q0, stable, poles, linear.zeta_wn(loop), eps, t, theta,
                    metrics, j_eff_range(exp.robot, k))


@dataclass(frozen=True, eq=False)
class Simulation:
    """The full nonlinear robot with its motors, t = 0 at the step. theta, theta_ref: θ and θ*
    of the stepped joint minus θ*(0⁻) [rad, motor side]; v: its armature voltage [V]."""

    result: SimResult
    q_before: float
    metrics: dict
    t: np.ndarray
    theta: np.ndarray
    theta_ref: np.ndarray
    v: np.ndarray

    @property
    def q(self) -> np.ndarray:
        """Link positions, one row per step (for the 3D replay)."""
        return self.result.q



def simulation(a: Analysis, res: SimResult, q_before: float, metrics: dict) -> Simulation:
    """The stepped joint's signals of a run of a.exp, as the page draws them."""
    exp = a.exp
    k, r = exp.joint, exp.robot.actuators[exp.joint].r
    ref0 = a.q0[k] / r
    return Simulation(res, q_before, metrics, res.t, res.q[:, k] / r - ref0, res.q_ref[:, k] / r - ref0,
                      res.v[:, k])


def simulate_analysis(a: Analysis) -> Simulation:
    """Simulate the analysed experiment here, in this thread."""
    return simulation(a, *run_job(a.exp))


def ramp_load(a: Analysis, rate: float) -> float:
    """d_0 of the ramp: the load where the ramp ends (gravity + d_ext), as end_load does."""
    exp = a.exp
    q1 = a.q0.copy()
    q1[exp.joint] += a.actuator.r * rate * exp.duration
    return float(exp.robot.gravity(q1)[exp.joint]) + exp.d_ext


def eps_vel(a: Analysis) -> float | None:
    """linear.eps_vel of the lesson's loop on the ramp θ̇₁ = rate, d_0 where the ramp ends."""
    d0 = 0.0 if a.exp.gravity_ff else ramp_load(a, a.exp.rate)
    return linear.eps_vel(a.loop, d0, a.exp.rate)

"""What the page computes, without the page: a lesson and slider values → the experiment → the
linear analysis (cheap, shown at once) → the simulated robot (a moment later).

Pure data: no viser here, so tests and the benchmark call the same functions the page does.
Motor side throughout (θ = θ_m = q/r), the course's convention: angles of the plots are
θ − θ*(0⁻), the motor angle measured from the reference before the step.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from functools import cached_property

import control as ct
import numpy as np
import scipy.linalg

from app import experiments
from app.analysis import linear
from app.experiments import JOINT_STEP_PARAMS, JointStep
from app.lessons import Lesson
from app.params import ParamError
from app.physics.robot import Robot, load_robot
from app.physics.simulator import SimResult

PREDICTION_POINTS = 501      # samples of the linear step response drawn over the simulation
LOCUS_POINTS = 80            # gains per root locus (plus the special ones python-control adds)


@functools.lru_cache(maxsize=64)
def _geared(robot_name: str, joint: int, r: float) -> Robot:
    return experiments.with_gear(load_robot(robot_name), joint, r)


_FIELDS = {f.name for f in dataclasses.fields(JointStep)}


def experiment(lesson: Lesson, values: dict[str, float]) -> JointStep:
    """The lesson's experiment at these slider values (SI). Unknown names or values outside
    JOINT_STEP_PARAMS raise ParamError."""
    sc = lesson.scenario
    params = dict(sc.fixed)
    params.update(values)
    texts = {c.name: params.pop(c.name) for c in lesson.choices if c.name in params}
    for name, value in texts.items():
        if value not in lesson_choice(lesson, name).options:
            raise ParamError(f"{name} = {value!r} is not offered: choose {', '.join(lesson_choice(lesson, name).options)}")
    for name, value in params.items():
        if name not in JOINT_STEP_PARAMS or (name != "r" and name not in _FIELDS):
            raise ParamError(f"unknown parameter {name!r}")
        JOINT_STEP_PARAMS[name].check(float(value))
    k = sc.joint - 1
    r = params.pop("r", None)
    robot = load_robot(lesson.robot) if r is None else _geared(lesson.robot, k, float(r))
    return JointStep(robot=robot, joint=k, controller=sc.controller, duration=sc.duration,
                     reference=sc.reference, target_pose=sc.target_pose,
                     **{name: float(v) for name, v in params.items()}, **texts)


def lesson_choice(lesson: Lesson, name: str):
    return next(c for c in lesson.choices if c.name == name)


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

    def locus(self, gain: str) -> linear.RootLocus:
        """The root locus against `gain`, the other gains as set. It does not depend on the
        value of `gain` itself, so dragging that slider reuses it (only the poles move)."""
        return _locus(dataclasses.replace(self.loop, **{gain: 0.0}), gain)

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


def step_response(F, t: np.ndarray) -> np.ndarray:
    """Unit step response of the transfer function F at the uniform times t (t[0] = 0): exact
    for a constant input (the state-space model sampled with one matrix exponential, powers by
    doubling), a hundred times cheaper than ct.step_response, with which the tests compare it."""
    num, den = np.atleast_1d(F.num[0][0]).astype(float), np.atleast_1d(F.den[0][0]).astype(float)
    num, den = num / den[0], den / den[0]
    n = den.size - 1
    if n == 0:
        return np.full(t.size, num[-1])
    num = np.concatenate([np.zeros(den.size - num.size), num])
    d = num[0]                                     # direct feedthrough
    c = (num[1:] - d * den[1:])[::-1]              # controllable canonical form, x' = A x + b u
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = -den[1:][::-1]
    h = float(t[1] - t[0]) if t.size > 1 else 0.0
    M = np.zeros((n + 1, n + 1))                   # z = [x, u], u = 1: z_{k+1} = E z_k
    M[:n, :n], M[n - 1, n] = A * h, h
    E = scipy.linalg.expm(M)
    Z = np.empty((t.size, n + 1))
    Z[0] = 0.0
    Z[0, n] = 1.0
    P, k = E, 1
    while k < t.size:                              # z_{j+k} = E^k z_j, k doubling
        m = min(k, t.size - k)
        Z[k:k + m] = Z[:m] @ P.T
        P, k = P @ P, k + m
    return Z[:, :n] @ c + d


def _predicted_metrics(loop: linear.JointLoop, step: float, t: np.ndarray) -> linear.StepMetrics:
    """linear.step_metrics on the times t, with the fast step response above. A joint that is
    not stepped (step 0, e.g. a lesson's other joint moving) has no overshoot, settling or rise
    time: those are None (their ratios to the final value are not defined)."""
    F = linear.closed_loop_reference(loop)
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
    exp, loops = experiments.resolve(exp)
    k = exp.joint
    loop = loops[k]
    q0 = exp.robot.q_home()
    d0, d_loop = experiments.end_load(exp)
    stable = linear.is_stable(loop)
    poles = linear.closed_loop_poles(loop)
    eps = linear.eps_pos(loop, d_loop)
    t = np.linspace(0.0, exp.duration, PREDICTION_POINTS)
    theta = exp.step * step_response(linear.closed_loop_reference(loop), t) - (eps or 0.0)
    metrics = _predicted_metrics(loop, exp.step, _metrics_horizon(poles, exp.duration)) if stable else \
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


def run_simulation(exp: JointStep) -> tuple[SimResult, float, dict]:
    """The nonlinear robot with its motors: (result, q just before the step, metrics). Tens of
    milliseconds to a few tenths of a second. The page runs it through app.ui.variants (with
    its views' variants, in the simulation pool when there is one); this is the same run."""
    from app.ui import variants

    return variants.run(exp)


def simulation(a: Analysis, res: SimResult, q_before: float, metrics: dict) -> Simulation:
    """The stepped joint's signals of a run of a.exp, as the page draws them."""
    exp = a.exp
    k, r = exp.joint, exp.robot.actuators[exp.joint].r
    ref0 = a.q0[k] / r
    return Simulation(res, q_before, metrics, res.t, res.q[:, k] / r - ref0, res.q_ref[:, k] / r - ref0,
                      res.v[:, k])


def simulate(a: Analysis) -> Simulation:
    """Simulate the analysed experiment here, in this thread."""
    return simulation(a, *run_simulation(a.exp))


# --- the quantities an exercise can check (app.lessons.QUANTITIES names them) --------------
def _finite(x) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _sim(key: str, f=lambda x: x):
    return lambda a, s: None if s is None or s.metrics.get(key) is None else _finite(f(s.metrics[key]))


QUANTITY_GETTERS = {
    "zeta": lambda a, s: a.zeta_wn[0] if a.zeta_wn else None,
    "wn": lambda a, s: a.zeta_wn[1] if a.zeta_wn else None,
    "eps_pos": lambda a, s: a.eps_pos,
    "overshoot_pct_pred": lambda a, s: _finite(a.metrics.overshoot_pct) if a.stable else None,
    "settling_time_pred": lambda a, s: _finite(a.metrics.settling_time) if a.stable else None,
    "phase_margin": lambda a, s: _finite(a.bode.pm) if a.bode else None,
    "overshoot_pct": _sim("overshoot_pct"),
    "settling_time": _sim("settling_time"),
    "final_error": _sim("final_error"),
    "abs_final_error": _sim("final_error", abs),
    "peak_voltage": _sim("peak_voltage"),
    "eps_vel": lambda a, s: __import__("app.ui.figures_pd", fromlist=["eps_vel"]).eps_vel(a),
    "ti_td_ratio": lambda a, s: (a.loop.Kp**2 / (a.loop.Ki * a.loop.Kd)) if a.loop.Ki > 0 and a.loop.Kd > 0 and a.loop.Kp > 0 else None,
}
# motor model and coupling quantities: app/ui/figures_joint.py, imported when first evaluated
QUANTITY_GETTERS.update({n: (lambda n: lambda a, s: __import__("app.ui.figures_joint", fromlist=["QUANTITIES"]).QUANTITIES[n](a, s))(n) for n in ("reduction_ratio", "pole_ratio", "B_eff", "j_eff_spread", "coupling_peak")})  # noqa: E501


def quantity(name: str, a: Analysis, s: Simulation | None) -> float | None:
    return QUANTITY_GETTERS[name](a, s)


def values_of(a: Analysis) -> dict[str, float]:
    """The slider-nameable values the analysis ran with (resolved: every default filled)."""
    out = {name: getattr(a.exp, name) for name in JOINT_STEP_PARAMS if name in _FIELDS}
    out["r"] = a.actuator.r
    return {k: float(v) for k, v in out.items() if v is not None}


def given_unmet(lesson: Lesson, given: tuple[tuple[str, float], ...], values: dict[str, float]) -> list[str]:
    """Names of the exercise's held values that the sliders do not hold (within half a step)."""
    return [name for name, v in given
            if abs(values.get(name, math.nan) - v) > 0.5 * lesson.slider(name).step + 1e-12 or
            math.isnan(values.get(name, math.nan))]


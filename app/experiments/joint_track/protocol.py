"""joint-track behind the experiment protocol (app.experiments.base): analyse, simulation,
from_lesson, values_of, the quantities.

analyse() resolves the request only, with no linear analysis: the loop that runs is the coupled
nonlinear arm following a motion (the coupling, Coriolis and gravity torques along q*(t) and any
mismatch between the model and the arm), which no single-joint transfer function describes.
Its numbers come from the simulation.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from app.experiments.base import Quantity
from app.control.computed_torque import resolve_j_eff
from app.experiments.joint_track.design import JointLoop, resolve
from app.experiments.joint_track.parts import table_errors
from app.experiments.joint_track.simulate import run_job
from app.experiments.joint_track.robust_quantities import QUANTITIES as ROBUST_QUANTITIES
from app.experiments.joint_track.whole_arm import QUANTITIES as WHOLE_ARM_QUANTITIES
from app.experiments.joint_track.adaptive_quantities import QUANTITIES as ADAPTIVE_QUANTITIES
from app.experiments.joint_track.spec import FIELD, PARAMS, PER_JOINT, JointTrack, fields
from app.params import ParamError
from app.physics.robot import load_robot
from app.physics.simulator import SimResult


@dataclass(frozen=True)
class Analysis:
    exp: JointTrack                    # the resolved request (every default filled)
    loops: tuple[JointLoop, ...]       # the designed loop of each joint

    @property
    def j_eff_mean(self) -> np.ndarray:
        """The constant J_eff of each joint that feedforward ξ₁ scales (mean over the joint
        ranges of J_m + r² d_kk(q)), kg·m² motor side."""
        return resolve_j_eff(self.exp.robot, "mean")

    @property
    def j_eff_start(self) -> np.ndarray:
        """J_m + r² d_kk(q) of each joint at the start pose, kg·m² motor side."""
        return np.array([self.exp.robot.j_eff(k, np.array(self.exp.q_from)) for k in range(self.exp.robot.nq)])


@dataclass(frozen=True)
class Simulation:
    t: np.ndarray
    q: np.ndarray
    metrics: dict
    result: SimResult
    us_per_step: float


def analyse(exp: JointTrack) -> Analysis:
    return Analysis(*resolve(exp))


def simulation(a: Analysis, *raw) -> Simulation:
    """The run as the page draws it; raw: run_job's tuple (or its items), or nothing (run here)."""
    if len(raw) == 1 and isinstance(raw[0], tuple):
        raw = raw[0]
    res, m, us = raw if raw else run_job(a.exp, a.loops)
    return Simulation(res.t, res.q, m, res, us)


_FIELDS = {f.name for f in dataclasses.fields(JointTrack)}
_TEXTS = ("controller", "mode", "motion", "q_from", "q_to")
_SCENARIO_POSES = {"start_pose": "q_from", "target_pose": "q_to"}


def scenario_values(lesson, values: dict[str, float], texts, params) -> dict:
    """scenario.fixed, then the slider values: the names in `texts` as they are, the rest checked
    against `params` (a list of values, one per joint, as a tuple); ParamError for another name."""
    given = dict(getattr(lesson.scenario, "fixed", {}) or {})
    given.update(values)
    kw = {}
    for name, value in given.items():
        if name in texts:
            kw[name] = value
        elif name in params:
            kw[name] = tuple(params[name].check(float(v)) for v in value) if isinstance(value, (list, tuple)) \
                else params[name].check(float(value))
        else:
            raise ParamError(f"unknown parameter {name!r}; allowed: {', '.join(params)}")
    return kw


def from_lesson(lesson, values: dict[str, float]) -> JointTrack:
    """The lesson's request at these slider values (SI): scenario.fixed, then the values."""
    sc = lesson.scenario
    kw = scenario_values(lesson, values, _TEXTS, PARAMS)
    kw.setdefault("controller", getattr(sc, "controller", "pd"))
    kw.setdefault("motion", getattr(sc, "reference", "quintic"))
    for field, name in _SCENARIO_POSES.items():
        if getattr(sc, field, None) is not None:
            kw.setdefault(name, sc_pose(getattr(sc, field)))
    if getattr(sc, "duration", None):
        kw.setdefault("duration", sc.duration)
    if "lut" in kw:
        kw["lut"] = int(kw["lut"])
    return JointTrack(robot=load_robot(lesson.robot), **fields(kw))


def sc_pose(value):
    """A scenario's pose: a pose name, or joint values."""
    return value if isinstance(value, str) else tuple(float(x) for x in value)


def values_of(a: Analysis) -> dict[str, float]:
    """The slider-nameable values the analysis ran with (per-joint values: joint 1's)."""
    out = {}
    for name in PARAMS:
        v = getattr(a.exp, FIELD.get(name, name))
        if v is not None:
            out[name] = float(v[0] if name in PER_JOINT else v)
    out.update(controller=a.exp.controller, mode=a.exp.mode, motion=a.exp.motion)
    return out


def _sim(key: str, f=max):
    return lambda a, s: None if s is None or s.metrics.get(key) is None else float(f(s.metrics[key]))


def _joint(key: str, k: int, f=float):
    def get(a, s):
        if s is None or s.metrics.get(key) is None or k >= len(s.metrics[key]):
            return None
        return f(s.metrics[key][k])
    return get


def _table_error(a, s) -> float | None:
    """The table's worst miss of Newton–Euler along the motion, N·m (None: no table runs)."""
    exp = a.exp
    if exp.controller != "computed-torque" or not exp.lut or exp.gravity_only:
        return None
    return float(table_errors(exp, (exp.lut,)).worst[0])


PER_JOINT_QUANTITIES = tuple(q for k in range(6) for q in (
    Quantity(f"max_error_j{k + 1}", f"largest tracking error |q* − q| of joint {k + 1}", "rad", "sim",
             _joint("max_error", k)),
    Quantity(f"final_error_j{k + 1}", f"|q* − q| of joint {k + 1} at the end of the run", "rad", "sim",
             _joint("final_error", k, lambda e: abs(float(e)))),
))

QUANTITIES: dict[str, Quantity] = {q.name: q for q in PER_JOINT_QUANTITIES + (
    Quantity("table_error", "largest error of the table's ξ₂ torque against Newton–Euler", "N·m", "linear",
             _table_error, undefined="— (no table runs: N = 0, or ξ₂ from gravity only)"),
    Quantity("max_error", "largest tracking error |q* − q| of the worst joint", "rad", "sim", _sim("max_error")),
    Quantity("rms_error", "rms tracking error of the worst joint", "rad", "sim", _sim("rms_error")),
    Quantity("final_error", "largest |q* − q| at the end of the run", "rad", "sim",
             _sim("final_error", lambda e: max(abs(x) for x in e))),
    Quantity("peak_torque", "largest link torque |τ| of any joint", "N·m", "sim", _sim("peak_torque")),
    Quantity("peak_voltage", "largest armature voltage |v| of any joint (voltage mode)", "V", "sim",
             _sim("peak_voltage")),
    Quantity("us_per_step", "controller cost per control step", "µs", "sim",
             lambda a, s: None if s is None else float(s.us_per_step)),
)}
QUANTITIES.update({q.name: q for q in WHOLE_ARM_QUANTITIES})    # course I.4.1: the rest point, V
QUANTITIES.update({q.name: q for q in ADAPTIVE_QUANTITIES})      # I.4.4: the estimates, the last second
QUANTITIES.update({q.name: q for q in ROBUST_QUANTITIES})        # I.4.2–I.4.3: overshoot, layer, chattering

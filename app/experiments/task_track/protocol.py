"""task-track behind the experiment protocol (app.experiments.base): analyse, simulation,
from_lesson, values_of, the quantities.

analyse() resolves the request and computes what is known before simulating, on the
controller's model: the path and q*(t) (design.py, plan.py: refused there when the path leaves
the workspace or no branch of the IGM joins A to B), the peak joint speeds q*(t) asks for
against the motors' limits, and σ_min along q*(t) with the warnings it would give. No linear
analysis: the loop that runs is the coupled nonlinear arm.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.experiments.base import Quantity
from app.experiments.joint_track.protocol import Simulation as JointSimulation
from app.experiments.joint_track.protocol import scenario_values
from app.experiments.task_track import watch
from app.experiments.task_track.design import Design, resolve
from app.experiments.task_track.model import controller_robot, speed_limits
from app.experiments.task_track.contact import contact_force
from app.experiments.task_track.predictions import lag, sag
from app.experiments.task_track.simulate import run_job, tip
from app.experiments.task_track.spec import PARAMS, PER_JOINT, TaskTrack
from app.params import ParamError
from app.physics.robot import load_robot


@dataclass(frozen=True, eq=False)
class Analysis:
    exp: TaskTrack                   # the resolved request
    design: Design                   # the path, q*(t), the joint loops
    limit: np.ndarray                # the joints' speed limits, rad/s at the link
    sigma: watch.SigmaTrace          # σ_min along q*(t), the controller's model

    @property
    def peak_speed(self) -> np.ndarray:
        """What q*(t) asks of each joint, rad/s (Plan.peak_speed)."""
        return self.design.plan.peak_speed

    @property
    def speed_ratio(self) -> float:
        """The largest peak speed over its joint's limit (above 1: the drive cannot follow)."""
        return float(np.max(self.peak_speed / self.limit))

    @property
    def warnings(self) -> list[dict]:
        """The singularity warnings q*(t) itself gives (watch.py)."""
        return watch.warnings(self.sigma, self.exp.threshold)


@dataclass(frozen=True, eq=False)
class Simulation(JointSimulation):
    """joint-track's (t, q, metrics, result, us_per_step) and the tip against the path."""

    x: np.ndarray                    # (N, 3) the simulated tip, m
    x_ref: np.ndarray                # (N, 3) x*(t)
    force: np.ndarray | None = None  # impedance: the wall's normal force on the tip at every step, N
    depth: np.ndarray | None = None  # impedance: how deep the tip is in the wall, m (< 0: off it)


def analyse(exp: TaskTrack) -> Analysis:
    exp, design = resolve(exp)
    ref = design.plan
    model = controller_robot(exp.robot, float(exp.l1_error))
    return Analysis(exp, design, speed_limits(exp.robot), watch.trace(model, ref.t, ref.q))


def simulation(a: Analysis, *raw) -> Simulation:
    """The run as the page draws it; raw: run_job's tuple (or its items), or nothing (run here)."""
    if len(raw) == 1 and isinstance(raw[0], tuple):
        raw = raw[0]
    res, m, us = raw if raw else run_job(a.exp, a.design)
    X = tip(a.exp.robot, res.q)[0]
    wall = a.design.wall
    force = None if wall is None else contact_force(a.exp.robot, wall, res.q, res.qd)
    return Simulation(res.t, res.q, m, res, us, X, a.design.path.sample(res.t)[0], force,
                      None if wall is None else wall.depth(X))


_TEXTS = ("scheme", "path", "joint_law", "mode", "aspect", "x_from", "x_to", "orientation")


def from_lesson(lesson, values: dict[str, float]) -> TaskTrack:
    """The lesson's request at these slider values (SI): scenario.fixed, then the values;
    scenario.controller is the scheme, scenario.reference the path, start_pose/target_pose A/B."""
    sc = lesson.scenario
    kw = scenario_values(lesson, values, _TEXTS, PARAMS)
    kw.setdefault("scheme", getattr(sc, "controller", "igm"))
    kw.setdefault("path", getattr(sc, "reference", "line"))
    for field, name in (("start_pose", "x_from"), ("target_pose", "x_to")):
        value = getattr(sc, field, None)
        if value is not None:
            kw.setdefault(name, value if isinstance(value, str) else tuple(float(x) for x in value))
    if getattr(sc, "duration", None):
        kw.setdefault("duration", sc.duration)
    if "x_from" not in kw or "x_to" not in kw:
        raise ParamError("task-track needs A and B: scenario.start_pose and scenario.target_pose")
    return TaskTrack(robot=load_robot(lesson.robot), **kw)


def values_of(a: Analysis) -> dict[str, float]:
    """The slider-nameable values the analysis ran with (per-joint values: joint 1's; a value the
    scheme does not use, left unset: none)."""
    out = {}
    for name in PARAMS:
        v = getattr(a.exp, name)
        out[name] = None if v is None else float(np.ravel(v)[0] if name in PER_JOINT else v)
    out.update(scheme=a.exp.scheme, path=a.exp.path, joint_law=a.exp.joint_law, mode=a.exp.mode,
               aspect=a.exp.aspect)
    return out


def _sim(key: str, f=float):
    return lambda a, s: None if s is None or s.metrics.get(key) is None else float(f(s.metrics[key]))


def _speed(which: str, k: int | None = None):
    def get(a, s):
        if s is None:
            return None
        v = s.metrics["peak_joint_speed"][which]
        return None if k is not None and k >= len(v) else float(max(v) if k is None else v[k])
    return get


def _contact(key: str):
    return lambda a, s: None if s is None or "contact_force" not in s.metrics else float(s.metrics["contact_force"][key])


def _impact_ratio(a, s):
    if s is None or "contact_force" not in s.metrics or s.metrics["contact_force"]["final"] <= 0:
        return None
    f = s.metrics["contact_force"]
    return float(f["peak"] / f["final"])


def _rest_force(a):
    from app.experiments.task_track.contact import equilibrium
    from app.experiments.task_track.feedback import plane

    wall = a.design.wall
    return None if wall is None else equilibrium(wall, a.exp.Kp_x, a.design.path.B, plane(a.exp.robot))[1]


PER_JOINT_QUANTITIES = tuple(q for k in range(6) for q in (
    Quantity(f"peak_reference_speed_j{k + 1}", f"peak speed q*(t) asks of joint {k + 1}", "rad/s", "linear",
             lambda a, s, k=k: float(a.peak_speed[k]) if k < a.peak_speed.size else None),
    Quantity(f"joint_speed_limit_j{k + 1}", f"joint {k + 1}'s speed limit (no-load speed at v_max)", "rad/s",
             "linear", lambda a, s, k=k: float(a.limit[k]) if k < a.limit.size else None),
    Quantity(f"peak_joint_speed_j{k + 1}", f"peak simulated speed of joint {k + 1}", "rad/s", "sim",
             _speed("simulated", k)),
))

QUANTITIES: dict[str, Quantity] = {q.name: q for q in PER_JOINT_QUANTITIES + (
    Quantity("peak_reference_speed", "largest joint speed q*(t) asks for", "rad/s", "linear",
             lambda a, s: float(np.max(a.peak_speed))),
    Quantity("speed_ratio", "largest peak reference speed over its joint's limit", "", "linear",
             lambda a, s: a.speed_ratio),
    Quantity("min_sigma_reference", "least σ_min of J along q*(t)", "", "linear",
             lambda a, s: a.sigma.least[0]),
    Quantity("reference_warnings", "singularity warnings along q*(t)", "", "linear",
             lambda a, s: float(len(a.warnings))),
    Quantity("max_path_error", "largest |x* − x| of the tip", "m", "sim", _sim("max_path_error")),
    Quantity("final_error", "|x* − x| of the tip at the end", "m", "sim", _sim("final_error")),
    Quantity("max_off_path", "largest distance of the tip from the path", "m", "sim", _sim("max_off_path")),
    Quantity("max_orientation_error", "largest angle between the held orientation and the tip's (PUMA)", "rad",
             "sim", _sim("max_orientation_error")),
    Quantity("peak_joint_speed", "largest simulated joint speed", "rad/s", "sim", _speed("simulated")),
    Quantity("saturated", "the drive saturated (1) or not (0)", "", "sim", _sim("saturated")),
    Quantity("saturated_fraction", "fraction of the run with some drive saturated", "", "sim",
             _sim("saturated_fraction")),
    Quantity("min_sigma", "least σ_min of J along the simulated run", "", "sim", _sim("min_sigma")),
    Quantity("warnings", "singularity warnings along the simulated run", "", "sim", _sim("warnings", len)),
    Quantity("max_joint_error", "largest |q* − q| of the worst joint", "rad", "sim", _sim("max_joint_error", max)),
    Quantity("us_per_step", "controller cost per control step", "µs", "sim",
             lambda a, s: None if s is None else float(s.us_per_step)),
    Quantity("predicted_sag", "transpose scheme without ĝ: |K_px⁻¹ J⁻ᵀ g| at B", "m", "linear",
             lambda a, s: float(np.linalg.norm(sag(a.exp, a.design))) if a.exp.Kp_x is not None else None),
    Quantity("predicted_lag", "K_dx v_peak / K_px, the lag of a tip damped on ẋ", "m", "linear",
             lambda a, s: lag(a.exp, a.design) if a.exp.Kp_x is not None else None),
    Quantity("contact_force_peak", "largest force of the wall on the tip", "N", "sim", _contact("peak")),
    Quantity("contact_force_final", "the wall's force on the tip at the end", "N", "sim", _contact("final")),
    Quantity("contact_force_predicted", "the wall's force at rest, springs in series", "N", "linear",
             lambda a, s: _rest_force(a)),
    Quantity("impact_ratio", "peak over final contact force", "", "sim", _impact_ratio),
    Quantity("contacts", "how many times the tip touched the wall", "", "sim", _sim("contacts")),
)}

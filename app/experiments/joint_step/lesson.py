"""A lesson's joint-step at slider values: the request the page computes, and back."""
from __future__ import annotations

import dataclasses
import functools

from app.experiments.joint_step.design import with_gear
from app.experiments.joint_step.spec import JOINT_STEP_PARAMS, JointStep
from app.params import ParamError
from app.physics.robot import Robot, load_robot


@functools.lru_cache(maxsize=64)
def _geared(robot_name: str, joint: int, r: float) -> Robot:
    return with_gear(load_robot(robot_name), joint, r)


_FIELDS = {f.name for f in dataclasses.fields(JointStep)}


def from_lesson(lesson, values: dict[str, float]) -> JointStep:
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


def lesson_choice(lesson, name: str):
    return next(c for c in lesson.choices if c.name == name)


def values_of(a) -> dict[str, float | str]:
    """The slider-nameable values the analysis ran with (resolved: every default filled), and the
    choices' texts (the anti-windup), so that an exercise may hold a choice too."""
    out = {name: getattr(a.exp, name) for name in JOINT_STEP_PARAMS if name in _FIELDS}
    out["r"] = a.actuator.r
    return {**{k: float(v) for k, v in out.items() if v is not None}, "antiwindup": a.exp.antiwindup}

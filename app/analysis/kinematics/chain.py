"""Small readers of a pinocchio model shared by the closed forms: joint axes, the end-effector
frame's placement, angles modulo 2π."""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from app.analysis.kinematics.reasons import KinematicsError

_AXES = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0),
         "JointModelRZ": (0.0, 0.0, 1.0)}


def revolute_axis(model: pin.Model, j: int) -> np.ndarray:
    """The unit axis of revolute joint j in its own frame; KinematicsError for another kind."""
    joint = model.joints[j]
    name = joint.shortname()
    if name in _AXES:
        return np.array(_AXES[name])
    if name == "JointModelRevoluteUnaligned":
        return np.asarray(joint.extract().axis, dtype=float).copy()
    raise KinematicsError(f"joint '{model.names[j]}' is a {name}, not a revolute joint")


def ee_placement(model: pin.Model, ee_frame: str) -> tuple[int, pin.SE3]:
    """(the joint that carries ee_frame, the frame's placement in that joint's frame)."""
    frame = model.frames[model.getFrameId(ee_frame)]
    return frame.parentJoint, pin.SE3(frame.placement)


def wrap(angle: float) -> float:
    """The angle in (−π, π]."""
    a = math.remainder(angle, 2 * math.pi)
    return math.pi if a == -math.pi else a

"""arm-pose, the experiment of chapter II.1: the arm held at joint values q, what its kinematics
says there — the end effector's pose, the Jacobian's singular values, the manipulability, the
singularity by kind — and, for a target point B, every solution of the inverse geometric model
with its aspect, or why B cannot be reached. Nothing moves: no simulation.

This module: what the experiment accepts and the request itself, ArmPose.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from app.analysis.kinematics import THRESHOLD
from app.params import ParamSpec
from app.physics.robot import Robot, load_robot

__all__ = ["CONTROLLERS", "JOINTS", "PARAMS", "REFERENCES", "ArmPose", "load"]

CONTROLLERS = ("none",)          # no loop runs: the arm is held where its joints are set
REFERENCES = ("pose",)
JOINTS = tuple(f"q{k}" for k in range(1, 7))

PARAMS: dict[str, ParamSpec] = {p.name: p for p in (
    *(ParamSpec(name, -2 * math.pi, 2 * math.pi, "rad", f"joint {name[1:]}'s value (within its limits)")
      for name in JOINTS),
    ParamSpec("target_x", -3.0, 3.0, "m", "B's world x, in place of the scenario's target's"),
    ParamSpec("target_y", -3.0, 3.0, "m", "B's world y, in place of the scenario's target's"),
    ParamSpec("target_z", -3.0, 3.0, "m", "B's world z, in place of the scenario's target's"),
    ParamSpec("threshold", 1e-4, 0.5, "", "σ_min below which a pose is singular (m/rad; PUMA mixed m/rad, rad/rad)"),
)}

Point = tuple[float, ...]


@dataclass(frozen=True)
class ArmPose:
    robot: Robot                          # the robot file's robot
    q: tuple[float, ...] | None = None    # the joint values, rad (None: the home pose)
    target: str | Point | None = None     # B: a pose name (its end-effector position) or x, y, z (m, world)
    target_x: float | None = None         # B's world x, y, z in place of target's
    target_y: float | None = None
    target_z: float | None = None
    # the PUMA's B is a pose: its position, and the rotation the tip has at these joint values
    # (None: at q, so that B follows the tip's own rotation)
    target_rotation_q: tuple[float, ...] | None = None
    threshold: float = THRESHOLD


def load(robot: str, **kw) -> ArmPose:
    return ArmPose(robot=load_robot(robot), **kw)

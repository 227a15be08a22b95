"""What the controller believes and what the motors can do.

The controller's geometric model: the robot with `l1_error` added to link 1's length, link 1
being the body from joint 1 to joint 2 (joint 2's placement in joint 1's frame is stretched
along itself): planar2r's l1 (0.5 m, along the arm at q1), the PUMA's shoulder height d1
(0.672 m, along the world z). Its closed forms are then read from that model as from any other
(app.analysis.kinematics.geometry_of; for the planar arm the same as geometry.perturbed), and its
pinocchio Jacobian is the controller's J. With the same joint angles the controller's tip and the
arm's differ by exactly l1_error along link 1: the IGM of the wrong model sends the real tip that
far from x*, in that direction, whatever the joint loops do. (A Robot travels to a worker as
its file: the controller's robot is made where it is used, from the request's l1_error.)

The joint speed limit: the motor's no-load speed at full voltage, where the back-emf and the
viscous friction take all of v_max (K_m i = B_m θ̇_m, v_max = R i + K_b θ̇_m), brought to the link:
    q̇_max = r θ̇_m,max = r K_m v_max / (R B_eff),   B_eff = B_m + K_b K_m / R
(planar2r 3.42 and 18.1 rad/s; PUMA joint 2 1.59 rad/s). Any load torque lowers it. In voltage
mode the simulated drive enforces it (the voltage saturates at ±v_max); in torque mode the ideal
drive limits the torque only, and the limit is what the motors named in the robot file could do.
"""
from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np
import pinocchio as pin

from app.physics.robot import Robot


@functools.lru_cache(maxsize=32)
def controller_robot(robot: Robot, l1_error: float) -> Robot:
    """The robot as the controller's geometric model has it (the same robot for l1_error = 0)."""
    if l1_error == 0.0:
        return robot
    model = robot.model.copy()
    link = model.jointPlacements[2]
    length = float(np.linalg.norm(link.translation))
    model.jointPlacements[2] = pin.SE3(link.rotation.copy(), link.translation * (1 + l1_error / length))
    return replace(robot, model=model)


def speed_limits(robot: Robot) -> np.ndarray:
    """q̇_max of every joint at the link (rad/s): r K_m v_max / (R B_eff)."""
    return np.array([a.r * a.Km * a.v_max / (a.R * a.B_eff) for a in robot.actuators])

"""Forward kinematics and the differential quantities of the end-effector frame at q.

J(q) is pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian: 6 × n, rows [ẋ, ẏ, ż, ω_x, ω_y, ω_z],
the velocity of the end effector's origin and its angular velocity, both in world axes.
The "task" rows are the ones the arm can move (its geometry's `task`): all six for the PUMA, the
two in-plane translational rows for a planar 2R arm (for planar2r ẏ and ż; the rows ẋ, ω_y, ω_z
are identically zero and ω_x = q̇1 + q̇2 is not a position). Singular values and the
manipulability √det(J_t J_tᵀ) are those of the task rows J_t, so that w = Π σ_i.
"""
from __future__ import annotations

import math

import numpy as np

from app.analysis.kinematics.structure import geometry_of


def ee_pose(robot, q) -> tuple[np.ndarray, np.ndarray]:
    """(x, R): world position (m) and 3 × 3 rotation of the end-effector frame."""
    return robot.ee_pose(q)


def jacobian(robot, q) -> np.ndarray:
    return robot.jacobian(q)


def task_jacobian(robot, q) -> np.ndarray:
    return geometry_of(robot).task_jacobian(jacobian(robot, q))


def singular_values(robot, q) -> np.ndarray:
    """σ of the task rows, largest first."""
    return np.linalg.svd(task_jacobian(robot, q), compute_uv=False)


def manipulability(robot, q) -> float:
    """w = √det(J_t J_tᵀ) over the task rows."""
    return _volume(task_jacobian(robot, q))


def translational_manipulability(robot, q) -> float:
    """√det(J_v J_vᵀ) over the translational rows the arm can move (planar: = manipulability)."""
    return _volume(geometry_of(robot).translational_jacobian(jacobian(robot, q)))


def _volume(J: np.ndarray) -> float:
    return math.sqrt(max(float(np.linalg.det(J @ J.T)), 0.0))

"""A wall the end effector can push against: a plane, a spring and a damper normal to it.

The wall is the half-space n·(x − p0) < 0 (n the unit normal pointing out of it, into free
space). Where the tip is inside by the depth δ = n·(p0 − x) > 0, the wall pushes it out with
    F = n · max(0, K_e δ − B_e n·ẋ)       (N, world)
and never pulls (the max: a damper that would pull on a tip leaving the wall lets go instead).
There is no friction along the wall. On the arm, F acts at the end-effector frame's origin:
joint torques J_vᵀ F, given to the simulator as its disturbance d = −J_vᵀ F (a positive d opposes
positive motion).

Integration: the simulator's step is explicit for this force. With a tip of effective mass m
against K_e the contact oscillates at √(K_e/m); the step h must resolve it (h √(K_e/m) ≪ 2):
`resolved(h, m)` says whether it does (below 0.5; task-track refuses a wall that is not).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin


@dataclass(frozen=True)
class Wall:
    point: np.ndarray        # p0, a point of the wall's face, m (world)
    normal: np.ndarray       # n, unit, out of the wall
    stiffness: float         # K_e, N/m
    damping: float = 0.0     # B_e, N·s/m

    def depth(self, X: np.ndarray) -> np.ndarray:
        """δ = n·(p0 − x) of each point of X (…, 3): > 0 inside the wall."""
        return (self.point - np.asarray(X, float)) @ self.normal

    def force(self, x: np.ndarray, xd: np.ndarray) -> np.ndarray:
        """The wall's force on a tip at x with velocity ẋ (N, world)."""
        d = float(self.depth(x))
        if d <= 0.0:
            return np.zeros(3)
        return self.normal * max(0.0, self.stiffness * d - self.damping * float(self.normal @ xd))

    def forces(self, X: np.ndarray, Xd: np.ndarray) -> np.ndarray:
        """The signed normal force (N, ≥ 0) at every row of X, Ẋ."""
        d = self.depth(X)
        f = self.stiffness * d - self.damping * (np.asarray(Xd, float) @ self.normal)
        return np.where(d > 0.0, np.maximum(f, 0.0), 0.0)

    def resolved(self, h: float, mass: float) -> bool:
        return h * math.sqrt(self.stiffness / mass) < 0.5


class WallDisturbance:
    """The simulator's disturbance(t, q, q̇, q*) of a wall on the robot's end effector."""

    def __init__(self, robot, wall: Wall) -> None:
        self.model = robot.model.copy()
        self.data = self.model.createData()
        self.fid = self.model.getFrameId(robot.ee_frame)
        self.wall = wall

    def __call__(self, t: float, q: np.ndarray, qd: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
        pin.forwardKinematics(self.model, self.data, q)
        x = pin.updateFramePlacement(self.model, self.data, self.fid).translation
        if self.wall.depth(x) <= 0.0:
            return np.zeros_like(q)
        J = pin.computeFrameJacobian(self.model, self.data, q, self.fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        return -(J.T @ self.wall.force(x, J @ qd))

    def tip(self, Q: np.ndarray, Qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The tip's positions and velocities (N, 3) along a run."""
        X, Xd = np.zeros((len(Q), 3)), np.zeros((len(Q), 3))
        for k, (q, qd) in enumerate(zip(Q, Qd)):
            J = pin.computeFrameJacobian(self.model, self.data, q, self.fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            X[k], Xd[k] = self.data.oMf[self.fid].translation, J @ qd
        return X, Xd

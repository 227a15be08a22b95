"""What the theory of the feedback schemes predicts for a resolved task-track request, before (or
beside) the simulation; the pages set these numbers next to what the run did.

- sag: the transpose scheme without ĝ rests where Jᵀ K_px e = g(q): e = K_px⁻¹ J⁻ᵀ g, at B;
- lag: F = K_px e − K_dx ẋ damps the tip's velocity, not the error's: moving steadily at ẋ the tip
  trails x* by e = K_px⁻¹ K_dx ẋ, so by about K_dx v_peak / K_px at the path's peak speed
  v_peak = 15/8 · length / T_move (isotropic gains; the arm's inertia adds to it);
- inertia_along: σ_min of J and the largest eigenvalue of the operational-space inertia
  M = J⁻ᵀ D J⁻¹ (and of the damped M̂ = J⁺ᵀ D J⁺) along q*(t), the controller's models;
- step_poses: the two poses of the tip-step comparison, A and A pushed out nearly to the reach
  (planar; the PUMA: where σ_min along x*(t) is least), each with the direction towards the
  shoulder (a step along the arm);
- tip_omega: the linear model's ω = √(K_px uᵀΛ⁻¹u) of a small tip motion along u (1/(uᵀΛ⁻¹u) the
  inertia a force along u meets, Λ⁻¹ = J D⁻¹ Jᵀ: exact when u is an eigenvector of Λ).
"""
from __future__ import annotations

import numpy as np

from app.analysis.kinematics import Planar2RGeometry, geometry_of
from app.control.cartesian import TaskFrame, damped_inverse
from app.control.multivariable import RigidModel
from app.experiments.task_track.feedback import plane
from app.experiments.task_track.model import controller_robot

REACH = 0.98          # the second pose of the tip-step comparison: this fraction of the reach


def sag(exp, design) -> np.ndarray:
    """K_px⁻¹ J_t⁻ᵀ g at the IGM of B (task coordinates, m)."""
    robot = exp.robot.variant()
    q = design.plan.q[-1]
    J = TaskFrame(robot, plane(robot)).jacobian(q)[0]
    return np.linalg.solve(J.T, robot.gravity(q)) / np.asarray(exp.Kp_x, float)


def lag(exp, design) -> float:
    """K_dx v_peak / K_px (m), the gains' first axis."""
    v_peak = 15 / 8 * design.path.length / exp.T_move
    return float(np.ravel(exp.Kd_x)[0] * v_peak / np.ravel(exp.Kp_x)[0])


def inertia_along(exp, design, rows: int = 200) -> dict[str, np.ndarray]:
    """t, σ_min, λ_max(M) and λ_max(M̂) (damped by exp.damping) along q*(t)."""
    plan = design.plan
    every = max(1, len(plan.t) // rows)
    idx = np.unique(np.append(np.arange(0, len(plan.t), every), len(plan.t) - 1))
    geometric = controller_robot(exp.robot, float(exp.l1_error))
    frame, arm = TaskFrame(geometric, plane(exp.robot), plan.rotation), RigidModel(exp.robot.variant())
    sigma, exact, damped = [], [], []
    for i in idx:
        q = plan.q[i]
        J = frame.jacobian(q)[0]
        D = arm.mass(q)
        sigma.append(np.linalg.svd(J, compute_uv=False)[-1])
        for out, lam in ((exact, 0.0), (damped, float(exp.damping))):
            Jinv = damped_inverse(J, lam)
            out.append(np.linalg.eigvalsh(Jinv.T @ D @ Jinv)[-1])
    return {"t": plan.t[idx], "sigma": np.array(sigma), "exact": np.array(exact), "damped": np.array(damped)}


def step_poses(exp, design, sigma_trace) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, the tip's point, the unit direction towards the shoulder) of the two poses compared:
    A, and for a planar arm A's direction pushed out to 98 % of the reach (the arm nearly
    stretched), for the PUMA the point of x*(t) where σ_min is least (B if that is A)."""
    geom = geometry_of(exp.robot)
    shoulder = geom.shoulder
    A = np.asarray(exp.x_from, float)
    if isinstance(geom, Planar2RGeometry):
        d = (A - shoulder) / np.linalg.norm(A - shoulder)
        P, name = shoulder + REACH * geom.radii()[1] * d, f"{round(100 * REACH)} % of the reach"
    else:
        P = design.path.sample(np.array([sigma_trace.least[1]]))[0][0]
        name = "where σ_min is least"
        if np.linalg.norm(P - A) < 1e-3:
            P, name = np.asarray(exp.x_to, float), "B"
    out = []
    for label, X in (("A", A), (name, P)):
        u = shoulder - X
        out.append((label, X, u / np.linalg.norm(u)))
    return out


def tip_omega(robot, q, u: np.ndarray, K: float) -> float:
    """√(K uᵀΛ⁻¹u) for a step along the world direction u at q."""
    E = plane(robot)
    u_t = E @ u if E is not None else np.concatenate([u, np.zeros(3)])
    J = TaskFrame(robot, E).jacobian(np.asarray(q, float))[0]
    D = RigidModel(robot).mass(np.asarray(q, float))
    return float(np.sqrt(K * (u_t @ J @ np.linalg.solve(D, J.T) @ u_t)))

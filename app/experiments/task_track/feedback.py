"""The feedback schemes of task-track (II.2.2 on): their parameters checked and their defaults
filled, the law built, the wall placed.

Defaults:
- inverse-jacobian: the joint loops' K_p, K_d are joint-track's torque-mode PD gains (the chapter I
  rule, ω_n = max(30 rad/s, B_eff/J_eff), ζ = 1 on the worst-case J_eff);
- transpose-jacobian, impedance: per task axis i, K_px,i = Λ_ii ω², K_dx,i = 2 Λ_ii ω (ω = 20 rad/s,
  ζ = 1 on the diagonal of the operational-space inertia Λ = (J D⁻¹ Jᵀ)⁻¹ at A, the arm's nominal
  model with its rotors); the course's K_p, K_d at the tip, in N/m and N·s/m;
- cartesian-fl: ω_n = 20 rad/s, ζ = 1 on every task axis; the model refreshed every control period;
- impedance: the wall across the path (normal along B − A, facing A) at 3/4 of the way from A to
  B, K_e = 10⁴ N/m, B_e = 20 N·s/m.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from app.analysis.kinematics import Planar2RGeometry, geometry_of
from app.control.cartesian import CartesianFL, Impedance, InverseJacobian, TaskFrame, TaskReference, \
    TransposeJacobian
from app.experiments.task_track.spec import FEEDBACK, PARAMS, TaskTrack
from app.params import ParamError
from app.physics.contact import Wall

OMEGA_X = 20.0          # rad/s: the default tip gains' natural frequency at A
CHECKED = ("damping", "gravity_comp", "stiffness", "wall_damping")


def plane(robot) -> np.ndarray | None:
    """E = [e1ᵀ; e2ᵀ], the planar arm's task axes (None for the PUMA)."""
    geom = geometry_of(robot)
    return np.vstack([geom.e1, geom.e2]) if isinstance(geom, Planar2RGeometry) else None


def task_size(robot) -> int:
    return 2 if plane(robot) is not None else 6


def task_inertia(robot, q) -> np.ndarray:
    """Λ(q) = (J_t D⁻¹ J_tᵀ)⁻¹, the tip's operational-space inertia (the nominal arm, rotors in)."""
    from app.control.multivariable import RigidModel

    J = TaskFrame(robot, plane(robot)).jacobian(np.asarray(q, float))[0]
    D = RigidModel(robot).mass(np.asarray(q, float))
    return np.linalg.inv(J @ np.linalg.solve(D, J.T))


def per_axis(name: str, value, m: int) -> tuple[float, ...]:
    """One value for every task axis, or exactly m of them, each checked against PARAMS[name]."""
    vals = (value,) if np.isscalar(value) else tuple(value)
    if len(vals) not in (1, m):
        raise ParamError(f"{name} needs 1 value or {m} (one per task axis), got {len(vals)}")
    return tuple(PARAMS[name].check(float(v)) for v in vals) * (m if len(vals) == 1 else 1)


def resolve_feedback(exp: TaskTrack, q_start: np.ndarray) -> TaskTrack:
    """The feedback scheme's own values checked and filled (the joint gains are design.py's)."""
    robot, m = exp.robot, task_size(exp.robot)
    for name in CHECKED:
        PARAMS[name].check(float(getattr(exp, name)))
    if exp.gravity_comp not in (0, 1):
        raise ParamError(f"gravity_comp = {exp.gravity_comp:g}: allowed 0 (no ĝ) or 1 (ĝ(q) added)")
    kw, inertia = {}, None
    if exp.scheme in ("transpose-jacobian", "impedance"):
        inertia = task_inertia(robot.variant(), q_start)
        lam = np.diag(inertia)
        for name, default in (("Kp_x", lam * OMEGA_X**2), ("Kd_x", 2.0 * lam * OMEGA_X)):
            value = getattr(exp, name)
            kw[name] = per_axis(name, tuple(default) if value is None else value, m)
    if exp.scheme == "cartesian-fl":
        kw["wn"], kw["zeta"] = per_axis("wn", exp.wn, m), per_axis("zeta", exp.zeta, m)
        period = exp.period if exp.model_period is None else PARAMS["model_period"].check(float(exp.model_period))
        n = round(period / exp.period)
        if n < 1 or abs(n * exp.period - period) > 1e-9 * period:
            raise ParamError(f"model_period = {period:g} s must be a whole multiple of the control period "
                             f"{exp.period:g} s")
        kw["model_period"] = n * exp.period
    if exp.scheme == "impedance":
        length = float(np.linalg.norm(np.asarray(exp.x_to) - np.asarray(exp.x_from)))
        kw["wall"] = 0.75 * length if exp.wall is None else PARAMS["wall"].check(float(exp.wall))
    exp = replace(exp, **kw)
    if exp.scheme == "impedance":
        _check_resolved(exp, inertia)
    return exp


def _check_resolved(exp: TaskTrack, lam: np.ndarray) -> None:
    """Refuse a wall too stiff for the step: the lightest direction of the tip's inertia at A
    (lam, the task inertia there) against K_e must oscillate slowly enough for dt
    (app.physics.contact.Wall.resolved)."""
    k = 2 if plane(exp.robot) is not None else 3
    mass = float(np.linalg.eigvalsh(lam[:k, :k])[0])
    wall = wall_of(exp)
    if not wall.resolved(exp.dt, mass):
        period = 2 * np.pi * np.sqrt(mass / wall.stiffness)
        raise ParamError(f"stiffness = {wall.stiffness:g} N/m is too stiff for dt = {exp.dt:g} s: against the tip's "
                         f"lightest inertia at A ({mass:.3g} kg) the contact rings with a period of {period:.3g} s, "
                         f"which the step cannot follow; lower the stiffness or dt")


def wall_of(exp: TaskTrack) -> Wall | None:
    """The impedance run's wall: across the path at `wall` from A along A → B."""
    if exp.scheme != "impedance":
        return None
    A, B = np.asarray(exp.x_from, float), np.asarray(exp.x_to, float)
    d = (B - A) / np.linalg.norm(B - A)
    return Wall(A + exp.wall * d, -d, float(exp.stiffness), float(exp.wall_damping))


def make_law(exp: TaskTrack, design, geometric_model):
    """The scheme's law on the controller's geometric model (the tip it measures) and the robot
    file's dynamic model, following the path sampled at the control samples."""
    frame = TaskFrame(geometric_model, plane(exp.robot), design.plan.rotation)
    n_ctrl = int(round(exp.duration / exp.period)) + 1
    reference = TaskReference(frame, *design.path.sample(np.arange(n_ctrl) * exp.period))
    model, gc = exp.robot.variant(), bool(exp.gravity_comp)
    if exp.scheme == "inverse-jacobian":
        return InverseJacobian(exp.period, frame, reference, model, exp.Kp, exp.Kd, exp.damping, gc)
    if exp.scheme == "transpose-jacobian":
        return TransposeJacobian(exp.period, frame, reference, model, exp.Kp_x, exp.Kd_x, gc)
    if exp.scheme == "impedance":
        return Impedance(exp.period, frame, reference, model, exp.Kp_x, exp.Kd_x, gc)
    if exp.scheme == "cartesian-fl":
        return CartesianFL(exp.period, frame, reference, model, exp.wn, exp.zeta, exp.damping,
                           round(exp.model_period / exp.period))
    raise ValueError(f"{exp.scheme} is not one of the feedback schemes {FEEDBACK}")

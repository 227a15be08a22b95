"""Resolving a joint-step request: the default gains (ζ = 1 rule), the state-space designs, the
loop of every joint, the checked step, and the load where the motion ends."""
from __future__ import annotations

from dataclasses import replace
import math

import numpy as np

from app.analysis import linear
from app.control.state_space import joint_state_space, lqr_gains, place_gains
from app.experiments.joint_step.spec import (ACTUATOR_FIELDS, ANTIWINDUP, CONTROLLERS, OBSERVER_MODELS, PREFILTER, REFERENCES,
                                             STATE_SPACE, JointStep)
from app.params import ParamError
from app.physics.robot import Robot


def default_gains(actuator, J_eff: float, controller: str) -> tuple[float, float, float]:
    """The rule the defaults follow: ω_n = max(30 rad/s, B_eff/J_eff), ζ = 1, and for PID an
    integral corner five times below ω_n (well inside the Routh bound K_i < 2 ζ ω_n K_p)."""
    wn = max(30.0, actuator.B_eff / J_eff)
    Kp = wn**2 * J_eff * actuator.R / actuator.Km
    Kd = critical_kd(actuator, J_eff, Kp)
    Ki = Kp * wn / 5 if controller.startswith("pid") else 0.0
    return Kp, Kd, Ki


def critical_kd(actuator, J_eff: float, Kp: float) -> float:
    """K_d for ζ = 1 (0 when K_p = 0 or when B_eff alone overdamps)."""
    return linear.kd_for_critical_damping(actuator, J_eff, Kp).value if Kp > 0 else 0.0


def desired_poles(wn: float, zeta: float) -> np.ndarray:
    """The pair s² + 2ζω_n s + ω_n² = 0 (a double pole at ζ = 1)."""
    if zeta >= 1:
        root = wn * math.sqrt(zeta**2 - 1)
        return np.array([-zeta * wn + root, -zeta * wn - root])
    w = wn * math.sqrt(1 - zeta**2)
    return np.array([complex(-zeta * wn, w), complex(-zeta * wn, -w)])


def joint_model(act, J_eff: float):
    return joint_state_space(J_eff, act.B_eff, act.Km / act.R)


def state_gains(exp: "JointStep", act, J_eff: float, stepped: bool) -> tuple[float, float]:
    """K = [K₁, K₂] of the state feedback on the reduced joint model x = [θ, θ̇]: by pole placement
    at (ω_n, ζ) (the default rule's ω_n for the holding joints), or by LQR on the stepped joint."""
    sys = joint_model(act, J_eff)
    if stepped and exp.controller == "lqr":
        K = lqr_gains(sys, np.diag([exp.Q_theta, exp.Q_omega]), np.array([[exp.R_u]]))
    else:
        wn = max(30.0, act.B_eff / J_eff)
        if stepped and exp.wn_des is not None:
            wn = exp.wn_des
        K = place_gains(sys, desired_poles(wn, exp.zeta_des if stepped else 1.0))
    return float(K[0]), float(K[1])


def with_actuator(robot: Robot, joint: int, **fields) -> Robot:
    """The robot with some actuator fields of one joint changed (e.g. r, v_max)."""
    acts = list(robot.actuators)
    acts[joint] = replace(acts[joint], **fields)
    return robot.with_actuators(tuple(acts))


def with_gear(robot: Robot, joint: int, r: float) -> Robot:
    return with_actuator(robot, joint, r=r)


def _design_inertia(robot: Robot, k: int) -> float:
    return robot.j_eff_range(k).worst


def resolve(exp: JointStep) -> tuple[JointStep, list[linear.JointLoop]]:
    """Fill every default, validate the step against the joint limits, and return the loop of
    each joint (the stepped one first-class, the others holding)."""
    robot = exp.robot
    if not 0 <= exp.joint < robot.nq:
        raise ParamError(f"joint {exp.joint + 1} does not exist: {robot.name} has joints 1 … {robot.nq}")
    if exp.controller not in CONTROLLERS:
        raise ParamError(f"unknown controller {exp.controller!r}; allowed: {', '.join(CONTROLLERS)}")
    if exp.reference not in REFERENCES:
        raise ParamError(f"unknown reference {exp.reference!r}; allowed: {', '.join(REFERENCES)}")
    if exp.antiwindup not in ANTIWINDUP:
        raise ParamError(f"unknown antiwindup {exp.antiwindup!r}; allowed: {', '.join(ANTIWINDUP)}")
    if exp.prefilter not in PREFILTER:
        raise ParamError(f"unknown prefilter {exp.prefilter!r}; allowed: {', '.join(PREFILTER)}")
    if exp.prefilter == "on" and exp.reference != "step":
        raise ParamError(f"the prefilter filters a step reference, not {exp.reference!r}")
    if exp.observer_model not in OBSERVER_MODELS:
        raise ParamError(f"unknown observer_model {exp.observer_model!r}; allowed: {', '.join(OBSERVER_MODELS)}")
    changed = {f: getattr(exp, f) for f in ACTUATOR_FIELDS + ("v_max",) if getattr(exp, f) is not None}
    if changed:
        robot = with_actuator(robot, exp.joint, **changed)
        exp = replace(exp, robot=robot)
    if exp.reference == "pose":
        if exp.target_pose not in robot.poses:
            raise ParamError(f"reference 'pose' needs target_pose, one of {', '.join(robot.poses)}; got {exp.target_pose!r}")
        a = robot.actuators[exp.joint]
        exp = replace(exp, step=float(robot.poses[exp.target_pose][exp.joint] - robot.q_home()[exp.joint]) / a.r)
    pid = exp.controller.startswith("pid")
    structure = CONTROLLERS[exp.controller][1]
    loops = []
    for k, act in enumerate(robot.actuators):
        J = exp.J_eff if (k == exp.joint and exp.J_eff is not None) else _design_inertia(robot, k)
        Kp, Kd, Ki = default_gains(act, J, exp.controller)
        if k == exp.joint:
            Kp = Kp if exp.Kp is None else exp.Kp
            Kd = critical_kd(act, J, Kp) if exp.Kd is None else exp.Kd
            if exp.controller == "p":
                Kd = 0.0
            if pid:
                wn = math.sqrt(Kp * act.Km / (act.R * J)) if Kp > 0 else 0.0
                Ki = Kp * wn / 5 if exp.Ki is None else exp.Ki
            else:
                Ki = 0.0
        if exp.controller in STATE_SPACE:
            Kp, Kd = state_gains(exp, act, J, stepped=(k == exp.joint))
        tau = exp.tau if (k == exp.joint and structure in ("pd", "pid_error")) else 0.0
        loops.append(linear.JointLoop(actuator=act, J_eff=J, Kp=Kp, Kd=Kd, Ki=Ki, structure=structure, tau=tau))
    k = exp.joint
    act = robot.actuators[k]
    step = exp.step
    if step is None:
        step = 0.8 * act.v_max / loops[k].Kp if loops[k].Kp > 0 else 1.0
        step = min(step, 0.2 / act.r)  # at most 0.2 rad at the link
    q0 = robot.q_home()
    q1k = q0[k] + act.r * step
    lo, hi = robot.q_lower[k], robot.q_upper[k]
    if not lo <= q1k <= hi:
        raise ParamError(f"step = {step:g} rad (motor) takes joint {k + 1} to {q1k:g} rad, outside its limits "
                         f"{lo:g} … {hi:g} rad: allowed step {(lo - q0[k]) / act.r:g} … {(hi - q0[k]) / act.r:g} rad")
    exp = replace(exp, Kp=loops[k].Kp, Kd=loops[k].Kd, Ki=loops[k].Ki, J_eff=loops[k].J_eff, step=step)
    return replace(exp, dt=simulation_step(exp.dt, exp.period, loops)), loops


# The simulator's backward Euler damps an oscillation of frequency ω by about ζ_num = ω h/2: the
# step h is cut (a whole fraction of the control period, at most MAX_SUBSTEPS of them) until that
# is a tenth of the damping ζ of every closed-loop mode of the full motor model (at least of
# ζ = 0.05, so that a loop at its stability limit is simulated as one), which leaves a well-damped
# loop at the requested step.
DAMPING_SHARE = 0.1
MAX_SUBSTEPS = 20


def simulation_step(dt: float, period: float, loops: list[linear.JointLoop]) -> float:
    """The time step at most dt, a whole fraction of the period, fine enough for every loop's modes
    (real poles never ask for it: backward Euler decays them, however stiff)."""
    need = math.inf
    for loop in loops:
        for p in linear.closed_loop_poles(replace(loop, model="full")):
            w = abs(p)
            if w == 0 or abs(p.imag) <= 1e-9 * w:
                continue
            zeta = -p.real / w
            need = min(need, 2.0 * DAMPING_SHARE * max(zeta, 0.05) / w)
    if need >= dt:
        return dt
    m = max(1, round(period / dt))
    while period / m > need and m < MAX_SUBSTEPS:
        m += 1
    return min(dt, period / m)


def prefilter_time(exp: JointStep) -> float:
    """T of the prefilter 1/(1 + T s) on θ* of a resolved experiment: T = K_p/K_i, the zero of
    the PI on the error (T_i of the standard form, T_i' of the series form when K_d = 0), which
    the prefilter cancels; 0 when it is off or there is no integral. With the derivative on the
    error (pid_error) Θ/Θ* has the two zeros of K_p + K_i/s + K_d s instead, which this T
    cancels only when K_d = 0."""
    if exp.prefilter != "on" or not exp.Ki:
        return 0.0
    return float(exp.Kp / exp.Ki)


def end_pose(exp: JointStep) -> np.ndarray:
    """Where the motion of a resolved experiment ends (a ramp: after `duration`)."""
    if exp.reference == "pose":
        return exp.robot.poses[exp.target_pose].copy()
    q1 = exp.robot.q_home().copy()
    q1[exp.joint] += exp.robot.actuators[exp.joint].r * (
        exp.rate * exp.duration if exp.reference == "ramp" else exp.step)
    return q1


def end_load(exp: JointStep) -> tuple[float, float]:
    """(d0, d_loop): the load on the joint where the motion ends, g_k + d_ext, and the part of
    it the loop must fight (d_ext alone when gravity is fed forward) — what ε_pos, ε_vel use."""
    d0 = float(exp.robot.gravity(end_pose(exp))[exp.joint]) + exp.d_ext
    return d0, (exp.d_ext if exp.gravity_ff else d0)

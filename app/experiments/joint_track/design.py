"""Resolving a joint-track request: the poses, the per-joint values, the default gains.

Default gains follow joint-step's rule (app.experiments.joint_step.design.default_gains) on the
controller's nominal model: ω_n = max(30 rad/s, B_eff/J_eff), ζ = 1, J_eff the joint's worst case
over the joint ranges, K_i = K_p ω_n / 5 for pid. A K_p that is set keeps the rule for the rest:
K_d for ζ = 1 and K_i = K_p ω_n / 5 with ω_n = √(K_p K_m / (R J_eff)), as joint-step does.

Torque mode: the same closed loop seen from the link. Joint k's link-side model is
(J_eff/r²) q̈ + (B_m/r²) q̇ = τ (the back-emf damping K_b K_m/R is gone with the current drive), so
the voltage-mode gains (motor side) become
    Kp_link = (K_m/R) Kp / r²,   Kd_link = (K_m/R)(Kd + K_b) / r²,   Ki_link = (K_m/R) Ki / r²,
which gives exactly the voltage loop's characteristic polynomial J_eff s² + (B_eff + K_m Kd/R) s
+ K_m Kp/R (times 1/r²): the same ω_n = max(30, B_eff/J_eff) and ζ = 1 on J_link = J_eff/r².
"""
from __future__ import annotations

from dataclasses import dataclass, replace
import math

import numpy as np

from app.control.adaptive import GainScheduledPD
from app.experiments.joint_step.design import critical_kd, default_gains
from app.experiments.joint_track.spec import (CONTROLLERS, FIELD, MODES, MOTIONS, PARAMS, TORQUE_ONLY, VOLTAGE_ONLY,
                                             JointTrack)
from app.params import ParamError
from app.references import Quintic, Sine, SumOfSines
from app.physics.robot import Robot

DEFAULT_TARGET = {"puma560": "qs"}   # else: the first named pose that differs from home
OWN_GAINS = {"feedback-linearization": "wn and zeta (Kp = wn², Kd = 2·zeta·wn)",
             "sliding-mode": "lambda, K and phi",
             "adaptive-slotine-li": "lambda, gamma and Kd (its K_D)",
             "adaptive-rls": "wn and zeta (Kp = wn², Kd = 2·zeta·wn) and forgetting",
             "gain-scheduled": "wn and zeta (Kp, Kd from J_eff(q))"}


@dataclass(frozen=True)
class JointLoop:
    """One joint's loop as the controller designs it (nominal model). Gains in the mode's units:
    voltage: V/rad, V·s/rad, V/(rad·s) motor side; torque: N·m/rad, N·m·s/rad, N·m/(rad·s) link."""

    Kp: float
    Kd: float
    Ki: float
    J_eff: float     # worst case J_m + r² d_kk, motor side, kg·m²
    B_eff: float     # B_m + K_b K_m / R, motor side, N·m·s/rad
    r: float


def per_joint(name: str, value, n: int) -> tuple[float, ...]:
    """One value for every joint, or exactly n of them; each checked against PARAMS[name]."""
    vals = (value,) if np.isscalar(value) else tuple(value)
    if len(vals) not in (1, n):
        raise ParamError(f"{name} needs 1 value or {n} (one per joint), got {len(vals)}")
    return tuple(PARAMS[name].check(float(v)) for v in vals) * (n if len(vals) == 1 else 1)


def pose(robot: Robot, value, what: str) -> tuple[float, ...]:
    """A named pose of the robot file, or joint values (rad), checked against the joint limits."""
    if isinstance(value, str):
        if value not in robot.poses:
            raise ParamError(f"unknown pose {value!r} for {what}; allowed: {', '.join(robot.poses)} "
                             f"or {robot.nq} comma-separated joint values in rad")
        q = robot.poses[value]
    else:
        q = np.asarray(value, float).ravel()
        if q.size != robot.nq:
            raise ParamError(f"{what} has {q.size} joint values; {robot.name} needs {robot.nq}")
    check_limits(robot, q, what)
    return tuple(float(x) for x in q)


def check_limits(robot: Robot, q, what: str) -> None:
    tol = 1e-6   # the files write π to a few digits
    for k, x in enumerate(q):
        lo, hi = robot.q_lower[k], robot.q_upper[k]
        if not (np.isfinite(x) and lo - tol <= x <= hi + tol):
            raise ParamError(f"{what}: joint {k + 1} = {x:g} rad is beyond its limits; allowed {lo:g} … {hi:g} rad")


def default_target(robot: Robot) -> str:
    if robot.name in DEFAULT_TARGET and DEFAULT_TARGET[robot.name] in robot.poses:
        return DEFAULT_TARGET[robot.name]
    home = robot.q_home()
    return next(n for n, q in robot.poses.items() if np.max(np.abs(q - home)) > 1e-9)


def _choice(name: str, value, allowed) -> None:
    if value not in allowed:
        raise ParamError(f"unknown {name} {value!r}; allowed: {', '.join(allowed)}")


def resolve(exp: JointTrack) -> tuple[JointTrack, tuple[JointLoop, ...]]:
    """Every default filled and checked (ParamError otherwise), and the loop of each joint."""
    _choice("controller", exp.controller, CONTROLLERS)
    _choice("mode", exp.mode, MODES)
    _choice("motion", exp.motion, MOTIONS)
    robot, n = exp.robot, exp.robot.nq
    for name in ("T_move", "payload", "mass_scale", "lut", "gravity_only", "ff_j_scale", "period", "dt", "coulomb"):
        PARAMS[name].check(float(getattr(exp, name)))
    if exp.lut != int(exp.lut) or exp.lut == 1:
        raise ParamError(f"lut = {exp.lut:g} must be 0 (online) or a whole number of table points >= 2")
    if exp.gravity_only not in (0, 1):
        raise ParamError(f"gravity_only = {exp.gravity_only:g}: allowed 0 or 1")
    if exp.controller in TORQUE_ONLY and exp.mode != "torque":
        raise ParamError(f"{exp.controller} (course I.4) acts with joint torques on the whole arm: "
                         f"use mode torque (--mode torque)")
    if exp.controller in VOLTAGE_ONLY and exp.mode != "voltage":
        raise ParamError(f"{exp.controller} is a PD per motor, in volts: use mode voltage (--mode voltage)")
    for name in ("gamma", "forgetting", "schedule"):
        PARAMS[name].check(float(getattr(exp, name)))
    if exp.schedule not in (0, 1):
        raise ParamError(f"schedule = {exp.schedule:g}: allowed 0 (fixed worst-case gains) or 1 (scheduled)")
    PARAMS["eta"].check(float(exp.eta))
    PARAMS["bound"].check(float(exp.bound))
    wn, zeta, lam, phi = (per_joint(name, getattr(exp, FIELD.get(name, name)), n)
                          for name in ("wn", "zeta", "lambda", "phi"))
    K = None if exp.K is None else per_joint("K", exp.K, n)
    if exp.Ki is not None and exp.controller != "pid" and np.any(np.asarray(exp.Ki, float) != 0):
        raise ParamError("Ki belongs to the pid controller; allowed for " + exp.controller + ": Kp, Kd")
    if not 0 < exp.duration <= 60:
        raise ParamError(f"duration = {exp.duration:g} s is out of range: allowed 0 … 60 s")
    m = round(exp.period / exp.dt)
    if m < 1 or abs(m * exp.dt - exp.period) > 1e-9 * exp.period:
        raise ParamError(f"period = {exp.period:g} s must be a whole multiple of dt = {exp.dt:g} s")
    q_from = pose(robot, robot.home if exp.q_from is None else exp.q_from, "the start pose (--from)")
    amp, freq = per_joint("amplitude", exp.amplitude, n), per_joint("frequency", exp.frequency, n)
    amp2, freq2 = per_joint("amplitude2", exp.amplitude2, n), per_joint("frequency2", exp.frequency2, n)
    start_error = per_joint("start_error", exp.start_error, n)
    check_limits(robot, np.array(q_from) - start_error, "the start (--from − start_error)")
    if exp.motion == "quintic":
        q_to = pose(robot, default_target(robot) if exp.q_to is None else exp.q_to, "the target pose (--to)")
    else:
        if exp.q_to is not None:
            raise ParamError("motion sine swings about --from (its centre): --to is for motion quintic")
        q_to = None
        c, a = np.array(q_from), np.abs(amp) + np.abs(amp2)
        check_limits(robot, c + a, "the sine's upper swing (--from + amplitude + amplitude2)")
        check_limits(robot, c - a, "the sine's lower swing (--from − amplitude − amplitude2)")
    loops = design_loops(exp, robot)
    if exp.controller in OWN_GAINS:   # its K_p, K_d come from its own parameters (a resolved request repeats them)
        for name in ("Kp", "Kd"):
            given = getattr(exp, name)
            if given is not None and per_joint(name, given, n) != tuple(getattr(lp, name) for lp in loops):
                raise ParamError(f"{exp.controller} sets its gains by {OWN_GAINS[exp.controller]}: "
                                 f"{name} is not its parameter")
    exp = replace(exp, q_from=q_from, q_to=q_to, amplitude=amp, frequency=freq, amplitude2=amp2, frequency2=freq2,
                  start_error=start_error,
                  lut=int(exp.lut),
                  wn=wn, zeta=zeta, lam=lam, K=K, phi=phi,
                  Kp=tuple(lp.Kp for lp in loops), Kd=tuple(lp.Kd for lp in loops),
                  Ki=tuple(lp.Ki for lp in loops))
    if exp.K is None and exp.controller == "sliding-mode":
        exp = replace(exp, K=switching_gain(exp))
    return exp, loops


def motion(exp: JointTrack):
    """(reference, seconds simulated, end of the planned motion): a quintic runs T_move +
    duration seconds and ends at T_move; a sine (plus a second one when amplitude2 ≠ 0) runs
    `duration` seconds and never ends."""
    if exp.motion == "sine":
        q0 = np.array(exp.q_from)
        sine = Sine(q0, np.array(exp.amplitude), np.array(exp.frequency))
        if np.any(np.asarray(exp.amplitude2) != 0):
            sine = SumOfSines(q0, [(exp.amplitude, exp.frequency), (exp.amplitude2, exp.frequency2)])
        return sine, exp.duration, exp.duration
    return Quintic(np.array(exp.q_from), np.array(exp.q_to), T=exp.T_move), exp.T_move + exp.duration, exp.T_move


def switching_gain(exp: JointTrack) -> tuple[float, ...]:
    """Sliding mode's default K: K_k = F_k + η max d̂_kk along the motion, F_k = bound·max |ĝ_k(q*)|:
    the switching gain of the reaching condition for a model whose gravity may be wrong by up to
    `bound` times itself (the nominal model's D̂ with its rotors; a resolved request)."""
    g_max, d_max = switching_parts(exp)
    return tuple(float(x) for x in exp.bound * g_max + exp.eta * d_max)


def switching_parts(exp: JointTrack, samples: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """(max |ĝ_k(q*)|, max d̂_kk) along the motion of a resolved request, the nominal model."""
    ref, total, _ = motion(exp)
    model = exp.robot.variant()
    g_max = np.max([np.abs(model.gravity(q)) for q in ref.sample_many(np.linspace(0.0, total, samples))[0]], axis=0)
    return g_max, _max_dkk(exp, samples)


def _max_dkk(exp: JointTrack, samples: int = 64) -> np.ndarray:
    """max of d̂_kk (links + J_m/r²) of the nominal model along the motion (q_from, q_to resolved)."""
    return dkk_range(exp, samples)[1]


def dkk_range(exp: JointTrack, samples: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) of d̂_kk (links + J_m/r²) of the nominal model along the motion."""
    ref, total, _ = motion(exp)
    model = exp.robot.variant()
    arm = np.array([a.armature for a in model.actuators])
    d = np.array([np.diag(model.mass_matrix(q)) + arm for q in ref.sample_many(np.linspace(0.0, total, samples))[0]])
    return d.min(axis=0), d.max(axis=0)


def slotine_li_kd(exp: JointTrack) -> tuple[float, ...]:
    """Slotine–Li's default K_D = Λ max d̂_kk along the motion: s then decays at about Λ."""
    lam = np.array(per_joint("lambda", exp.lam, exp.robot.nq))
    return tuple(float(x) for x in lam * _max_dkk(_posed(exp)))


def scheduled_gains(exp: JointTrack, robot: Robot):
    """The gain-scheduled PD's gains at the start pose (V/rad, V·s/rad): what J_eff(q_from) asks
    for ω_n and ζ (schedule = 1), or the worst case's (schedule = 0)."""
    law = GainScheduledPD(robot, exp.period, exp.wn, exp.zeta, schedule=bool(exp.schedule))
    q0 = np.array(pose(robot, robot.home if exp.q_from is None else exp.q_from, "the start pose (--from)"))
    return law.gains(q0)


def _posed(exp: JointTrack) -> JointTrack:
    """exp with its poses resolved (for a motion before resolve() has finished)."""
    robot = exp.robot
    q_from = pose(robot, robot.home if exp.q_from is None else exp.q_from, "the start pose (--from)")
    q_to = None if exp.motion == "sine" else pose(robot, default_target(robot) if exp.q_to is None else exp.q_to,
                                                  "the target pose (--to)")
    n = robot.nq
    return replace(exp, q_from=q_from, q_to=q_to, amplitude=per_joint("amplitude", exp.amplitude, n),
                   frequency=per_joint("frequency", exp.frequency, n),
                   amplitude2=per_joint("amplitude2", exp.amplitude2, n),
                   frequency2=per_joint("frequency2", exp.frequency2, n))


def design_loops(exp: JointTrack, robot: Robot) -> tuple[JointLoop, ...]:
    """Each joint's loop; for feedback linearization its outer loop (K_p = ω_n² in 1/s², K_d =
    2ζω_n in 1/s, gains on accelerations), for sliding mode no PD (K_p = K_d = 0: Λ, K, φ)."""
    n = robot.nq
    if exp.controller in OWN_GAINS:
        wn, zeta = (np.array(per_joint(name, getattr(exp, name), n)) for name in ("wn", "zeta"))
        if exp.controller in ("feedback-linearization", "adaptive-rls"):
            Kp, Kd = wn**2, 2 * zeta * wn
        elif exp.controller == "adaptive-slotine-li":
            Kp, Kd = np.zeros(n), np.array(slotine_li_kd(exp) if exp.Kd is None else per_joint("Kd", exp.Kd, n))
        elif exp.controller == "gain-scheduled":
            Kp, Kd = scheduled_gains(exp, robot)
        else:
            Kp, Kd = np.zeros(n), np.zeros(n)
        return tuple(JointLoop(Kp=float(Kp[k]), Kd=float(Kd[k]), Ki=0.0, J_eff=float(robot.j_eff_range(k).worst),
                               B_eff=float(a.B_eff), r=float(a.r)) for k, a in enumerate(robot.actuators))
    given = {g: (None if getattr(exp, g) is None else per_joint(g, getattr(exp, g), n)) for g in ("Kp", "Kd", "Ki")}
    pid = exp.controller == "pid"
    loops = []
    for k, act in enumerate(robot.actuators):
        J = robot.j_eff_range(k).worst
        c = 1.0 if exp.mode == "voltage" else act.Km / (act.R * act.r**2)   # motor V-gain → link N·m-gain
        Kp_v = default_gains(act, J, "pd")[0] if given["Kp"] is None else given["Kp"][k] / c
        Kd_v = critical_kd(act, J, Kp_v)
        wn = math.sqrt(Kp_v * act.Km / (act.R * J))
        Kp = c * Kp_v
        Kd = (c * (Kd_v + act.Kb) if exp.mode == "torque" else Kd_v) if given["Kd"] is None else given["Kd"][k]
        Ki = (c * Kp_v * wn / 5 if given["Ki"] is None else given["Ki"][k]) if pid else 0.0
        loops.append(JointLoop(Kp=float(Kp), Kd=float(Kd), Ki=float(Ki), J_eff=float(J),
                               B_eff=float(act.B_eff), r=float(act.r)))
    return tuple(loops)

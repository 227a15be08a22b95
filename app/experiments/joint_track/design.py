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

from dataclasses import replace
import math

import numpy as np

from app.experiments.joint_step.design import critical_kd, default_gains
from app.experiments.joint_track.own_gains import OWN_GAINS, own_loops, switching_gain
from app.experiments.joint_track.spec import (CONTROLLERS, FIELD, MODES, MOTIONS, PARAMS, TORQUE_ONLY, VOLTAGE_ONLY,
                                             JointLoop, JointTrack)
from app.experiments.joint_track.values import check_limits, default_target, per_joint, pose
from app.params import ParamError
from app.physics.robot import Robot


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
    given = {name: getattr(exp, name) for name in ("Kp", "Kd")}
    exp = replace(exp, q_from=q_from, q_to=q_to, amplitude=amp, frequency=freq, amplitude2=amp2, frequency2=freq2,
                  start_error=start_error, lut=int(exp.lut), wn=wn, zeta=zeta, lam=lam, K=K, phi=phi)
    loops = design_loops(exp, robot)
    if exp.controller in OWN_GAINS:   # its K_p, K_d come from its own parameters (a resolved request repeats them)
        for name, value in given.items():
            if value is not None and per_joint(name, value, n) != tuple(getattr(lp, name) for lp in loops):
                raise ParamError(f"{exp.controller} sets its gains by {OWN_GAINS[exp.controller]}: "
                                 f"{name} is not its parameter")
    exp = replace(exp, Kp=tuple(lp.Kp for lp in loops), Kd=tuple(lp.Kd for lp in loops),
                  Ki=tuple(lp.Ki for lp in loops))
    if exp.K is None and exp.controller == "sliding-mode":
        exp = replace(exp, K=switching_gain(exp))
    return exp, loops


def design_loops(exp: JointTrack, robot: Robot) -> tuple[JointLoop, ...]:
    """Each joint's loop (a resolved request): the chapter I rule for the PD family, the I.4 laws'
    own (app.experiments.joint_track.own_gains)."""
    n = robot.nq
    if exp.controller in OWN_GAINS:
        return own_loops(exp, robot)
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

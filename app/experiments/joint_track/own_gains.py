"""The laws of course I.4 that set their own gains (OWN_GAINS): their loops as JointLoop, and the
defaults they size along the planned motion on the nominal model — sliding mode's switching gain
from the reaching condition, Slotine–Li's K_D, the gain-scheduled PD's gains at the start pose.
Every function takes a request whose poses and per-joint values are resolved."""
from __future__ import annotations

import numpy as np

from app.control.adaptive import GainScheduledPD
from app.control.multivariable import RigidModel
from app.experiments.joint_track.spec import JointLoop, JointTrack
from app.experiments.joint_track.trajectory import motion
from app.experiments.joint_track.values import per_joint
from app.physics.robot import Robot

OWN_GAINS = {"feedback-linearization": "wn and zeta (Kp = wn², Kd = 2·zeta·wn)",
             "sliding-mode": "lambda, K and phi",
             "adaptive-slotine-li": "lambda, gamma and Kd (its K_D)",
             "adaptive-rls": "wn and zeta (Kp = wn², Kd = 2·zeta·wn) and forgetting",
             "gain-scheduled": "wn and zeta (Kp, Kd from J_eff(q))"}


def own_loops(exp: JointTrack, robot: Robot) -> tuple[JointLoop, ...]:
    """Feedback linearization's and RLS's outer loop (K_p = ω_n² in 1/s², K_d = 2ζω_n in 1/s, gains
    on accelerations), Slotine–Li's K_D, the gain-scheduled PD's gains at the start pose (V/rad,
    V·s/rad), for sliding mode no PD (K_p = K_d = 0: Λ, K, φ)."""
    n = robot.nq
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
    arm = RigidModel(exp.robot.variant())
    d = np.array([np.diag(arm.mass(q)) for q in ref.sample_many(np.linspace(0.0, total, samples))[0]])
    return d.min(axis=0), d.max(axis=0)


def slotine_li_kd(exp: JointTrack) -> tuple[float, ...]:
    """Slotine–Li's default K_D = Λ max d̂_kk along the motion: s then decays at about Λ."""
    lam = np.array(per_joint("lambda", exp.lam, exp.robot.nq))
    return tuple(float(x) for x in lam * _max_dkk(exp))


def scheduled_gains(exp: JointTrack, robot: Robot):
    """The gain-scheduled PD's gains at the start pose (V/rad, V·s/rad): what J_eff(q_from) asks
    for ω_n and ζ (schedule = 1), or the worst case's (schedule = 0)."""
    law = GainScheduledPD(robot, exp.period, exp.wn, exp.zeta, schedule=bool(exp.schedule))
    return law.gains(np.array(exp.q_from))

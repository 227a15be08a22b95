"""joint-step, the experiment of chapter I.1–I.2: a step (or ramp, quintic, pose move) of one
joint's motor angle under gravity, the other joints held by their own loops, in voltage mode (DC
motors through the gears), compared with the linear prediction of the course's single-joint
model. Everything is in the course's convention: motor side, θ = θ_m = q/r; gains in V/rad,
V·s/rad, V/(rad·s); errors in motor radians.

This module: what the experiment accepts (its parameters, controllers, references) and the
request itself, JointStep.
"""
from __future__ import annotations

from dataclasses import dataclass

from app.params import ParamSpec
from app.physics.robot import Robot, load_robot


# experiment controller name → (app.control kind, linear.JointLoop structure)
CONTROLLERS = {"p": ("pd", "pd"), "pd": ("pd", "pd"), "tacho": ("tacho", "tacho"),
               "pid": ("pid", "pid"), "pid_error": ("pid", "pid_error"),
               # state feedback u = N θ* − K₁ θ − K₂ θ̇ is a tachometer law with K_p = K₁, K_d = K₂
               "state_feedback": ("state_feedback", "tacho"), "observer": ("observer", "tacho"),
               "lqr": ("lqr", "tacho")}
STATE_SPACE = ("state_feedback", "observer", "lqr")
REFERENCES = ("step", "ramp", "quintic", "pose")
ACTUATOR_FIELDS = ("R", "L", "Km", "Kb", "Jm", "Bm")
ANTIWINDUP = ("none", "clamp", "backcalc")
PREFILTER = ("off", "on")     # on: θ* through 1/(1 + T_i s), T_i = K_p/K_i (pid, step reference)
# what the observer's model holds besides J_eff θ̈ + B_eff θ̇ = (K_m/R) v (observer):
# nothing; the gravity g(q) of the measured q as a known input; that and the current i (with L)
OBSERVER_MODELS = ("reduced", "reduced+gravity", "full+gravity")

JOINT_STEP_PARAMS: dict[str, ParamSpec] = {p.name: p for p in (
    ParamSpec("Kp", 0.0, 1e4, "V/rad", "proportional gain (motor side)"),
    ParamSpec("Kd", 0.0, 1e3, "V·s/rad", "derivative / tachometer gain (motor side)"),
    ParamSpec("Ki", 0.0, 1e6, "V/(rad·s)", "integral gain (motor side), pid only"),
    ParamSpec("r", 1 / 200, 1.0, "", "gear ratio θ_s/θ_m of the stepped joint (1 = direct drive)"),
    ParamSpec("J_eff", 1e-8, 10.0, "kg·m²", "design effective inertia of the linear model (motor side)"),
    ParamSpec("step", -1000.0, 1000.0, "rad", "step of the motor angle θ* (motor side)"),
    ParamSpec("period", 1e-4, 0.05, "s", "controller sampling period"),
    ParamSpec("dt", 1e-5, 0.01, "s", "simulation time step"),
    ParamSpec("coulomb", 0.0, 1.0, "", "scale of the Coulomb friction (0 = off, 1 = the robot file's)"),
    ParamSpec("stiction", 1.0, 5.0, "", "static friction T_s over the Coulomb friction T_c of the stepped joint (1 = no stiction)"),
    ParamSpec("rate", -1e4, 1e4, "rad/s", "ramp slope θ̇* (motor side), reference=ramp"),
    ParamSpec("T_move", 0.01, 20.0, "s", "duration of the quintic move, reference=quintic"),
    ParamSpec("tau", 0.0, 1.0, "s", "time constant of the derivative filter (pd, pid_error)"),
    ParamSpec("noise", 0.0, 10.0, "rad", "standard deviation of the position measurement noise (motor side)"),
    ParamSpec("d_ext", -1e4, 1e4, "N·m", "constant load torque added on the stepped joint (link side)"),
    ParamSpec("v_max", 0.1, 1000.0, "V", "voltage limit of the stepped joint's drive"),
    ParamSpec("gravity_ff", 0.0, 1.0, "", "gravity compensation g(q) fed forward (0 = off, 1 = on)"),
    ParamSpec("R", 0.01, 100.0, "Ω", "armature resistance of the stepped joint's motor"),
    ParamSpec("L", 1e-7, 1.0, "H", "armature inductance of the stepped joint's motor"),
    ParamSpec("Km", 1e-3, 10.0, "N·m/A", "torque constant of the stepped joint's motor"),
    ParamSpec("Kb", 1e-3, 10.0, "V·s/rad", "back-emf constant of the stepped joint's motor"),
    ParamSpec("Jm", 1e-8, 1.0, "kg·m²", "rotor (+ gear) inertia of the stepped joint's motor"),
    ParamSpec("Bm", 0.0, 10.0, "N·m·s/rad", "motor (+ gear) viscous friction of the stepped joint"),
    ParamSpec("wn_des", 1.0, 2000.0, "rad/s", "desired closed-loop ω_n (state_feedback, observer)"),
    ParamSpec("zeta_des", 0.05, 5.0, "", "desired closed-loop ζ (state_feedback, observer)"),
    ParamSpec("obs_factor", 1.0, 50.0, "", "observer poles = this × the controller poles (observer)"),
    ParamSpec("Q_theta", 0.0, 1e8, "1/rad²", "LQR weight on θ (lqr)"),
    ParamSpec("Q_omega", 0.0, 1e8, "s²/rad²", "LQR weight on θ̇ (lqr)"),
    ParamSpec("R_u", 1e-8, 1e4, "1/V²", "LQR weight on v (lqr)"),
)}


@dataclass(frozen=True)
class JointStep:
    robot: Robot
    joint: int                 # 0-based index
    controller: str = "tacho"
    Kp: float | None = None    # None: chosen by the default rule (see default_gains)
    Kd: float | None = None
    Ki: float | None = None
    J_eff: float | None = None  # None: the worst case J_m + r² d_kk over the joint ranges
    step: float | None = None  # motor rad; None: a step whose first voltage is 80 % of v_max
    duration: float = 2.0
    period: float = 1e-3
    dt: float = 1e-3
    coulomb: float = 1.0
    stiction: float = 1.0      # T_s / T_c
    reference: str = "step"    # step | ramp | quintic (a quintic move of size `step` in T_move)
    #                            | pose (every joint moves to the named pose by a quintic in T_move)
    target_pose: str | None = None
    rate: float = 1.0          # motor rad/s, ramp only
    T_move: float = 0.5
    tau: float = 0.0
    antiwindup: str = "none"
    prefilter: str = "off"
    observer_model: str = "reduced"
    noise: float = 0.0
    d_ext: float = 0.0
    v_max: float | None = None
    gravity_ff: float = 0.0
    R: float | None = None        # actuator values of the stepped joint (None: the robot file's)
    L: float | None = None
    Km: float | None = None
    Kb: float | None = None
    Jm: float | None = None
    Bm: float | None = None
    wn_des: float | None = None   # None: the default rule's ω_n
    zeta_des: float = 1.0
    obs_factor: float = 5.0
    Q_theta: float = 1e4
    Q_omega: float = 0.0
    R_u: float = 1.0


def load(robot: str, **kw) -> JointStep:
    return JointStep(robot=load_robot(robot), **kw)

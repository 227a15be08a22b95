"""joint-track, the experiment of chapters I.3–I.4: the whole arm follows a joint-space motion (a
quintic from one pose to another in T_move, or a sinusoid per joint), under independent joint
controllers (I.3) or a multivariable law on the whole arm (I.4: pd-gravity,
feedback-linearization, sliding-mode, adaptive-slotine-li, adaptive-rls in torque mode only;
gain-scheduled in voltage mode only), in voltage mode (DC motors through the gears; gains motor side in V/rad, V·s/rad,
V/(rad·s)) or torque mode (ideal joint torques; gains at the link in N·m/rad, N·m·s/rad,
N·m/(rad·s)).

Model mismatch: the SIMULATED robot carries an unmodelled payload (kg, a point mass at the end
effector) and a scale on its link masses and inertias (mass_scale); the CONTROLLER's model (the
gains' J_eff, xi1, xi2, the I.4 laws' D̂, Ĉ, ĝ) is always the robot file's nominal robot.

This module: what the experiment accepts and the request itself, JointTrack.
"""
from __future__ import annotations

from dataclasses import dataclass

from app.params import ParamSpec
from app.physics.robot import Robot, load_robot

CONTROLLERS = ("pd", "pid", "feedforward", "computed-torque", "pd-gravity", "feedback-linearization",
               "sliding-mode", "adaptive-slotine-li", "adaptive-rls", "gain-scheduled")
TORQUE_ONLY = ("pd-gravity", "feedback-linearization", "sliding-mode", "adaptive-slotine-li",
               "adaptive-rls")                 # laws at the link, in N·m
VOLTAGE_ONLY = ("gain-scheduled",)             # a PD per motor, in volts
ADAPTIVE = ("adaptive-slotine-li", "adaptive-rls")

MOTIONS = ("quintic", "sine")
MODES = ("voltage", "torque")
PER_JOINT = ("Kp", "Kd", "Ki", "amplitude", "frequency", "amplitude2", "frequency2", "wn", "zeta", "lambda", "K",
             "phi", "start_error")   # one value, or one per joint

PARAMS: dict[str, ParamSpec] = {p.name: p for p in (
    ParamSpec("Kp", 0.0, 1e5, "V/rad | N·m/rad", "proportional gain (voltage: motor side; torque: link)"),
    ParamSpec("Kd", 0.0, 1e4, "V·s/rad | N·m·s/rad", "tachometer gain on the measured velocity"),
    ParamSpec("Ki", 0.0, 1e7, "V/(rad·s) | N·m/(rad·s)", "integral gain, pid only"),
    ParamSpec("T_move", 0.05, 20.0, "s", "duration of the quintic move"),
    ParamSpec("amplitude", -3.0, 3.0, "rad", "sine amplitude at the link, motion=sine"),
    ParamSpec("frequency", 0.01, 20.0, "Hz", "sine frequency, motion=sine"),
    ParamSpec("amplitude2", -3.0, 3.0, "rad", "a second sine added, its amplitude (0 = none), motion=sine"),
    ParamSpec("frequency2", 0.01, 20.0, "Hz", "the second sine's frequency, motion=sine"),
    ParamSpec("start_error", -1.0, 1.0, "rad", "the arm starts this far behind q*(0): e(0) = start_error"),
    ParamSpec("payload", 0.0, 50.0, "kg", "unmodelled point mass at the end effector (simulated robot only)"),
    ParamSpec("mass_scale", 0.1, 10.0, "", "scale on the simulated robot's link masses and inertias"),
    ParamSpec("lut", 0.0, 100000.0, "", "computed torque: xi2 from a table of this many points (0 = online)"),
    ParamSpec("gravity_only", 0.0, 1.0, "", "computed torque: xi2 = gravity only (0 = off, 1 = on)"),
    ParamSpec("ff_j_scale", 0.0, 5.0, "", "scale on the constant J_eff of feedforward xi1 (1 = the mean over "
                                          "the joint ranges)"),
    ParamSpec("period", 1e-4, 0.05, "s", "controller sampling period"),
    ParamSpec("dt", 1e-5, 0.01, "s", "simulation time step"),
    ParamSpec("coulomb", 0.0, 1.0, "", "scale of the Coulomb friction (0 = off, 1 = the robot file's)"),
    ParamSpec("wn", 0.1, 500.0, "rad/s", "feedback linearization: the outer loop's ω_n (K_p = ω_n²)"),
    ParamSpec("zeta", 0.0, 10.0, "", "feedback linearization: the outer loop's ζ (K_d = 2ζω_n)"),
    ParamSpec("lambda", 0.1, 500.0, "1/s", "sliding mode: Λ of the surface s = ė + Λe"),
    ParamSpec("K", 0.0, 1e4, "N·m", "sliding mode: the switching gain"),
    ParamSpec("eta", 0.0, 1e4, "rad/s²", "sliding mode: the reaching rate η of ½ d(s²)/dt ≤ −η|s| "
                                         "(sets the switching gain needed, a readout)"),
    ParamSpec("bound", 0.0, 10.0, "", "sliding mode: the model error K is sized for, as a fraction of the model's "
                                      "largest gravity torque on each joint (K_k = bound·max|ĝ_k| + η max d̂_kk, "
                                      "when K is not set)"),
    ParamSpec("phi", 0.0, 100.0, "rad/s", "sliding mode: the boundary layer |s| ≤ φ of sat(s/φ) (0 = sign(s))"),
    ParamSpec("gamma", 0.0, 100.0, "1/s", "adaptive-slotine-li: the adaptation rate γ, Γ = γ M⁻¹ (0 = no adaptation)"),
    ParamSpec("forgetting", 0.9, 1.0, "", "adaptive-rls: the forgetting factor (1 = none)"),
    ParamSpec("schedule", 0.0, 1.0, "", "gain-scheduled: 1 = gains follow J_eff(q), 0 = fixed at the worst case"),
)}
FIELD = {"lambda": "lam"}    # a parameter whose dataclass field has another name (lambda is Python's)

Floats = tuple[float, ...]


@dataclass(frozen=True)
class JointTrack:
    robot: Robot                       # the robot file's robot: the controller's model
    controller: str = "pd"
    mode: str = "voltage"
    motion: str = "quintic"
    q_from: str | Floats | None = None  # a pose name or joint values (rad); None: the home pose
    q_to: str | Floats | None = None    # None: the default target pose (quintic only)
    duration: float = 1.0              # quintic: seconds after the move ends; sine: in total
    Kp: float | Floats | None = None   # None: the default rule per joint (see design)
    Kd: float | Floats | None = None
    Ki: float | Floats | None = None
    T_move: float = 1.0
    amplitude: float | Floats = 0.2
    frequency: float | Floats = 0.5
    amplitude2: float | Floats = 0.0
    frequency2: float | Floats = 1.3
    start_error: float | Floats = 0.0
    payload: float = 0.0
    mass_scale: float = 1.0
    lut: int = 0
    gravity_only: float = 0.0
    ff_j_scale: float = 1.0
    period: float = 1e-3
    dt: float = 1e-3
    coulomb: float = 1.0
    wn: float | Floats = 20.0          # feedback linearization
    zeta: float | Floats = 1.0
    lam: float | Floats = 20.0         # sliding mode (`lambda` on the command line and in lessons)
    K: float | Floats | None = None    # None: sized by the reaching condition (design.switching_gain)
    eta: float = 10.0
    bound: float = 1.0
    phi: float | Floats = 0.1
    gamma: float = 1.0                 # adaptive-slotine-li
    forgetting: float = 1.0            # adaptive-rls
    schedule: float = 1.0              # gain-scheduled


def fields(values: dict) -> dict:
    """Parameter names → JointTrack field names (lambda → lam)."""
    return {FIELD.get(k, k): v for k, v in values.items()}


def load(robot: str, **kw) -> JointTrack:
    return JointTrack(robot=load_robot(robot), **fields(kw))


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

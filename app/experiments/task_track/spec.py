"""task-track, the experiment of chapter II: the end effector follows a Cartesian motion x*(t), a
straight line or a half circle from a point A to a point B (quintic timing over T_move, then held
until `duration`, the whole run), under a Cartesian scheme. Scheme "igm", the elementary
controller of II.2.1: x*(t) → the inverse geometric model on one aspect → q*(t), q̇*, q̈* → the
chapter-I joint loops (joint-track's laws and gains, voltage or torque mode). It is open loop in
x: the controller's geometry may carry `l1_error` (m added to link 1's length, the body from
joint 1 to joint 2, in the controller's geometric model only) and the tip misses x* by it while
the joint loops see nothing.

The feedback schemes close a loop on x, measured through the controller's geometric model (so
l1_error misleads them as well), and act with joint torques (torque mode, app.control.cartesian):
"inverse-jacobian" and "transpose-jacobian" (II.2.2), "cartesian-fl" (II.2.3, its model at a
lower rate), "impedance" (beyond the course: a spring and a damper at the tip, pushing on a wall
that stands across the path, app.physics.contact).

This module: what the experiment accepts and the request itself, TaskTrack.
"""
from __future__ import annotations

from dataclasses import dataclass

from app.experiments.joint_track.spec import CONTROLLERS as JOINT_LAWS
from app.experiments.joint_track.spec import MODES, PARAMS as JOINT_PARAMS
from app.params import ParamSpec
from app.physics.robot import Robot, load_robot

__all__ = ["ASPECTS", "FEEDBACK", "JOINT_LAWS", "MODES", "PARAMS", "PATHS", "PER_JOINT", "SCHEMES", "TaskTrack", "load"]

SCHEMES = ("igm", "inverse-jacobian", "transpose-jacobian", "cartesian-fl", "impedance")
FEEDBACK = SCHEMES[1:]           # the schemes that close a loop on x (II.2.2 on): torque mode only
PATHS = ("line", "circle")
PER_JOINT = ("Kp", "Kd", "Ki", "Kp_x", "Kd_x", "wn", "zeta")   # one value, or one per joint (per task axis)
# which scheme takes which of its own parameters (the others are refused with the owners named)
OWNERS = {"Kp": ("igm", "inverse-jacobian"), "Kd": ("igm", "inverse-jacobian"), "Ki": ("igm",),
          "Kp_x": ("transpose-jacobian", "impedance"), "Kd_x": ("transpose-jacobian", "impedance"),
          "wn": ("cartesian-fl",), "zeta": ("cartesian-fl",), "damping": ("inverse-jacobian", "cartesian-fl"),
          "gravity_comp": ("inverse-jacobian", "transpose-jacobian", "impedance"), "model_period": ("cartesian-fl",),
          "wall": ("impedance",), "stiffness": ("impedance",), "wall_damping": ("impedance",),
          "l1_error": SCHEMES}
# every aspect name of the arms' inverse geometric models (app.analysis.kinematics)
ASPECTS = ("elbow up", "elbow down") + tuple(
    f"{arm}, {elbow}, {wrist}" for arm in ("right", "left") for elbow in ("elbow up", "elbow down")
    for wrist in ("no flip", "flip"))

PARAMS: dict[str, ParamSpec] = {p.name: p for p in (
    *(JOINT_PARAMS[name] for name in ("Kp", "Kd", "Ki")),
    ParamSpec("T_move", 0.05, 20.0, "s", "duration of the quintic motion along the path (at most duration)"),
    ParamSpec("l1_error", -0.2, 0.2, "m", "added to link 1's length in the controller's geometric model only"),
    ParamSpec("target_y", -3.0, 3.0, "m", "B's world y, in place of --to's (a lesson's draggable target)"),
    ParamSpec("target_z", -3.0, 3.0, "m", "B's world z, in place of --to's (a lesson's draggable target)"),
    ParamSpec("threshold", 1e-4, 0.5, "", "σ_min below which a pose is singular (m/rad; PUMA mixed m/rad, rad/rad)"),
    ParamSpec("Kp_x", 0.0, 1e6, "N/m", "transpose-Jacobian, impedance: the tip's stiffness per task axis "
              "(PUMA's orientation axes in N·m/rad)"),
    ParamSpec("Kd_x", 0.0, 1e5, "N·s/m", "transpose-Jacobian, impedance: the tip's damping per task axis "
              "(PUMA's orientation axes in N·m·s/rad)"),
    ParamSpec("wn", 0.1, 500.0, "rad/s", "Cartesian feedback linearization: ω_n of each task axis (K_p = ω_n²)"),
    ParamSpec("zeta", 0.0, 10.0, "", "Cartesian feedback linearization: ζ of each task axis (K_d = 2ζω_n)"),
    ParamSpec("damping", 0.0, 0.5, "m", "λ of the damped least-squares inverse Jᵀ(JJᵀ + λ²I)⁻¹ (0: J⁻¹)"),
    ParamSpec("gravity_comp", 0.0, 1.0, "", "1: ĝ(q) added to the torque; 0: not"),
    ParamSpec("model_period", 1e-3, 0.5, "s", "Cartesian feedback linearization: M̂, V̂, Ĝ computed every "
              "model_period (a whole number of control periods), held between"),
    ParamSpec("wall", 0.0, 3.0, "m", "impedance: the wall stands across the path, this far from A along A→B"),
    ParamSpec("stiffness", 1e2, 1e5, "N/m", "impedance: the wall's stiffness K_e"),
    ParamSpec("wall_damping", 0.0, 1e3, "N·s/m", "impedance: the wall's damping B_e"),
    *(JOINT_PARAMS[name] for name in ("period", "dt", "coulomb")),
)}

Point = tuple[float, ...]


@dataclass(frozen=True)
class TaskTrack:
    robot: Robot                         # the robot file's robot: the simulated arm
    x_from: str | Point                  # A: a pose name (its end-effector position) or x, y, z (m, world)
    x_to: str | Point                    # B: the same
    scheme: str = "igm"
    path: str = "line"
    joint_law: str = "pd"                # the joint loops' controller (joint-track's)
    mode: str = "voltage"
    aspect: str | None = None            # None: the aspect of --from's pose (the home pose's for a point)
    orientation: str | Point | None = None   # PUMA: a pose name or roll, pitch, yaw (rad); None: see design
    duration: float = 2.0                # s simulated in all (the motion, then the hold)
    Kp: float | tuple[float, ...] | None = None
    Kd: float | tuple[float, ...] | None = None
    Ki: float | tuple[float, ...] | None = None
    T_move: float = 1.0
    l1_error: float = 0.0
    target_y: float | None = None        # B's world y and z in place of x_to's (None: x_to's)
    target_z: float | None = None
    threshold: float = 1e-2
    Kp_x: float | tuple[float, ...] | None = None     # None: designed at A (design.py)
    Kd_x: float | tuple[float, ...] | None = None
    wn: float | tuple[float, ...] = 20.0
    zeta: float | tuple[float, ...] = 1.0
    damping: float = 0.0
    gravity_comp: float = 1.0
    model_period: float | None = None                 # None: the control period
    wall: float | None = None                         # None: 3/4 of the way from A to B
    stiffness: float = 1e4
    wall_damping: float = 20.0
    period: float = 1e-3
    dt: float = 1e-3
    coulomb: float = 1.0


def load(robot: str, **kw) -> TaskTrack:
    return TaskTrack(robot=load_robot(robot), **kw)


"""Simulating a resolved task-track: the joint loops follow q*(t) (joint-track's simulation, the
arm starting at rest under its loops at q*(0)), then what the end effector did.

Metrics, the tip x = FK(q) of the simulated arm against x*(t) of the path at the same time:
- max_path_error, final_error: |x* − x| (m), largest and at the end; max_off_path: the largest
  distance of x from the path itself (the segment or the arc, m) — the lag along the path left
  out; PUMA: max_orientation_error, the angle of R*ᵀ R (rad);
- peak_joint_speed: per joint (rad/s) "reference" (Plan.peak_speed), "simulated" (max |q̇|) and
  "limit" (model.speed_limits: the motors' no-load speed at v_max, at the link);
- saturated (bool), saturated_fraction (of the time steps, any joint clipped), saturated_joints;
- min_sigma and warnings (watch.py, σ_min of the simulated arm's J at 100 Hz);
- max_joint_error, final_joint_error (q* − q per joint, rad), peak_torque (N·m), peak_voltage (V,
  voltage mode): joint-track's, against q*(t), the IGM of x*(t) on the controller's model (for the
  feedback schemes only a yardstick: their loop is closed on x);
- impedance: contact_force {peak, final, predicted} (N, the wall's normal force; predicted: the
  rest against the wall, contact.equilibrium), first_contact (s), contacts (how many touches).

The feedback schemes (II.2.2 on) run their Cartesian law (feedback.make_law) on the arm in torque
mode, starting at rest where the law holds the arm at A (law(q) = g(q) by Newton: a tip that sags
without ĝ starts sagged).
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from app.control import TimedLaw
from app.experiments.joint_track.simulate import metrics as joint_metrics
from app.experiments.joint_track.simulate import rest_of_law
from app.experiments.joint_track.simulate import simulate as follow_joints
from app.experiments.task_track import watch
from app.experiments.task_track.contact import contact_force, contact_metrics, equilibrium
from app.experiments.task_track.design import Design, resolve
from app.experiments.task_track.feedback import make_law, plane
from app.experiments.task_track.model import controller_robot, speed_limits
from app.experiments.task_track.spec import TaskTrack
from app.physics.contact import WallDisturbance
from app.physics.simulator import SimResult, Simulator


def simulate(exp: TaskTrack, design: Design) -> tuple[SimResult, float]:
    """Run the arm for exp.duration (t = 0 at the start of the motion): (result, µs per step)."""
    if exp.scheme == "igm":
        return follow_joints(design.joints, design.loops, follow=(design.plan, exp.duration, exp.T_move))
    plant = exp.robot.variant()
    law = make_law(exp, design, controller_robot(exp.robot, float(exp.l1_error)))
    q0 = rest_of_law(law, plant, design.plan.q[0])
    q0 = design.plan.q[0] if q0 is None else q0
    timed = TimedLaw(law)
    wall = None if design.wall is None else WallDisturbance(plant, design.wall)
    res = Simulator(plant, mode="torque", dt=exp.dt, coulomb=exp.coulomb).run(
        timed, design.plan, exp.duration, q0=q0, disturbance=wall)
    return res, timed.us_per_step


def tip(robot, Q) -> tuple[np.ndarray, np.ndarray]:
    """(positions (N, 3), rotations (N, 3, 3)) of the end effector at every row of Q."""
    poses = [robot.ee_pose(q) for q in Q]
    return np.array([p[0] for p in poses]), np.array([p[1] for p in poses])


def metrics(exp: TaskTrack, design: Design, res: SimResult) -> dict:
    robot, path, ref = exp.robot, design.path, design.plan
    X, Rot = tip(robot, res.q)
    err = np.linalg.norm(path.sample(res.t)[0] - X, axis=1)
    joints = joint_metrics(design.joints, res)
    out = {"stable": bool(res.stable), "t_unstable": res.t_unstable,
           "max_path_error": float(err.max()), "final_error": float(err[-1]),
           "max_off_path": float(path.off_path(X).max())}
    if ref.rotation is not None:
        out["max_orientation_error"] = max(float(np.linalg.norm(pin.log3(ref.rotation.T @ R))) for R in Rot)
    out["peak_joint_speed"] = {"reference": ref.peak_speed.tolist(),
                               "simulated": np.max(np.abs(res.qd), axis=0).tolist(),
                               "limit": speed_limits(robot).tolist()}
    clipped = res.saturated.any(axis=1)
    out.update(saturated=bool(clipped.any()), saturated_fraction=float(clipped.mean()),
               saturated_joints=joints["saturated_joints"])
    tr = watch.trace(robot, res.t, res.q)
    out["min_sigma"] = tr.least[0]
    out["warnings"] = watch.warnings(tr, exp.threshold)
    out.update(max_joint_error=joints["max_error"], final_joint_error=joints["final_error"],
               peak_torque=joints["peak_torque"])
    if "peak_voltage" in joints:
        out["peak_voltage"] = joints["peak_voltage"]
    if design.wall is not None:
        predicted = equilibrium(design.wall, exp.Kp_x, path.B, plane(robot))[1]
        out.update(contact_metrics(res.t, contact_force(robot, design.wall, res.q, res.qd), predicted))
    return out


def run_job(exp: TaskTrack, extra: Design | None = None) -> tuple[SimResult, dict, float]:
    """One simulation: (result, metrics, controller µs per step). extra: the Design of an already
    resolved request (None: resolve here). A plain function of picklable arguments."""
    if extra is None:
        exp, extra = resolve(exp)
    res, us = simulate(exp, extra)
    return res, metrics(exp, extra, res), us

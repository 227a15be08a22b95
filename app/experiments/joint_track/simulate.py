"""Simulating a resolved joint-track: the two robots (the simulated one with its payload and
mass_scale, the controller's nominal model), the motion, the rest the arm starts from, the run
of the full nonlinear arm, and its tracking metrics (link side, e = q* − q in rad)."""
from __future__ import annotations

import numpy as np

from app.control import TimedLaw
from app.experiments.joint_track.chattering import control_metrics, error_envelope, sliding_metrics
from app.experiments.joint_track.design import resolve
from app.experiments.joint_track.trajectory import motion
from app.experiments.joint_track.lyapunov import hold_metrics, holds_lyapunov
from app.experiments.joint_track.laws import make_law
from app.experiments.joint_track.spec import ADAPTIVE, JointTrack
from app.physics.law import ControlSample
from app.physics.simulator import SimResult, Simulator


def robots(exp: JointTrack):
    """(simulated robot, controller's model): the first carries payload and mass_scale, the
    second is the robot file's nominal robot (same motors)."""
    return exp.robot.variant(exp.payload, exp.mass_scale), exp.robot.variant()


def rest_of_law(law, plant, q_star, tol: float = 1e-12):
    """The q where a stateless torque-mode law, holding q* at rest, gives the simulated arm's
    gravity: law(q) = g(q), by Newton with a difference Jacobian; None if it does not converge."""
    s = ControlSample("torque", np.ones(plant.nq))
    s.q_ref = np.array(q_star, float)

    def f(q):
        s.q, s.y = q, q
        return law.output_sample(s) - plant.gravity(q)

    q = s.q_ref.copy()
    for _ in range(50):
        r = f(q)
        if np.max(np.abs(r)) < tol * (1 + np.max(np.abs(plant.gravity(q)))):
            return q
        h = 1e-7
        J = np.column_stack([(f(q + h * step) - r) / h for step in np.eye(len(q))])
        try:
            q = q - np.linalg.solve(J, r)
        except np.linalg.LinAlgError:
            return None
    return None


def rest_state(exp: JointTrack, loops, plant, model, law=None):
    """Where the arm rests under its loop while q* = q_from holds, before the motion: (q, i, the
    PID's integral term or None), or None when no such rest is found (the arm then starts at
    q_from with no current).

    At rest the drive delivers the simulated robot's gravity g(q) at the link. The law gives
    Kp(θ* − θ) + (its feedforward at rest: xi2 = (R/K_m) r ĝ(q*) of the MODEL for computed torque,
    nothing for pd and feedforward), so q = q* − (r/Kp)((R r/K_m) g(q) − xi) in volts (r = 1,
    R r/K_m = 1 in torque mode), solved by fixed-point iteration; pd-gravity adds ĝ(q) of the model
    at the resting q itself (torque mode: at q* exactly when the model is exact). A PID's integrator carries the
    whole holding command: the arm rests at q* exactly. The I.4 laws on the whole arm
    (feedback-linearization, sliding-mode) are solved as they are: law(q, q̇ = 0) = g(q) by Newton."""
    q0 = np.array(exp.q_from)
    acts = plant.actuators
    volts = exp.mode == "voltage"
    r = np.array([a.r for a in acts]) if volts else np.ones(len(acts))
    hold = np.array([a.R * a.r / a.Km for a in acts]) if volts else np.ones(len(acts))   # link N·m → command
    to_i = np.array([a.r / a.Km for a in acts])                                          # link N·m → A
    if exp.controller == "pid" and all(lp.Ki > 0 for lp in loops):
        g = plant.gravity(q0)
        return q0, to_i * g, hold * g
    if exp.controller in ADAPTIVE:          # a law that learns: it starts from q_from as it is
        return None
    if exp.controller in ("feedback-linearization", "sliding-mode"):
        q = rest_of_law(law, plant, q0) if law is not None else None
        return None if q is None else (q, to_i * plant.gravity(q), None)
    Kp = np.array([lp.Kp for lp in loops])
    if np.any(Kp <= 0):
        return None
    xi = hold * model.gravity(q0) if exp.controller == "computed-torque" else np.zeros_like(q0)
    q = q0.copy()
    for _ in range(200):
        if exp.controller == "pd-gravity":        # ĝ at the measured q (torque mode): the model's gravity there
            xi = model.gravity(q)
        q_new = q0 - r / Kp * (hold * plant.gravity(q) - xi)
        if np.max(np.abs(q_new - q)) < 1e-13:
            return q_new, to_i * plant.gravity(q_new), None
        q = q_new
    return None


def simulate(exp: JointTrack, loops, follow=None, laws: list | None = None) -> tuple[SimResult, float]:
    """Run the arm (t = 0 at the start of the motion): (result, controller µs per step).
    follow: (reference, seconds simulated, end of the motion) instead of exp's own motion (a
    joint reference made elsewhere, e.g. task-track's q*(t) from a Cartesian path). laws: a list
    the law is appended to (to read an adaptive law's estimates after the run)."""
    plant, model = robots(exp)
    ref, total, t_end = motion(exp) if follow is None else follow
    law = make_law(exp, loops, model, ref, t_end)
    if laws is not None:
        laws.append(law)
    rest = rest_state(exp, loops, plant, model, law)
    q0, i0 = (np.array(exp.q_from), None) if rest is None else rest[:2]
    q0 = q0 - np.asarray(exp.start_error, float)       # e(0) = start_error (0: the arm at its rest)
    if rest is not None and rest[2] is not None:
        law.integral0 = rest[2]
    timed = TimedLaw(law)
    sim = Simulator(plant, mode=exp.mode, dt=exp.dt, coulomb=exp.coulomb)
    res = sim.run(timed, ref, total, q0=q0, i0=i0)
    return res, timed.us_per_step


def metrics(exp: JointTrack, res: SimResult) -> dict:
    """Per joint (lists): max |e|, rms e, final e (signed), e = q* − q at the link (rad); peak
    link torque |τ| (N·m); peak |v| (V, voltage mode); saturation of the drive."""
    e = res.error
    sat = res.saturated.any(axis=0)
    out = {"stable": bool(res.stable), "t_unstable": res.t_unstable,
           "max_error": np.max(np.abs(e), axis=0).tolist(),
           "rms_error": np.sqrt(np.mean(e**2, axis=0)).tolist(),
           "final_error": e[-1].tolist(),
           "peak_torque": np.max(np.abs(res.tau), axis=0).tolist()}
    if exp.mode == "voltage":
        out["peak_voltage"] = np.max(np.abs(res.v), axis=0).tolist()
    out["saturated"] = bool(sat.any())
    out["saturated_joints"] = [k + 1 for k in np.flatnonzero(sat)]
    out["worst_max_error"] = max(out["max_error"])
    return out


def estimates(law, plant, rows: int = 200) -> dict:
    """An adaptive law's base parameters: names, the simulated arm's true values, the initial
    and final estimates, and the history (at most `rows` samples) for a chart."""
    t, A = law.history
    every = max(1, len(t) // rows)
    return {"names": list(law.names), "true": law.true_parameters(plant).tolist(), "initial": law.a0.tolist(),
            "final": (A[-1] if len(A) else law.a0).tolist(),
            "history": {"t": t[::every].tolist(), "values": A[::every].tolist()}}


def run_job(exp: JointTrack, extra=None) -> tuple[SimResult, dict, float]:
    """One simulation: (result, metrics, controller µs per step). extra: the loops of an already
    resolved request (None: resolve here). A plain function of picklable arguments."""
    if extra is None:
        exp, extra = resolve(exp)
    laws: list = []
    res, us = simulate(exp, tuple(extra), laws=laws)
    m = metrics(exp, res)
    if exp.controller in ADAPTIVE:
        m["estimates"] = estimates(laws[0], robots(exp)[0])
    m.update(control_metrics(res, exp), error_envelope=error_envelope(res))
    if holds_lyapunov(exp, res):
        m.update(hold_metrics(exp, res, robots(exp)[0], tuple(extra)))
    if exp.controller == "sliding-mode" and res.stable:
        m.update(sliding_metrics(exp, res, motion(exp)[0], *robots(exp)))
    return res, m, us

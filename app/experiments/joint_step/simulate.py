"""Simulating a resolved joint-step: the controllers of every joint, the reference, the rest the
arm starts from, the run of the full nonlinear robot with its motors, and its step metrics."""
from __future__ import annotations

import control as ct
import numpy as np

from app.analysis import linear, settling
from app.control import GravityFeedforward, StateFeedback, make_controller
from app.experiments.joint_step.design import prefilter_time, resolve
from app.experiments.joint_step.observer import knows_load, make_observer_feedback, rest_estimate
from app.experiments.joint_step.spec import CONTROLLERS, STATE_SPACE, JointStep
from app.physics.simulator import SimResult, Simulator
from app.references import FilteredStep, Quintic, Ramp, Step

STEP_BAND = 0.02        # a step has settled within 2 % of its size (the settling time's band)
ERROR_FLOOR = 1e-6      # rad (motor): an error this small counts as settled whatever its swing


def settle_time(loops: list[linear.JointLoop]) -> float:
    """Time to let the arm come to rest under its loops before the step (the integrators of a
    PID take their time): five slowest time constants, between 0.5 s and 5 s."""
    slow = min(min(abs(p.real) for p in linear.closed_loop_poles(lp)) for lp in loops)
    return float(np.clip(5.0 / max(slow, 1e-9), 0.5, 5.0))


def make_joint_controller(exp: JointStep, loops: list[linear.JointLoop]):
    kind = CONTROLLERS[exp.controller][0]
    gains = {"Kp": np.array([lp.Kp for lp in loops]), "Kd": np.array([lp.Kd for lp in loops])}
    if kind == "pid":
        gains["Ki"] = np.array([lp.Ki for lp in loops])
        gains["antiwindup"] = exp.antiwindup
        if exp.controller == "pid_error":
            gains.update(derivative="error", tau=np.array([lp.tau for lp in loops]))
    elif kind == "pd":
        gains["tau"] = np.array([lp.tau for lp in loops])
    elif kind in STATE_SPACE:
        K = np.array([[lp.Kp, lp.Kd] for lp in loops])
        N = K[:, 0]  # the joint is type 1: N = K₁ gives no step error
        if kind != "observer":
            return StateFeedback(exp.period, K, N)
        return make_observer_feedback(exp, loops)
    return make_controller(kind, exp.period, **gains)


def reference_for(exp: JointStep, q0: np.ndarray, t0: float):
    """The motion of the experiment's joint (the others hold q0), starting at t0."""
    k, r = exp.joint, exp.robot.actuators[exp.joint].r
    q1 = q0.copy()
    q1[k] += r * exp.step
    if exp.reference == "ramp":
        rate = np.zeros_like(q0)
        rate[k] = r * exp.rate
        return Ramp(q0, rate, t0=t0)
    if exp.reference == "quintic":
        return Quintic(q0, q1, T=exp.T_move, t0=t0)
    if exp.reference == "pose":
        return Quintic(q0, exp.robot.poses[exp.target_pose], T=exp.T_move, t0=t0)
    if prefilter_time(exp) > 0:
        return FilteredStep(q0, q1, prefilter_time(exp), t0=t0)
    return Step(q0, q1, t0=t0)


def rest_state(exp: JointStep, loops: list[linear.JointLoop], q_ref: np.ndarray, ctrl=None):
    """Where the arm rests under its loops while the reference holds q_ref, the current that
    holds it there and the controller's own state at that rest (a PID's integral term, an
    observer's estimate): (q, i, preload) — apply preload with preload_controller — or None.

    At rest the motors deliver τ = K_m v/(R r) and the load is g(q) + d (less a gravity
    feedforward). Without an integrator v = K_p (θ* − θ): solve q = q* − R r² (g(q) + d)/(K_p K_m)
    by fixed-point iteration (the course's ε_pos, all joints at once); with one, the error is
    zero and the integral term carries v = R r (g(q*) + d)/K_m. An observer-based law (ctrl, the
    controller, gives its matrices) settles where its estimate is a fixed point of its own update,
    x̂ = A x̂ + B v + L (θ − C x̂) with v = N θ* − K x̂, i.e. v = a θ* − b θ per joint; its model
    lacks the load, so x̂ is not the true state there. None when the loop cannot hold the arm at
    rest (K_p = 0 or b ≤ 0, no convergence): the caller then lets the arm settle in simulation."""
    robot = exp.robot
    R = np.array([a.R for a in robot.actuators])
    Km = np.array([a.Km for a in robot.actuators])
    r = np.array([a.r for a in robot.actuators])
    d = np.zeros(robot.nq)
    d[exp.joint] = exp.d_ext

    def load(q):
        return d if exp.gravity_ff else robot.gravity(q) + d

    if CONTROLLERS[exp.controller][0] == "pid" and all(lp.Ki > 0 for lp in loops):
        v = R * r * load(q_ref) / Km
        return q_ref.copy(), v / R, v
    estimate = None
    observer = exp.controller == "observer"
    informed = observer and knows_load(exp)        # an observer whose model carries the load
    if informed and exp.d_ext:
        return None                  # a load the observer does not know: let the arm settle
    if observer and not informed:
        if ctrl is None:
            ctrl = make_joint_controller(exp, loops)
        n_x = ctrl.Ad.shape[-1]
        M = np.linalg.inv(np.eye(n_x) - ctrl.Ad + ctrl.L[:, :, None] * ctrl.Cd[:, None, :])    # per joint
        KM = np.einsum("ji,jik->jk", ctrl.K, M)
        den = 1.0 + np.einsum("jk,jk->j", KM, ctrl.Bd)
        a_gain, b_gain = ctrl.N / den, np.einsum("jk,jk->j", KM, ctrl.L) / den     # v = a θ* − b θ
        if np.any(b_gain <= 0):
            return None
        gain, target = b_gain, q_ref * a_gain / b_gain
    else:
        gain = np.array([lp.Kp for lp in loops])
        if np.any(gain <= 0):
            return None
        target = q_ref
    stiffness = gain * Km / (R * r**2)          # link side, N·m/rad
    q = target.copy()
    for _ in range(100):
        q_new = target - load(q) / stiffness
        if np.max(np.abs(q_new - q)) < 1e-13:
            v = gain * (target - q_new) / r
            if informed:
                return q_new, v / R, rest_estimate(exp, q_new, v / R)
            if observer:
                y = q_new / r
                estimate = np.einsum("jik,jk->ji", M, ctrl.Bd * v[:, None] + ctrl.L * y[:, None])
                return q_new, v / R, estimate
            return q_new, v / R, None
        q = q_new
    return None


def preload_controller(ctrl, preload) -> None:
    """Start the controller from its state at rest (rest_state's third item): a PID's integral
    term or an observer's estimate; nothing for the laws without state."""
    if preload is None:
        return
    if hasattr(ctrl, "estimate0"):
        ctrl.estimate0 = preload
    else:
        ctrl.integral0 = preload


def simulate(exp: JointStep, loops: list[linear.JointLoop]) -> tuple[SimResult, float]:
    """Run the full nonlinear robot with motors. Returns the result with t = 0 at the start of
    the motion, and the link position just before it. The arm starts at rest under its loops:
    from rest_state when it is known, else after settling in simulation (not returned)."""
    robot = exp.robot
    stiction = np.ones(robot.nq)
    stiction[exp.joint] = exp.stiction          # the stepped joint's; the others slide and stick at T_c
    sim = Simulator(robot, mode="voltage", dt=exp.dt, coulomb=exp.coulomb, stiction=stiction)
    ctrl = make_joint_controller(exp, loops)
    q0 = robot.q_home()
    d_vec = np.zeros(robot.nq)
    d_vec[exp.joint] = exp.d_ext
    disturbance = (lambda t, q, qd, qr: d_vec) if exp.d_ext else None
    feedforward = GravityFeedforward(robot.gravity) if exp.gravity_ff else None
    rest = rest_state(exp, loops, q0, ctrl)
    if rest is not None:
        q_start, i_start, preload = rest
        preload_controller(ctrl, preload)
        res = sim.run(ctrl, reference_for(exp, q0, 0.0), exp.duration, q0=q_start, i0=i_start,
                      disturbance=disturbance, feedforward=feedforward, noise_std=exp.noise)
        return res, float(q_start[exp.joint])
    t_pre = settle_time(loops)
    t_pre = round(t_pre / exp.period) * exp.period
    res = sim.run(ctrl, reference_for(exp, q0, t_pre), t_pre + exp.duration, q0=q0,
                  disturbance=disturbance, feedforward=feedforward, noise_std=exp.noise)
    k0 = int(round(t_pre / exp.dt))
    q_before = res.q[min(k0, len(res.q) - 1), exp.joint]
    res = res.since(k0, t_pre)
    return res, q_before


def metrics(exp: JointStep, res: SimResult, q_before: float) -> dict:
    """Step metrics of the stepped joint, motor side, behind the run's verdict (app.analysis.
    settling): only a settled run has a final error, an overshoot, a settling and a rise time.
    A stepped joint must settle within 2 % of its step; a ramp's error, or the error of a joint
    that is not stepped, within 2 % of its largest value. end_error: θ* − θ at the end of the run,
    whatever the verdict (None if the run diverged)."""
    k = exp.joint
    r = res.r[k]
    after = res.t >= 0
    th = res.q[after, k] / r
    err = res.motor_error[after, k]
    sat = res.saturated[after, k]
    out = {"t_unstable": res.t_unstable}
    out["peak_voltage"] = float(np.max(np.abs(res.v[after, k]))) if after.any() else 0.0
    out["saturated"] = bool(sat.any())
    out["saturated_time"] = float(sat.sum() * exp.dt)
    stepped = exp.reference != "ramp" and exp.step != 0
    if stepped:
        y, band = th - q_before / r, STEP_BAND * abs(exp.step)
    else:
        y, band = err, max(STEP_BAND * float(np.max(np.abs(err), initial=0.0)), ERROR_FLOOR)
    stuck = None if res.stuck is None or not res.stuck[:, k].any() else res.stuck[after, k]
    v = settling.verdict(y, sat, band, None if res.stable else (res.reason or ""), stuck)
    out.update(stable=v.stable, settled=v.settled, verdict=v.kind, verdict_text=v.text,
               end_error=float(err[-1]) if res.stable and err.size else None,
               final_error=None, overshoot_pct=None, settling_time=None, rise_time=None)
    if not v.settled:
        return out
    out["final_error"] = float(err[-1])
    if not stepped or abs(y[-1]) <= 1e-9 * abs(exp.step):   # a ramp has an error, not an overshoot;
        return out                                          # nor has a joint not stepped, or not moved
    info = ct.step_info(y, T=res.t[after], yfinal=y[-1])
    out["overshoot_pct"] = float(info["Overshoot"])
    out["settling_time"] = float(info["SettlingTime"])
    out["rise_time"] = float(info["RiseTime"])
    return out


def run_job(exp: JointStep, loops: tuple | None = None) -> tuple[SimResult, float, dict]:
    """Simulate one job here: (result, q before the step, metrics). loops None: resolve the
    experiment first; given loops (an already resolved design) are used as they are. A plain
    function of picklable arguments, so that the page's worker processes can run it."""
    if loops is None:
        exp, loops = resolve(exp)
    res, q_before = simulate(exp, list(loops))
    return res, q_before, metrics(exp, res, q_before)

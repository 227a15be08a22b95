"""Headless experiments: a scenario in, plain numbers out (for `armlab run`, graders and tests).

joint-step: a step of one joint's motor angle under gravity, the other joints held by their own
loops, in voltage mode (DC motors through the gears), compared with the linear prediction of the
course's single-joint model. Everything is in the course's convention: motor side, θ = θ_m = q/r;
gains in V/rad, V·s/rad, V/(rad·s); errors in motor radians.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
import math

import control as ct
import numpy as np

from app.analysis import linear
from app.control import GravityFeedforward, ObserverBasedFeedback, StateFeedback, make_controller
from app.control.state_space import design_observer, joint_state_space, lqr_gains, place_gains
from app.params import ParamError, ParamSpec
from app.physics.robot import Robot, load_robot
from app.physics.simulator import SimResult, Simulator
from app.references import Quintic, Ramp, Step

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
    reference: str = "step"    # step | ramp | quintic (a quintic move of size `step` in T_move)
    #                            | pose (every joint moves to the named pose by a quintic in T_move)
    target_pose: str | None = None
    rate: float = 1.0          # motor rad/s, ramp only
    T_move: float = 0.5
    tau: float = 0.0
    antiwindup: str = "none"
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
    return replace(exp, Kp=loops[k].Kp, Kd=loops[k].Kd, Ki=loops[k].Ki, J_eff=loops[k].J_eff, step=step), loops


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
        observers = []
        for lp in loops:
            sys = joint_model(lp.actuator, lp.J_eff)
            poles = exp.obs_factor * linear.closed_loop_poles(lp)
            if len(set(np.round(poles, 9))) < len(poles):  # a double pole: split it slightly
                poles = poles * np.array([1.0, 1.05])
            observers.append(design_observer(sys, exp.period, poles))
        return ObserverBasedFeedback(exp.period, K, N, observers)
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
    if exp.controller == "observer":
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
            if exp.controller == "observer":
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
    sim = Simulator(robot, mode="voltage", dt=exp.dt, coulomb=exp.coulomb)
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
    """Step metrics of the stepped joint, motor side."""
    k = exp.joint
    r = res.r[k]
    out = {"stable": bool(res.stable), "t_unstable": res.t_unstable}
    after = res.t >= 0
    th = res.q[after, k] / r
    sat = res.saturated[after, k]
    out["peak_voltage"] = float(np.max(np.abs(res.v[after, k]))) if after.any() else 0.0
    out["saturated"] = bool(sat.any())
    out["saturated_time"] = float(sat.sum() * exp.dt)
    if not res.stable or th.size < 3:
        out.update(final_error=None, overshoot_pct=None, settling_time=None, rise_time=None)
        return out
    if exp.reference == "ramp":  # a ramp has an error, not an overshoot or a settling time
        out.update(final_error=float(res.motor_error[-1, k]), overshoot_pct=None, settling_time=None, rise_time=None)
        return out
    y = th - q_before / r
    out["final_error"] = float(res.motor_error[-1, k])
    if exp.step == 0:        # the joint is not stepped (another joint moves): no step metrics
        out.update(overshoot_pct=None, settling_time=None, rise_time=None)
        return out
    info = ct.step_info(y, T=res.t[after], yfinal=y[-1])
    out["overshoot_pct"] = float(info["Overshoot"])
    out["settling_time"] = float(info["SettlingTime"])
    out["rise_time"] = float(info["RiseTime"])
    return out


@dataclass(frozen=True)
class JointStepResult:
    """Everything one run of the experiment produced: the resolved experiment, the loop of the
    stepped joint (linear model), the simulation (t = 0 at the step) and the numbers."""

    exp: JointStep
    loop: linear.JointLoop
    sim: SimResult
    q_before: float
    d0: float
    params: dict
    metrics: dict
    prediction: dict

    def to_dict(self) -> dict:
        return {"params": self.params, "metrics": self.metrics, "prediction": self.prediction}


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


def run_joint_step(exp: JointStep) -> JointStepResult:
    """Resolve the defaults, simulate the robot, predict with the linear model."""
    exp, loops = resolve(exp)
    k = exp.joint
    act = exp.robot.actuators[k]
    d0, d_loop = end_load(exp)
    res, q_before = simulate(exp, loops)
    loop = loops[k]
    params = {
        "robot": exp.robot.name, "joint": k + 1, "controller": exp.controller,
        "convention": "motor side: θ = θ_m = q/r; gains in V/rad, V·s/rad, V/(rad·s); angles and errors in motor rad",
        "Kp": loop.Kp, "Kd": loop.Kd, "Ki": loop.Ki, "r": act.r, "J_eff": loop.J_eff, "B_eff": act.B_eff,
        "Km": act.Km, "Kb": act.Kb, "R": act.R, "L": act.L, "Jm": act.Jm, "Bm": act.Bm,
        "step": exp.step, "step_link_rad": act.r * exp.step, "d0": d0, "v_max": act.v_max,
        "duration": exp.duration, "period": exp.period, "dt": exp.dt, "coulomb": exp.coulomb,
        "reference": exp.reference,
    }
    for name in ("rate", "T_move", "tau", "antiwindup", "noise", "d_ext", "gravity_ff") + \
            (("wn_des", "zeta_des", "obs_factor", "Q_theta", "Q_omega", "R_u") if exp.controller in STATE_SPACE else ()):
        params[name] = getattr(exp, name)
    prediction = linear.prediction(loop, d0=d_loop, step=exp.step)
    if exp.reference == "ramp":
        prediction["eps_vel"] = linear.eps_vel(loop, d_loop, exp.rate)
    return JointStepResult(exp, loop, res, q_before, d0, params, metrics(exp, res, q_before), prediction)


def load(robot: str, **kw) -> JointStep:
    return JointStep(robot=load_robot(robot), **kw)

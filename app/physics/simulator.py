"""Fixed-step, deterministic simulation of the whole robot with its drives.

The robot (pinocchio) carries the reflected rotor inertia J_m/r² on each geared joint, the
reflected motor friction B_m/r² and Coulomb friction T_c/r. Two drive modes:

* ``voltage``: DC motors through the gears (course I.1–I.3). Per joint
  L di/dt = v − R i − K_b θ̇_m and the link receives K_m i / r.
* ``torque``: ideal joint torques (course I.4, II); the current is what an ideal current
  drive would need, i = r τ / K_m.

The controller is sampled every ``control_period`` (an integer number of steps) and its
command held in between (zero-order hold), after saturation at the drive's limit. What the
simulator calls on it is the protocol of app.physics.law: output(t, y*, ẏ*, y, ẏ) for the
chapter I laws, or output_sample(sample) with the whole state and q*, q̇*, q̈* for a law that
asks for it (uses_sample = True).

Integration (step h): the electrical equation and every term linear in q̇ (B_m/r², the
back-emf damping K_b K_m/(r² (R + L/h))) are taken implicitly (backward Euler), the rest of the
rigid-body dynamics explicitly, then q is advanced with the new velocity (symplectic Euler).
The implicit part reduces to one articulated-body solve with the extra diagonal h·B_imp added to
pinocchio's armature, so a stiff motor (L/R far below h, or large reflected damping) costs no
more than a soft one and cannot blow the step up. Dry friction (Coulomb while a joint slides,
static while it sticks) is taken implicitly too, as a small box-constrained problem on the
step's velocities (app.physics.friction): a joint held at rest stays exactly at rest.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np
import pinocchio as pin

from app.physics.friction import DryFriction
from app.physics.law import ControlLaw, ControlSample
from app.references import Reference

# A callable giving a link-side torque vector from (t, q, q̇, q*) — disturbances and feedforwards.
TorqueFn = Callable[[float, np.ndarray, np.ndarray, np.ndarray], np.ndarray]

MODES = ("voltage", "torque")


@dataclass
class SimResult:
    """Logged signals, one row per integration step (t[0] = 0 is the initial state).

    Link side: q, qd, q_ref (the reference at each step's time, not the sample the controller
    holds), error = q_ref − q (rad, rad/s). Motor side: v (V), i (A), tau_m =
    K_m i (N·m). tau = link torque delivered by the drive. u = controller command in its own
    coordinates (V in voltage mode, N·m in torque mode). saturated[k, j] = the drive limit clipped
    joint j's command at that step.
    """

    mode: str
    r: np.ndarray
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    v: np.ndarray
    i: np.ndarray
    tau_m: np.ndarray
    tau: np.ndarray
    u: np.ndarray
    saturated: np.ndarray
    stuck: np.ndarray | None = None   # [k, j]: joint j held at rest by static friction after step k
    stable: bool = True
    t_unstable: float | None = None
    reason: str = ""

    @property
    def error(self) -> np.ndarray:
        return self.q_ref - self.q

    @property
    def motor_error(self) -> np.ndarray:
        """ε = θ* − θ on the motor side (θ_m = q / r), the course's error."""
        return self.error / self.r

    @property
    def theta(self) -> np.ndarray:
        return self.q / self.r

    def since(self, k0: int, t0: float) -> "SimResult":
        """The part of the run from step k0 on, with time counted from t0."""
        names = ("q", "qd", "q_ref", "v", "i", "tau_m", "tau", "u", "saturated", "stuck")
        arrays = {f: getattr(self, f)[k0:] for f in names if getattr(self, f) is not None}
        t_bad = None if self.t_unstable is None else self.t_unstable - t0
        return replace(self, t=self.t[k0:] - t0, t_unstable=t_bad, **arrays)

    def saturation_intervals(self, joint: int) -> list[tuple[float, float]]:
        """[(t_start, t_end), …] during which joint's command was clipped."""
        s = self.saturated[:, joint].astype(np.int8)
        edges = np.flatnonzero(np.diff(np.concatenate(([0], s, [0]))))
        return [(float(self.t[a]), float(self.t[min(b, len(self.t) - 1)])) for a, b in zip(edges[::2], edges[1::2])]


@dataclass
class Simulator:
    robot: object  # app.physics.robot.Robot
    mode: str = "voltage"
    dt: float = 1e-3
    v_max: np.ndarray | None = None
    tau_max: np.ndarray | None = None
    coulomb: float = 1.0  # scale of the robot file's Coulomb friction (0 turns it off)
    stiction: float | np.ndarray = 1.0  # static friction T_s over the Coulomb friction (>= 1; per joint)
    _model: pin.Model = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"unknown drive mode {self.mode!r}; allowed: {', '.join(MODES)}")
        if not self.dt > 0:
            raise ValueError(f"time step must be > 0, got {self.dt!r}")
        if not np.all(np.asarray(self.stiction) >= 1):
            raise ValueError(f"stiction (static over Coulomb friction) must be >= 1, got {self.stiction!r}")
        acts = self.robot.actuators
        h = self.dt
        self.r = np.array([a.r for a in acts])
        self.R = np.array([a.R for a in acts])
        self.L = np.array([a.L for a in acts])
        self.Km = np.array([a.Km for a in acts])
        self.Kb = np.array([a.Kb for a in acts])
        armature = np.array([a.armature for a in acts])
        b_link = np.array([a.link_viscous for a in acts])
        cp, cn = self.coulomb * np.array([a.link_coulomb for a in acts]).T
        self._tc_pos, self._tc_neg = cp, cn
        if self.mode == "voltage":
            self._g_el = 1.0 / (self.L / h + self.R)            # i⁺ = g_el (L i / h + v − K_b θ̇⁺)
            b_imp = b_link + self.Km * self.Kb * self._g_el / self.r**2
        else:
            b_imp = b_link
        self._b_imp = b_imp
        arm_h = armature + h * b_imp
        self._model = self.robot.model.copy()
        self._model.armature = arm_h
        v_lim = np.array([a.v_max for a in acts]) if self.v_max is None else np.broadcast_to(self.v_max, self.r.shape).astype(float)
        self._v_lim = v_lim
        self._tau_lim = (self.Km * v_lim / (self.R * self.r)) if self.tau_max is None else np.broadcast_to(self.tau_max, self.r.shape).astype(float)

    @property
    def limit(self) -> np.ndarray:
        """The drive limit in the controller's units (V or N·m)."""
        return self._v_lim if self.mode == "voltage" else self._tau_lim

    def to_controller(self, q: np.ndarray) -> np.ndarray:
        """Link-side angle → controller coordinates (θ_m = q/r in voltage mode, q in torque mode)."""
        return q / self.r if self.mode == "voltage" else q

    def run(self, controller: ControlLaw, reference: Reference, duration: float,
            q0: np.ndarray | None = None, qd0: np.ndarray | None = None, i0: np.ndarray | None = None,
            disturbance: TorqueFn | None = None, feedforward: TorqueFn | None = None,
            noise_std: float = 0.0, seed: int = 0, blowup: float = 1e3) -> SimResult:
        """Simulate ``duration`` seconds.

        disturbance: a load torque d on the link side (positive d opposes positive motion, as the
        course's d_k does), added to gravity and the other robot efforts.
        feedforward: a link torque added to the command (converted to volts in voltage mode as
        v = R r τ / K_m, the voltage that holds τ at rest).
        noise_std: standard deviation of the position measurement noise, in controller units.
        q0, qd0, i0: the initial state (default: the robot's home pose at rest, no current).
        blowup: the norm of the state [q, q̇, i] (rad, rad/s, A) beyond which the motion is
        declared divergent.
        """
        h = self.dt
        m = max(1, round(controller.period / h))
        if abs(m * h - controller.period) > 1e-9 * controller.period + 1e-12:
            raise ValueError(f"controller period {controller.period} s is not a multiple of the time step {h} s")
        n_steps = int(round(duration / h))
        n = self.r.size
        model, data, aba = self._model, self._model.createData(), pin.aba
        voltage = self.mode == "voltage"
        r, Km = self.r, self.Km
        lim, b_imp = self.limit, self._b_imp
        scale = 1.0 / r if voltage else np.ones(n)
        ff_gain = self.R * r / Km if voltage else np.ones(n)  # link torque → holding voltage
        # The step is linear in the state x = [q, q̇, i] and the held command u, but for the rigid
        # body (see the docstring). With z = [x, u]:
        #   τ_rhs = W z − f_c(q̇) − d,   x⁺ = M z + P q̈,
        # W z = c_u·u + c_i·i − B_imp·q̇, and from q̇⁺ = q̇ + h q̈, q⁺ = q + h q̇⁺,
        # i⁺ = e_i·i + g_el·u − c_q·q̇⁺. Two small matrix products replace a dozen vector ops.
        I = np.eye(n)
        Z = np.zeros((n, n))
        if voltage:
            g_el = self._g_el
            e_i = g_el * self.L / h
            c_i, c_u, c_q = Km / r * e_i, Km / r * g_el, g_el * self.Kb / r
        else:
            g_el, e_i, c_i, c_u, c_q = np.zeros(n), np.zeros(n), np.zeros(n), np.ones(n), np.zeros(n)
        W = np.hstack([Z, -np.diag(b_imp), np.diag(c_i), np.diag(c_u)])
        M = np.block([[I, h * I, Z, Z], [Z, I, Z, Z], [Z, -np.diag(c_q), np.diag(e_i), np.diag(g_el)]])
        P = np.vstack([h * h * I, h * I, -h * np.diag(c_q)])
        friction = DryFriction(self._tc_pos, self._tc_neg, self.stiction * self._tc_pos,
                               self.stiction * self._tc_neg, h)
        dry = friction.any
        neg_lim = -lim
        blow2 = blowup**2

        # zq = [q, q̇, i, u, q̈] in one array: x, q, qd, held, acc are views into it. A step is then
        # acc ← aba(…), x_log[k+1] ← [M P]·zq (written into the log), x ← x_log[k+1].
        zq = np.zeros(5 * n)
        z, acc = zq[:4 * n], zq[4 * n:]
        x, q, qd, held = z[:3 * n], z[:n], z[n:2 * n], z[3 * n:]
        MP = np.hstack([M, P])
        q[:] = self.robot.q_home() if q0 is None else q0
        if qd0 is not None:
            qd[:] = qd0
        if i0 is not None and voltage:
            z[2 * n:3 * n] = i0

        N = n_steps + 1
        n_ctrl = n_steps // m + 1
        x_log = np.zeros((N, 3 * n))
        x_log[0] = x
        stuck_log = np.zeros((N, n), bool)
        if dry:
            friction.start(qd)
            stuck_log[0] = friction.stuck
        demand_log = np.zeros((n_ctrl, n))
        # the reference and the measurement noise at every control sample, computed at once
        t_ctrl = np.arange(n_ctrl) * (m * h)
        ref_q, ref_qd, ref_qdd = reference.sample_many(t_ctrl)
        ref_y, ref_yd = ref_q * scale, ref_qd * scale
        sample = None
        if getattr(controller, "uses_sample", False):  # decided once: the richer entry point
            sample = ControlSample(self.mode, r)
            ref_ydd = ref_qdd * scale
            for arr in (ref_q, ref_qd, ref_qdd, ref_y, ref_yd, ref_ydd):
                arr.flags.writeable = False
            i_now = z[2 * n:3 * n] if voltage else None
        noise = np.random.default_rng(seed).normal(0.0, noise_std, (n_ctrl, n)) if noise_std > 0 else None

        q_ref, _, _ = reference.sample(-h)
        controller.reset(n, (q_ref - q) * scale)
        stable, t_bad, last = True, None, n_steps
        minimum, maximum, dot = np.minimum, np.maximum, np.dot
        output = controller.output
        for k in range(N):
            if k % m == 0:  # controller sample, command held (clipped to the drive) until the next one
                t = k * h
                j = k // m
                q_ref = ref_q[j]
                y = q * scale
                if noise is not None:
                    y += noise[j]
                if sample is None:
                    demand = output(t, ref_y[j], ref_yd[j], y, qd * scale)
                else:
                    s = sample
                    s.t, s.k = t, j
                    s.q_ref, s.qd_ref, s.qdd_ref = ref_q[j], ref_qd[j], ref_qdd[j]
                    s.y_ref, s.y_ref_dot, s.y_ref_ddot = ref_y[j], ref_yd[j], ref_ydd[j]
                    s.y, s.y_dot = y, qd * scale
                    s.q, s.qd = y / scale, qd.copy()
                    s.i = i_now.copy() if voltage else r * held / Km
                    demand = controller.output_sample(s)
                if feedforward is None:
                    minimum(maximum(demand, neg_lim), lim, out=held)
                    controller.commit(held)
                else:  # the controller is told only its own share of what was applied
                    ff = ff_gain * feedforward(t, q, qd, q_ref)
                    demand = demand + ff
                    minimum(maximum(demand, neg_lim), lim, out=held)
                    controller.commit(held - ff)
                demand_log[j] = demand
            if not x.dot(x) < blow2:  # |q|, |q̇| or |i| beyond bound; also catches NaN
                stable, t_bad, last = False, k * h, k
                break
            if k == n_steps:
                break
            # --- one step of the plant over [t, t + h) -------------------------------------
            tau_rhs = W.dot(z)
            if disturbance is not None:
                tau_rhs -= disturbance(k * h, q, qd, q_ref)
            nxt = x_log[k + 1]
            if dry:
                acc[:] = friction.acceleration(model, data, q, qd, tau_rhs)
                dot(MP, zq, out=nxt)
                friction.pin_stuck(nxt[:n], nxt[n:2 * n], q)
                stuck_log[k + 1] = friction.stuck
            else:
                acc[:] = aba(model, data, q, qd, tau_rhs)
                dot(MP, zq, out=nxt)
            x[:] = nxt
        u_log = np.minimum(np.maximum(demand_log, neg_lim), lim)   # what was applied, as in the loop
        reason = "" if stable else "the motion diverged (the state [q, q̇, i] grew without bound)"
        end = last + 1
        rows = np.arange(end) // m            # the control sample acting at each step
        u_steps = u_log[rows]
        q_all, qd_all, i_all = (x_log[:end, a * n:(a + 1) * n] for a in range(3))
        if voltage:
            v = u_steps
        else:
            i_all = r * u_steps / Km
            v = self.R * i_all + self.Kb * qd_all / r
        tau_m = Km * i_all
        # the reference at every step (the controller holds its sample; the motion asked for does not)
        q_ref_log = ref_q[rows] if m == 1 else reference.sample_many(np.arange(end) * h)[0]
        res = SimResult(self.mode, r, np.arange(end) * h, q_all, qd_all, q_ref_log, v, i_all,
                        tau_m, tau_m / r, u_steps, saturated=(u_log != demand_log)[rows],
                        stuck=stuck_log[:end], stable=stable, t_unstable=t_bad, reason=reason)
        if stable and reference.duration <= res.t[-1] / 2:
            _check_growth(res, cycles_ok=bool(getattr(controller, "switches", False)))
        return res


def _check_growth(res: SimResult, cycles_ok: bool = False) -> None:
    """Flag a loop that has not blown up but does not settle either. With the reference at rest
    over the second half of the run, compare the last quarter with the quarter before:
    - the error itself grows by 10 % while large (a real unstable pole, or a slow unstable swing), or
    - the error oscillates (its deviation about the mean changes sign at least three times) and
      the oscillation grows by 20 % (unstable), or stays above 90 % while large (5 % of the
      largest error): a limit cycle, as an unstable loop bounded by the drive's saturation shows.
    A joint still creeping towards its target (e.g. saturated to the end) is none of these, nor is
    a joint that static friction holds at some time of the last quarter: its stick–slip is bounded
    by the friction (an integrator hunting), not an unstable loop. cycles_ok: the law switches
    (sliding mode's sign): a bounded oscillation that does not grow is its chattering, not
    instability; growth beyond the chattering band still is."""
    e = res.error
    N = len(e)
    if N < 40:
        return
    q3, q4 = e[N // 2: 3 * N // 4], e[3 * N // 4:]
    scale = np.max(np.abs(e), axis=0)
    tiny = 1e-6 * (1 + scale)
    m3, m4 = np.max(np.abs(q3), axis=0), np.max(np.abs(q4), axis=0)
    c3, c4 = q3 - q3.mean(axis=0), q4 - q4.mean(axis=0)
    a3, a4 = np.max(np.abs(c3), axis=0), np.max(np.abs(c4), axis=0)
    crossings = np.sum(np.diff(np.sign(c4), axis=0) != 0, axis=0)
    oscillates = crossings >= 3
    drifts = (m4 > 1.1 * m3) & (m4 > 0.05 * scale) & (m4 > tiny)
    grows = oscillates & (a4 > 1.2 * a3) & (a4 > tiny)
    cycles = oscillates & (a4 > 0.9 * a3) & (not cycles_ok) & (a4 > 0.05 * scale) & (scale > 0)
    if cycles_ok:   # chattering: its peaks wander within its band; growth must leave the band
        drifts &= m4 - m3 > a3
        grows &= a4 > 2.0 * a3
    bad = drifts | grows | cycles
    if res.stuck is not None:
        bad &= ~res.stuck[3 * N // 4:].any(axis=0)
    if np.any(bad):
        j = int(np.flatnonzero(bad)[0])
        above = np.flatnonzero(np.abs(c4[:, j]) > 0.9 * a3[j])
        res.stable = False
        res.t_unstable = float(res.t[3 * N // 4 + (above[0] if above.size else 0)])
        res.reason = (f"the error of joint {j + 1} grows (unstable loop)" if drifts[j] or grows[j] else
                      f"joint {j + 1} keeps oscillating and never settles")

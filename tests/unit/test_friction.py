"""Dry friction in the simulator (app.physics.friction): a joint sticks while the torque it needs to
stay at rest is within its static friction, breaks away above it, slides against the Coulomb
friction and stops where the Coulomb friction says — checked on a pendulum without gravity (one
rigid body, I = d_11 + J_m/r²) against the closed-form motion under constant torques, and on the
PUMA 560, whose joints are coupled through M(q)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from app.physics.friction import DryFriction
from app.physics.robot import load_robot
from app.physics.simulator import Simulator
from app.references import Step

TC, TC_NEG = 0.02, 0.03          # motor side, N·m (T_c+ for q̇ > 0, |T_c−| for q̇ < 0)


class Constant:
    """A 'law' that commands a constant torque (torque mode) on every joint."""

    def __init__(self, u, period: float = 1e-3) -> None:
        self.u, self.period = np.atleast_1d(np.asarray(u, float)), period

    def reset(self, n, e0=None) -> None:
        pass

    def output(self, t, y_ref, y_ref_dot, y, y_dot):
        return self.u.copy()

    def commit(self, u_applied) -> None:
        pass


def block(stiction: float = 1.0) -> tuple[Simulator, float, float, float]:
    """The pendulum without gravity and without viscous friction, with dry friction: a rotating
    block. Returns (simulator, I, T_c+, T_c−) on the link side."""
    pend = load_robot("pendulum")
    model = pend.model.copy()
    model.gravity = pin.Motion.Zero()
    act = replace(pend.actuators[0], Bm=0.0, tau_c_pos=TC, tau_c_neg=-TC_NEG)
    robot = replace(pend, model=model, file_model=model, actuators=(act,))
    sim = Simulator(robot, mode="torque", dt=1e-3, tau_max=np.array([1e3]), stiction=stiction)
    q = np.zeros(1)
    inertia = float(pin.crba(model, model.createData(), q)[0, 0]) + act.Jm / act.r**2
    return sim, inertia, TC / act.r, TC_NEG / act.r


def hold(q0):
    return Step(q0=np.asarray(q0, float), q1=np.asarray(q0, float))


@pytest.mark.parametrize("stiction", [1.0, 2.0])
def test_a_joint_at_rest_sticks_below_its_static_friction(stiction):
    sim, _, tc, tcn = block(stiction)
    for tau in (0.99 * stiction * tc, -0.99 * stiction * tcn, 0.5 * tc):
        res = sim.run(Constant(tau), hold([0.0]), 0.5)
        assert np.all(res.q[:, 0] == 0.0) and np.all(res.qd[:, 0] == 0.0), tau
        assert res.stuck[:, 0].all()


@pytest.mark.parametrize("stiction", [1.0, 2.0])
def test_above_it_the_joint_breaks_away_and_accelerates_against_the_coulomb_friction(stiction):
    """q̈ = (τ − T_c)/I once moving: with stiction the excess T_s − T_c is there from the start."""
    sim, inertia, tc, tcn = block(stiction)
    T = 0.3
    for tau, fric in ((1.05 * stiction * tc, tc), (-1.05 * stiction * tcn, -tcn)):
        res = sim.run(Constant(tau), hold([0.0]), T)
        a = (tau - fric) / inertia
        assert not res.stuck[1:, 0].any()
        acc = np.diff(res.qd[:, 0]) / sim.dt
        # the step that breaks away still has the static friction against it, the others T_c
        assert acc[0] == pytest.approx((tau - stiction * fric) / inertia, rel=1e-9)
        assert np.allclose(acc[1:], a, rtol=1e-9), tau
        assert res.q[-1, 0] == pytest.approx(0.5 * a * T**2, rel=0.01)


def test_a_sliding_joint_stops_where_the_coulomb_friction_brings_it_and_stays():
    """From ω₀ with no torque: a uniform deceleration T_c/I, stopping after ω₀ I/T_c at
    ω₀² I/(2 T_c); it then sticks there (the friction cannot push it back)."""
    sim, inertia, tc, tcn = block(stiction=1.5)
    for w0, fric in ((0.2, tc), (-0.2, tcn)):
        res = sim.run(Constant(0.0), hold([0.0]), 1.0, qd0=np.array([w0]))
        # the continuous motion stops after ω₀ I/T_c at ω₀² I/(2 T_c); symplectic Euler (q
        # advanced with the new velocity) arrives h|ω₀|/2 short of it
        t_stop = abs(w0) * inertia / fric
        dist = np.sign(w0) * (w0**2 * inertia / (2 * fric) - sim.dt * abs(w0) / 2)
        moving = np.flatnonzero(res.qd[:, 0] != 0)
        assert res.t[moving[-1]] == pytest.approx(t_stop, abs=2 * sim.dt)
        assert res.q[-1, 0] == pytest.approx(dist, abs=0.1 * sim.dt * abs(w0))
        after = res.t > t_stop + 2 * sim.dt
        assert np.all(res.q[after, 0] == res.q[-1, 0]) and res.stuck[after, 0].all()
        assert np.all(np.sign(res.qd[:, 0]) != -np.sign(w0))       # it never turns back


def test_the_coupled_arm_sticks_as_a_whole_and_a_breakaway_moves_the_others_only_through_M():
    """PUMA 560 in torque mode at qz, gravity compensated: at rest every joint sticks. A waist
    torque above its friction turns the waist; the others stay stuck while the coupling torques
    the waist's acceleration makes on them (−M_{j1} q̈_1) are within their static friction."""
    file = load_robot("puma560")
    puma = file.with_actuators([replace(a, Bm=0.0) for a in file.actuators])   # dry friction only
    sim = Simulator(puma, mode="torque", dt=1e-3, tau_max=np.full(6, 1e4))
    q0 = puma.poses["qz"]
    g = puma.gravity(q0)
    tc1 = puma.actuators[0].link_coulomb[0]
    rest = sim.run(Constant(g), hold(q0), 0.3)
    assert np.all(rest.q == q0) and rest.stuck.all()
    tau = g.copy()
    tau[0] += 1.5 * tc1
    res = sim.run(Constant(tau), hold(q0), 0.3)
    assert res.q[-1, 0] > q0[0] + 1e-3
    M = puma.mass_matrix(q0) + np.diag([a.armature for a in puma.actuators])
    acc = np.linalg.solve(M[:1, :1], [0.5 * tc1])[0]        # the others held: the waist alone
    assert res.q[-1, 0] - q0[0] == pytest.approx(0.5 * acc * 0.3 * 0.301, rel=0.02)
    coupling = np.abs(M[1:, 0] * acc)
    held = coupling < np.array([a.link_coulomb[0] for a in puma.actuators[1:]])
    assert held.all()                                      # so every other joint stays where it was
    assert np.all(res.q[:, 1:] == q0[1:])


def test_box_problem_conditions_on_random_coupled_steps():
    """On random states of the PUMA (some joints stuck, at rest; the others sliding), the step's
    friction meets the stick/slip conditions on every joint, and the fast guesses (the same
    joints stuck, every sliding joint keeping its direction) give the box problem's solution
    whenever they are taken: the problem has one solution."""
    puma = load_robot("puma560")
    model = puma.model.copy()
    model.armature = np.array([a.armature for a in puma.actuators])
    data = model.createData()
    rng = np.random.default_rng(3)
    tc = np.array([a.link_coulomb[0] for a in puma.actuators])
    h = 1e-3
    paths = set()
    for _ in range(200):
        before = rng.random(6) < rng.choice([0.0, 0.4, 0.8, 1.0])
        q, qd = rng.uniform(-1, 1, 6), np.where(before, 0.0, rng.normal(0, 0.05, 6))
        tau = puma.gravity(q) + rng.normal(0, 0.8, 6) * tc
        fr, box = (DryFriction(tc, tc, 1.5 * tc, 1.5 * tc, h) for _ in range(2))
        fr.stuck = box.stuck = before
        acc = fr.acceleration(model, data, q, qd, tau.copy())
        acc_box = box._solve(model, data, q, qd, tau.copy())
        paths.add((bool(before.any()), bool(fr.stuck.any())))
        assert np.array_equal(fr.stuck, box.stuck)
        now = fr.stuck
        assert np.allclose(acc[~now], acc_box[~now], rtol=1e-8, atol=1e-9)
        assert np.allclose(qd[now] + h * acc[now], 0.0, atol=1e-12)   # pin_stuck makes it exact
        v = qd + h * acc_box
        M = pin.crba(model, data, q)
        f = tau - pin.nonLinearEffects(model, data, q, qd) - M @ acc_box   # the friction applied
        bound = np.where(before, 1.5 * tc, tc)     # static for the joints stuck before the step
        assert np.all(np.abs(f) <= bound * (1 + 1e-9) + 1e-9)
        assert np.allclose(f[~now], np.sign(v[~now]) * bound[~now], rtol=1e-6, atol=1e-8)
        assert np.allclose(v[now], 0.0, rtol=0, atol=1e-15)
    assert len(paths) == 4        # stuck before or not, stuck after or not: every case was met


def test_pinocchio_fills_the_whole_mass_matrix_and_its_inverse():
    """The friction code reads crba's and computeMinverse's matrices whole (pinocchio 4.1)."""
    puma = load_robot("puma560")
    model = puma.model.copy()
    data = model.createData()
    q = np.array([0.3, -0.7, 1.1, 0.2, -0.4, 0.9])
    M = pin.crba(model, data, q).copy()
    Mi = pin.computeMinverse(model, data, q).copy()
    assert np.array_equal(M, M.T) and np.allclose(Mi, Mi.T, rtol=0, atol=1e-12)
    assert np.allclose(M @ Mi, np.eye(6), atol=1e-9)

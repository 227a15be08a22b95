"""Feedforward ξ₁ and computed torque ξ₂ (course I.3) against the formulas, independent inverse
dynamics (crba, Coriolis, gravity) and simulation of the PUMA 560."""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from app.control import (PD, PID, ComputedTorque, Feedforward, GravityOnly, LookupTable, NewtonEuler,
                         PDTacho, StateFeedback, TimedLaw)
from app.physics.law import ControlSample
from app.physics.robot import load_robot
from app.physics.simulator import Simulator
from app.references import Quintic

T = 1e-3


def motor(robot):
    """r, R, K_m, J_m, B_eff per joint, read from the robot file's actuators."""
    acts = robot.actuators
    return tuple(np.array([getattr(a, f) for a in acts]) for f in ("r", "R", "Km", "Jm", "B_eff"))


def sample_at(robot, q, qd, qdd, t=0.0, y=None, y_dot=None):
    """A voltage-mode sample with the reference (q*, q̇*, q̈*); the measurement y defaults to y*."""
    r = motor(robot)[0]
    s = ControlSample("voltage", r)
    s.t = t
    s.q_ref, s.qd_ref, s.qdd_ref = q, qd, qdd
    s.y_ref, s.y_ref_dot, s.y_ref_ddot = q / r, qd / r, qdd / r
    s.y = s.y_ref if y is None else y
    s.y_dot = s.y_ref_dot if y_dot is None else y_dot
    s.q, s.qd = s.y * r, s.y_dot * r
    return s


def random_states(robot, n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = robot.q_lower + (robot.q_upper - robot.q_lower) * rng.random(robot.nq)
        yield q, rng.normal(size=robot.nq), rng.normal(size=robot.nq) * 3


def tacho_gains(robot):
    """Per-joint tacho PD from the ζ = 1 rule of the lessons' defaults (ω_n = max(30, B_eff/J_eff),
    K_p = ω_n² J_eff R/K_m, K_d = (2 √(K_p K_m/R J_eff) − B_eff) R/K_m), J_eff the mean over the limits."""
    Kp, Kd = [], []
    for k, a in enumerate(robot.actuators):
        J = robot.j_eff_range(k).mean
        wn = max(30.0, a.B_eff / J)
        kp = wn**2 * J * a.R / a.Km
        Kp.append(kp)
        Kd.append(max(0.0, (2 * math.sqrt(kp * a.Km / a.R * J) - a.B_eff) * a.R / a.Km))
    return np.array(Kp), np.array(Kd)


# --- ξ₁ -------------------------------------------------------------------------------------------
def test_xi1_is_the_reference_through_the_inverse_reduced_model(planar):
    r, R, Km, Jm, B_eff = motor(planar)
    J_eff = np.array([planar.j_eff_range(k).mean for k in range(2)])
    Kp, Kd = np.array([4.0, 2.0]), np.array([0.1, 0.05])
    q, qd, qdd = np.array([0.3, -0.4]), np.array([0.5, -1.0]), np.array([2.0, 3.0])
    th_d, th_dd = qd / r, qdd / r
    expected = R / Km * (J_eff * th_dd + B_eff * th_d)
    y, y_dot = q / r + 0.01, th_d - 0.2                  # some tracking error
    for feedback, extra in ((PDTacho(T, Kp, Kd), Kd * th_d), (PD(T, Kp, Kd), 0.0),
                            (PID(T, Kp, 1.0, Kd), Kd * th_d), (PID(T, Kp, 1.0, Kd, derivative="error"), 0.0)):
        law = Feedforward(feedback, planar)
        law.reset(2)
        feedback.reset(2)
        s = sample_at(planar, q, qd, qdd, y=y, y_dot=y_dot)
        u_fb = feedback.output(0.0, s.y_ref, s.y_ref_dot, y, y_dot)
        np.testing.assert_allclose(law.xi1(s), expected + extra, rtol=1e-13)
        np.testing.assert_allclose(law.output_sample(s), u_fb + expected + extra, rtol=1e-13)


def track_reduced_model(Kd_tacho=None) -> tuple[float, float, float]:
    """A tacho PD + ξ₁ on the reduced model itself (J_eff = J_m, no link: d = 0), integrated
    finely: (max |θ* − θ|, the PD's velocity lag (B_eff + K_d K_m/R) max θ̇*/(K_p K_m/R), the
    part K_d max θ̇* / K_p of it that the K_d θ̇* term removes)."""
    robot = load_robot("pendulum")
    a = robot.actuators[0]
    J, Kp, Kd, k, h = a.Jm, 5.0, 0.05, a.Km / a.R, 1e-5
    ref = Quintic([0.0], [20.0], T=0.5)
    ts = np.arange(0, 0.6, h)
    th_ref, thd_ref, thdd_ref = ref.sample_many(ts)
    law = Feedforward(PDTacho(h, Kp, Kd), robot, J_eff=J, Kd_tacho=Kd_tacho)
    law.reset(1)
    th, thd, worst = np.zeros(1), np.zeros(1), 0.0
    s = ControlSample("voltage", np.ones(1))
    for j, t in enumerate(ts):
        worst = max(worst, abs(th_ref[j, 0] - th[0]))
        s.t, s.y_ref, s.y_ref_dot, s.y_ref_ddot, s.y, s.y_dot = t, th_ref[j], thd_ref[j], thdd_ref[j], th, thd
        v = law.output_sample(s)
        law.commit(v)
        thdd = (k * v - a.B_eff * thd) / J           # J θ̈ + B_eff θ̇ = (K_m/R) v
        thd = thd + h * thdd
        th = th + h * thd
    v_max = np.abs(thd_ref).max()
    return worst, (a.B_eff + Kd * k) * v_max / (Kp * k), Kd * v_max / Kp


def test_xi1_with_tacho_leaves_an_error_dynamics_free_of_the_reference():
    worst, lag, kd_part = track_reduced_model()
    assert lag > 1.0 and worst < 1e-3 * lag          # measured 1.1e-4 rad against a 4.3 rad lag
    # without the K_d θ̇* term the error is driven by K_d θ̇*/K_p (quasi-statically)
    worst0, _, _ = track_reduced_model(Kd_tacho=0.0)
    assert worst0 == pytest.approx(kd_part, rel=0.15)


# --- ξ₂ -------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["puma560", "planar2r"])
def test_xi2_newton_euler_is_the_inverse_dynamics_minus_what_j_eff_holds(name):
    robot = load_robot(name)
    r, R, Km, Jm, B_eff = motor(robot)
    data = robot.model.createData()
    law = ComputedTorque(PDTacho(T, 1.0, 0.0), robot, NewtonEuler(robot))
    for q, qd, qdd in random_states(robot, 6, seed=11):
        D = pin.crba(robot.model, data, q)
        D = np.triu(D) + np.triu(D, 1).T
        C = pin.computeCoriolisMatrix(robot.model, data, q, qd)
        g = pin.computeGeneralizedGravity(robot.model, data, q)
        tau = D @ qdd + C @ qd + g                    # links only: the model has no armature
        s = sample_at(robot, q, qd, qdd)
        d = tau - (law.J_eff - Jm) / r**2 * qdd
        np.testing.assert_allclose(law.xi2(s), R / Km * r * d, rtol=1e-10, atol=1e-12)
        # ξ₁ + ξ₂ is the whole inverse dynamics at the motor, J_m counted once
        whole = R / Km * (Jm * qdd / r + B_eff * qd / r + r * tau)
        np.testing.assert_allclose(law.xi1(s) + law.xi2(s) - law.Kd_tacho * qd / r, whole, rtol=1e-10, atol=1e-12)
    assert not np.any(robot.model.armature)


def test_with_the_poses_own_j_eff_xi2_is_the_courses_d_k(planar):
    """J_eff = J_m + r² d_kk(q*) makes d_k = Σ_{j≠k} d_kj q̈*_j + Σ_l c_kl q̇*_l + g_k (Robot.disturbance)."""
    r, R, Km, Jm, _ = motor(planar)
    for q, qd, qdd in random_states(planar, 5, seed=12):
        J_eff = Jm + r**2 * np.diag(planar.mass_matrix(q))
        law = ComputedTorque(PD(T, 1.0, 0.0), planar, NewtonEuler(planar), J_eff=J_eff)
        d = [planar.disturbance(k, q, qd, qdd) for k in range(2)]
        np.testing.assert_allclose(law.d(sample_at(planar, q, qd, qdd)), d, rtol=1e-10, atol=1e-12)


def test_gravity_only_xi2(puma):
    r, R, Km, _, _ = motor(puma)
    law = ComputedTorque(PDTacho(T, 1.0, 0.0), puma, GravityOnly(puma))
    for q, qd, qdd in random_states(puma, 3, seed=13):
        np.testing.assert_allclose(law.xi2(sample_at(puma, q, qd, qdd)), R / Km * r * puma.gravity(q),
                                   rtol=1e-12, atol=1e-14)


def test_table_interpolation_error_falls_as_one_over_n_squared(puma):
    ref = Quintic(puma.poses["qz"], puma.poses["qs"], T=1.0)
    ts = np.linspace(-0.1, 1.2, 2601)
    ne = NewtonEuler(puma)
    exact = np.array([ne.torque(t, *row) for t, row in zip(ts, zip(*ref.sample_many(ts)))])
    err = {}
    for N in (10, 50, 200):
        table = LookupTable(puma, ref, N)
        err[N] = np.abs(np.array([table.torque(t, None, None, None) for t in ts]) - exact).max()
    # h = T/(N − 1): (49/9)² = 29.6 and (199/49)² = 16.5 for an O(h²) error; O(h) would give 5.4, 4.1
    assert err[10] / err[50] > 0.6 * (49 / 9) ** 2
    assert err[50] / err[200] > 0.6 * (199 / 49) ** 2
    assert err[200] < 1e-2 * np.abs(exact).max()
    with pytest.raises(ValueError, match="t_end"):
        LookupTable(puma, type("Forever", (), {"duration": math.inf})(), 10)


# --- the feedback law keeps its own share ----------------------------------------------------------
def test_the_wrapped_pid_integrates_its_own_share_only(planar):
    Ki, Tt = 40.0, 0.05
    pid = PID(T, 2.0, Ki, 0.02, antiwindup="backcalc", Tt=Tt)
    law = ComputedTorque(pid, planar, NewtonEuler(planar))
    law.reset(2)
    q, qd, qdd = np.array([0.5, -0.8]), np.array([1.0, 0.5]), np.array([4.0, -2.0])
    s = sample_at(planar, q, qd, qdd, y=q / motor(planar)[0] + 0.3)
    u = law.output_sample(s)
    xi = law.xi1(s) + law.xi2(s)
    u_fb = u - xi
    u_applied = u - 1.5                               # the drive clipped 1.5 V off
    law.commit(u_applied)
    e = -0.3
    # back-calculation: I ← T (Ki e + (u_applied_fb − u_fb)/Tt), with u_applied_fb = u_applied − ξ
    np.testing.assert_allclose(pid.integral, T * (Ki * e + (u_applied - xi - u_fb) / Tt), rtol=1e-12)


def test_unknown_velocity_feedback_needs_kd_tacho(planar):
    sf = StateFeedback(T, K=[[1.0, 0.1]], N=1.0)
    with pytest.raises(TypeError, match="Kd_tacho"):
        Feedforward(sf, planar)
    assert np.array_equal(Feedforward(sf, planar, Kd_tacho=0.1).Kd_tacho, [0.1, 0.1])


def test_feedforward_laws_work_in_voltage_mode_only(planar):
    sim = Simulator(planar, mode="torque", dt=T)
    with pytest.raises(ValueError, match="voltage"):
        sim.run(Feedforward(PDTacho(T, 1.0, 0.0), planar), Quintic(planar.q_home(), planar.q_home(), 1.0), 0.01)


# --- the PUMA 560 moving qz → qs ------------------------------------------------------------------
def run_puma(puma, truth, laws):
    """Max |q* − q| (rad, any joint) of each law, the Simulator at 1 kHz, voltage mode."""
    ref = Quintic(puma.poses["qz"], puma.poses["qs"], T=1.0)
    sim = Simulator(truth, mode="voltage", dt=T)
    out = {}
    for name, law in laws.items():
        res = sim.run(law, ref, 1.5, q0=puma.poses["qz"])
        assert res.stable and not res.saturated.any(), name
        out[name] = float(np.abs(res.error).max())
    return out


def puma_laws(puma):
    Kp, Kd = tacho_gains(puma)
    return {"pd": PDTacho(T, Kp, Kd), "xi1": Feedforward(PDTacho(T, Kp, Kd), puma),
            "ct": ComputedTorque(PDTacho(T, Kp, Kd), puma, NewtonEuler(puma)),
            "table": ComputedTorque(PDTacho(T, Kp, Kd), puma, LookupTable(puma, Quintic(
                puma.poses["qz"], puma.poses["qs"], T=1.0), 200))}


def test_computed_torque_cuts_the_pd_tracking_error_on_the_puma(puma):
    e = run_puma(puma, puma, puma_laws(puma))
    # measured: pd 0.056, ξ₁ 1.5e-3, ct 5.7e-4 rad (what is left: Coulomb friction, L/R, sampling)
    assert e["pd"] > 3 * e["ct"]
    assert e["ct"] < e["xi1"] < e["pd"]
    assert e["table"] == pytest.approx(e["ct"], rel=0.05)
    assert e["pd"] > 0.02                              # the motion does load the joints


def test_computed_torque_still_beats_pd_with_an_unknown_payload(puma):
    e = run_puma(puma, puma.variant(payload=5.0), puma_laws(puma))
    # measured: pd 0.055, ct 2.4e-3 rad: the 5 kg the model lacks is fought by the feedback alone
    assert e["pd"] > 3 * e["ct"]
    exact = run_puma(puma, puma, {"ct": puma_laws(puma)["ct"]})["ct"]
    assert e["ct"] > 2 * exact                         # the mismatch does cost something


def test_timed_law_counts_every_step_and_changes_nothing(puma):
    ref = Quintic(puma.poses["qz"], puma.poses["qs"], T=0.2)
    sim = Simulator(puma, mode="voltage", dt=T)
    Kp, Kd = tacho_gains(puma)
    plain = sim.run(ComputedTorque(PDTacho(T, Kp, Kd), puma, NewtonEuler(puma)), ref, 0.3)
    timed = TimedLaw(ComputedTorque(PDTacho(T, Kp, Kd), puma, NewtonEuler(puma)))
    res = sim.run(timed, ref, 0.3)
    np.testing.assert_array_equal(res.q, plain.q)
    assert timed.steps == 301                          # one commit per control sample, t = 0 … 0.3 s
    assert 0 < timed.us_per_step < 1e4

"""Controllers against the course formulas (I.2.2–I.2.4) and independent computations."""
from __future__ import annotations

import math
from dataclasses import astuple

import control as ct
import numpy as np
import pytest
from scipy.linalg import solve_continuous_are

from app.control import (PD, PID, GravityFeedforward, ObserverBasedFeedback, P, PDTacho, PIDParallel,
                         PIDSeries, PIDStandard, StateFeedback, design_observer, joint_state_space,
                         joint_state_space_with_current, lqr_gains, make_controller, place_gains,
                         reference_gain, symmetric_optimum)
from app.physics.motor import Actuator

W = np.logspace(-3, 3, 301)  # rad/s
MOTOR = Actuator(R=1.2, L=1.5e-3, Km=0.06, Kb=0.06, Jm=2e-5, Bm=1e-5, r=0.01)
JEFF = MOTOR.Jm + MOTOR.r**2 * 0.8  # motor side, d_kk = 0.8 kg m²


def fresp(sys: ct.TransferFunction, w: np.ndarray = W) -> np.ndarray:
    return np.array([complex(sys(1j * wi)) for wi in w])


def run(ctrl, y_ref, y=None, y_dot=None, clip=np.inf):
    """Drive a controller open loop with sampled signals (arrays of shape (steps, n))."""
    y = np.zeros_like(y_ref) if y is None else y
    y_dot = np.zeros_like(y_ref) if y_dot is None else y_dot
    out = []
    for k in range(len(y_ref)):
        u = ctrl.output(k * ctrl.period, y_ref[k], np.zeros_like(y_ref[k]), y[k], y_dot[k])
        ctrl.commit(np.clip(u, -clip, clip))
        out.append(u)
    return np.array(out)


# --- PID forms -------------------------------------------------------------------------------
STD = PIDStandard(k=2.5, Ti=0.8, Td=0.05)  # Ti > 4 Td: real zeros


@pytest.mark.parametrize("form", [STD, STD.to_parallel(), STD.to_series()])
def test_pid_form_round_trips(form):
    for path in (("to_standard", "to_parallel"), ("to_parallel", "to_series"),
                 ("to_series", "to_standard"), ("to_standard", "to_series"),
                 ("to_series", "to_parallel"), ("to_parallel", "to_standard")):
        back = form
        for step in path:
            back = getattr(back, step)()
        back = {PIDStandard: back.to_standard, PIDParallel: back.to_parallel, PIDSeries: back.to_series}[type(form)]()
        assert type(back) is type(form)
        assert astuple(back) == pytest.approx(astuple(form), rel=1e-12)


def test_pid_form_conversion_formulas():
    par = STD.to_parallel()
    assert (par.Kp, par.Ki, par.Kd) == pytest.approx((2.5, 2.5 / 0.8, 2.5 * 0.05), rel=1e-15)
    ser = PIDSeries(k=1.5, Ti=0.6, Td=0.1).to_standard()
    assert (ser.k, ser.Ti, ser.Td) == pytest.approx((1.5 * 0.7 / 0.6, 0.7, 0.06 / 0.7), rel=1e-15)


def test_pid_forms_have_equal_frequency_responses_when_converted():
    s = 1j * W
    formula = STD.k * (1 + 1 / (STD.Ti * s) + STD.Td * s)
    for form in (STD, STD.to_parallel(), STD.to_series()):
        np.testing.assert_allclose(fresp(form.transfer_function()), formula, rtol=1e-9)


def test_series_zeros_are_minus_inverse_times():
    ser = STD.to_series()
    np.testing.assert_allclose(ser.zeros(), [-1 / ser.Ti, -1 / ser.Td], rtol=1e-15)
    for form in (STD, STD.to_parallel()):
        np.testing.assert_allclose(np.sort(form.zeros()), np.sort(ser.zeros()), rtol=1e-12)
    np.testing.assert_allclose(np.sort(ct.zeros(ser.transfer_function()).real), np.sort(ser.zeros()), rtol=1e-9)


def test_complex_zeros_refuse_series_form():
    pid = PIDStandard(k=1.0, Ti=0.3, Td=0.1)  # Ti < 4 Td
    assert np.all(np.abs(pid.zeros().imag) > 0)
    msg = r"the series form has real zeros only; this PID's zeros are complex \(Ti < 4 Td"
    with pytest.raises(ValueError, match=msg):
        pid.to_series()
    with pytest.raises(ValueError, match=msg):
        pid.to_parallel().to_series()


def test_double_real_zero_converts():
    ser = PIDStandard(k=2.0, Ti=0.4, Td=0.1).to_series()  # Ti = 4 Td
    assert (ser.k, ser.Ti, ser.Td) == pytest.approx((1.0, 0.2, 0.2), rel=1e-15)
    np.testing.assert_allclose(ser.zeros(), [-5.0, -5.0], rtol=1e-15)


def test_series_and_standard_with_same_numbers_are_not_equivalent():
    k, Ti, Td = 2.0, 1.0, 0.1
    a = fresp(PIDSeries(k, Ti, Td).transfer_function())
    b = fresp(PIDStandard(k, Ti, Td).transfer_function())
    assert np.max(np.abs(a - b) / np.abs(b)) > 0.05  # the series gain is k(Ti + Td)/Ti: 10 % larger


# --- P, PD, tachometer -----------------------------------------------------------------------
def test_p_output():
    ctrl = P(1e-3, Kp=[2.0, 3.0])
    ctrl.reset(2)
    u = ctrl.output(0.0, np.array([1.0, -1.0]), np.zeros(2), np.array([0.5, 0.0]), np.zeros(2))
    np.testing.assert_array_equal(u, [1.0, -3.0])


def test_pd_follows_continuous_law_within_backward_difference_error():
    """(e_k − e_{k−1})/T = ė_k − (T/2) ë_k + (T²/6) e'''(ξ): |u − (Kp e + Kd ė)| ≤ Kd (T ω²/2 + T² ω³/6)."""
    T, w, Kp, Kd = 1e-3, 10.0, 4.0, 0.7  # ωT = 0.01
    t = np.arange(2000) * T
    ctrl = PD(T, Kp, Kd)
    ctrl.reset(1, e0=np.array([math.sin(-w * T)]))  # the sine was already running before t = 0
    u = run(ctrl, np.sin(w * t)[:, None])[:, 0]
    err = np.abs(u - (Kp * np.sin(w * t) + Kd * w * np.cos(w * t)))
    bound = Kd * (T * w**2 / 2 + T**2 * w**3 / 6)
    assert err.max() <= bound
    assert err.max() >= 0.9 * Kd * T * w**2 / 2  # the error really is the O(T) term


def test_filtered_pd_sinusoidal_gain_and_phase():
    T, w, Kp, Kd, tau = 1e-3, 2.0, 3.0, 0.5, 0.2
    t = np.arange(20000) * T
    ctrl = PD(T, Kp, Kd, tau)
    ctrl.reset(1)
    u = run(ctrl, np.sin(w * t)[:, None])[:, 0]
    last = slice(-5000, None)  # the filter transient (τ/(τ+T))^k is below 1e-10 here
    (a, b), *_ = np.linalg.lstsq(np.column_stack([np.sin(w * t[last]), np.cos(w * t[last])]), u[last], rcond=None)
    measured = a + 1j * b  # u = Im(measured · e^{jωt})
    z = np.exp(1j * w * T)
    discrete = Kp + Kd * (1 - 1 / z) / (tau + T - tau / z)
    assert measured == pytest.approx(discrete, rel=1e-9)
    continuous = Kp + Kd * 1j * w / (1 + tau * 1j * w)
    assert complex(ctrl.transfer_function()(1j * w)) == pytest.approx(continuous, rel=1e-12)
    # backward Euler: s ≈ (1 − e^{−sT})/T = s (1 − sT/2 + …), relative error ≤ ωT
    assert abs(measured) == pytest.approx(abs(continuous), rel=w * T)
    assert abs(np.angle(measured) - np.angle(continuous)) <= w * T


@pytest.mark.parametrize("tau", [0.0, 0.01])
def test_pd_step_gives_sampled_impulse(tau):
    T, Kp, Kd, A = 1e-3, 5.0, 0.3, 0.2
    ctrl = PD(T, Kp, Kd, tau)
    ctrl.reset(1)
    u = run(ctrl, np.full((3, 1), A))[:, 0]
    assert u[0] == pytest.approx(Kp * A + Kd * A / (tau + T), rel=1e-14)
    assert u[1] == pytest.approx(Kp * A + tau / (tau + T) * Kd * A / (tau + T), rel=1e-14)


def test_phase_lead_is_pd_over_first_order():
    k, Td, tau = 2.0, 0.1, 0.02
    lead = PD.phase_lead(1e-3, k, Td, tau).transfer_function()
    np.testing.assert_allclose(fresp(lead), k * (1 + Td * 1j * W) / (1 + tau * 1j * W), rtol=1e-12)


def test_tacho_output_is_exact_and_ignores_reference_rate():
    rng = np.random.default_rng(0)
    Kp, Kd = rng.uniform(1, 5, 3), rng.uniform(0.1, 1, 3)
    y_ref, y, y_dot = rng.normal(size=(3, 3))
    ctrl = PDTacho(1e-3, Kp, Kd)
    ctrl.reset(3)
    u = ctrl.output(0.0, y_ref, rng.normal(size=3), y, y_dot)
    np.testing.assert_array_equal(u, Kp * (y_ref - y) - Kd * y_dot)


def test_tacho_closed_loop_is_pd_closed_loop_without_the_zero():
    """Course: F_PD(s) = F_TACHO(s) (1 + T_d s), with C_y = Kp + Kd s for both."""
    Kp, Kd = 40.0, 0.8
    G = MOTOR.tf_theta_v_reduced(JEFF)
    tacho, pd = PDTacho(1e-3, Kp, Kd), PD(1e-3, Kp, Kd)
    F = {c: G * c.reference_transfer_function() / (1 + G * c.transfer_function()) for c in (tacho, pd)}
    np.testing.assert_allclose(fresp(F[pd]), fresp(F[tacho]) * (1 + Kd / Kp * 1j * W), rtol=1e-9)


# --- PID -------------------------------------------------------------------------------------
def test_pid_integral_of_constant_error_is_exact():
    T, Kp, Ki, e, N = 1e-3, 2.0, 7.0, 0.3, 250
    ctrl = PID(T, Kp, Ki)
    ctrl.reset(1)
    run(ctrl, np.full((N, 1), e))
    assert ctrl.integral[0] == pytest.approx(Ki * e * N * T, rel=1e-12)
    u = ctrl.output(N * T, np.array([e]), np.zeros(1), np.zeros(1), np.zeros(1))
    assert u[0] == pytest.approx(Kp * e + Ki * e * N * T, rel=1e-12)


def test_pid_derivative_on_measurement_and_on_error():
    T, Kp, Ki, Kd = 1e-3, 2.0, 1.0, 0.4
    meas = PID(T, Kp, Ki, Kd)
    meas.reset(1)
    u = meas.output(0.0, np.array([1.0]), np.zeros(1), np.array([0.2]), np.array([3.0]))
    assert u[0] == pytest.approx(Kp * 0.8 - Kd * 3.0, rel=1e-15)
    err = PID(T, Kp, Ki, Kd, derivative="error")
    err.reset(1)
    u = err.output(0.0, np.array([1.0]), np.zeros(1), np.zeros(1), np.array([3.0]))
    assert u[0] == pytest.approx(Kp + Kd / T, rel=1e-15)


def test_pid_transfer_functions():
    Kp, Ki, Kd, tau = 2.0, 1.5, 0.3, 0.01
    s = 1j * W
    meas = PID(1e-3, Kp, Ki, Kd)
    np.testing.assert_allclose(fresp(meas.transfer_function()), Kp + Ki / s + Kd * s, rtol=1e-12)
    np.testing.assert_allclose(fresp(meas.reference_transfer_function()), Kp + Ki / s, rtol=1e-12)
    err = PID(1e-3, Kp, Ki, Kd, tau=tau, derivative="error")
    for tf in (err.transfer_function(), err.reference_transfer_function()):
        np.testing.assert_allclose(fresp(tf), Kp + Ki / s + Kd * s / (1 + tau * s), rtol=1e-12)


T_AW, KP_AW, KI_AW, E_AW, U_MAX = 0.01, 1.0, 10.0, 5.0, 2.0  # demand Kp e = 5 > u_max from the start


def test_without_antiwindup_the_integral_keeps_growing():
    ctrl = PID(T_AW, KP_AW, KI_AW)
    ctrl.reset(1)
    run(ctrl, np.full((100, 1), E_AW), clip=U_MAX)
    assert ctrl.integral[0] == pytest.approx(KI_AW * E_AW * 100 * T_AW, rel=1e-12)


def test_clamping_freezes_the_integral_only_when_it_pushes_into_saturation():
    ctrl = PID(T_AW, KP_AW, KI_AW, antiwindup="clamp")
    ctrl.reset(1)
    run(ctrl, np.full((100, 1), E_AW), clip=U_MAX)
    assert ctrl.integral[0] == 0.0
    run(ctrl, np.full((100, 1), 1.0))  # unsaturated: integrates
    assert ctrl.integral[0] == pytest.approx(KI_AW * 100 * T_AW, rel=1e-12)
    run(ctrl, np.full((10, 1), -0.5), clip=U_MAX)  # demand −0.5 + 10 saturates high, Ki e < 0 unwinds
    assert ctrl.integral[0] == pytest.approx(KI_AW * (100 - 5) * T_AW, rel=1e-12)


def test_back_calculation_converges_to_its_fixed_point():
    """I_{k+1} = I_k + T (Ki e + (u_max − Kp e − I_k)/Tt) has the fixed point
    I* = u_max + Tt Ki e − Kp e (u_demand − u_max = Tt Ki e) and the rate 1 − T/Tt."""
    Tt = 0.05
    ctrl = PID(T_AW, KP_AW, KI_AW, antiwindup="backcalc", Tt=Tt)
    ctrl.reset(1)
    I_star = U_MAX + Tt * KI_AW * E_AW - KP_AW * E_AW
    history = []
    for _ in range(200):
        run(ctrl, np.full((1, 1), E_AW), clip=U_MAX)
        history.append(ctrl.integral[0])
    assert history[-1] == pytest.approx(I_star, abs=1e-12)
    ratios = [(history[k + 1] - I_star) / (history[k] - I_star) for k in range(10)]
    np.testing.assert_allclose(ratios, 1 - T_AW / Tt, rtol=1e-9)
    u = ctrl.output(0.0, np.array([E_AW]), np.zeros(1), np.zeros(1), np.zeros(1))
    assert u[0] - U_MAX == pytest.approx(Tt * KI_AW * E_AW, rel=1e-9)


def test_default_tracking_time():
    T = 1e-3
    assert PID(T, 2.0, 4.0, 0.5, antiwindup="backcalc").Tt == pytest.approx(math.sqrt(0.5 * 0.25))  # √(Ti Td)
    assert PID(T, 2.0, 4.0, antiwindup="backcalc").Tt == pytest.approx(0.5)  # PI: Ti
    assert PID(T, 2.0, 4000.0, antiwindup="backcalc").Tt == pytest.approx(T)  # never below T
    with pytest.raises(ValueError, match="Tt must be >= the period"):
        PID(T, 2.0, 4.0, antiwindup="backcalc", Tt=T / 2)


def test_antiwindup_cuts_overshoot_under_saturation():
    """PID on a double integrator ÿ = u (exact ZOH), poles at −2 (triple), |u| ≤ 2, unit step."""
    T = 0.01
    Ad, Bd = np.array([[1.0, T], [0.0, 1.0]]), np.array([T**2 / 2, T])
    overshoot, final = {}, {}
    for aw in ("none", "clamp", "backcalc"):
        ctrl = PID(T, Kp=12.0, Ki=8.0, Kd=6.0, antiwindup=aw)  # s³ + 6s² + 12s + 8 = (s + 2)³
        ctrl.reset(1)
        x, ys = np.zeros(2), []
        for k in range(3000):
            u = np.clip(ctrl.output(k * T, np.ones(1), np.zeros(1), x[:1], x[1:]), -2.0, 2.0)
            ctrl.commit(u)
            x = Ad @ x + Bd * u[0]
            ys.append(x[0])
        overshoot[aw], final[aw] = max(ys) - 1.0, ys[-1]
    assert overshoot["none"] > 0.3
    assert overshoot["clamp"] < 0.5 * overshoot["none"]
    assert overshoot["backcalc"] < 0.5 * overshoot["none"]
    assert list(final.values()) == pytest.approx([1.0] * 3, abs=1e-6)


# --- state space -----------------------------------------------------------------------------
SYS = joint_state_space(JEFF, MOTOR.B_eff, MOTOR.Km / MOTOR.R)


def test_joint_models_match_the_actuator_transfer_functions():
    np.testing.assert_allclose(fresp(ct.ss2tf(SYS)), fresp(MOTOR.tf_theta_v_reduced(JEFF)), rtol=1e-9)
    full = joint_state_space_with_current(MOTOR, JEFF)
    np.testing.assert_allclose(fresp(ct.ss2tf(full)), fresp(MOTOR.tf_theta_v(JEFF)), rtol=1e-9)


@pytest.mark.parametrize("poles", [[-20.0, -30.0], [-25.0, -25.0], [-10 + 15j, -10 - 15j]])
def test_place_gains_and_reference_gain(poles):
    K = place_gains(SYS, poles)
    Acl = SYS.A - SYS.B @ K[None, :]
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(Acl)), np.sort_complex(poles), rtol=1e-8)
    N = reference_gain(SYS, K)
    assert N == pytest.approx(K[0], rel=1e-12)  # type-1 joint
    assert ct.dcgain(ct.ss(Acl, SYS.B * N, SYS.C, 0)) == pytest.approx(1.0, rel=1e-12)


def test_lqr_gain_solves_the_riccati_equation():
    Q, R = np.diag([100.0, 0.1]), 0.01
    K = lqr_gains(SYS, Q, R)
    S = solve_continuous_are(SYS.A, SYS.B, Q, np.array([[R]]))
    np.testing.assert_allclose(K, (SYS.B.T @ S / R).ravel(), rtol=1e-9)
    assert np.all(np.linalg.eigvals(SYS.A - SYS.B @ K[None, :]).real < 0)


def test_state_feedback_output_and_equivalent_tacho_law():
    ctrl = StateFeedback.from_poles(1e-3, SYS, [-20.0, -30.0])
    ctrl.reset(2)
    K, N = ctrl.K[0], float(ctrl.N)
    y_ref, y, y_dot = np.array([1.0, 0.5]), np.array([0.2, -0.1]), np.array([3.0, 1.0])
    np.testing.assert_allclose(ctrl.output(0.0, y_ref, 0 * y, y, y_dot), N * y_ref - K[0] * y - K[1] * y_dot,
                               rtol=1e-15)
    G = ct.ss2tf(SYS)
    F = G * ctrl.reference_transfer_function() / (1 + G * ctrl.transfer_function())
    F_ss = ct.ss(SYS.A - SYS.B @ K[None, :], SYS.B * N, SYS.C, 0)
    np.testing.assert_allclose(fresp(F), fresp(ct.ss2tf(F_ss)), rtol=1e-8)


def test_state_feedback_per_joint_models():
    systems = [SYS, joint_state_space(2 * JEFF, MOTOR.B_eff, MOTOR.Km / MOTOR.R)]
    ctrl = StateFeedback.from_lqr(1e-3, systems, np.diag([100.0, 0.1]), 0.01)
    assert ctrl.K.shape == (2, 2) and ctrl.N.shape == (2,)
    np.testing.assert_allclose(ctrl.K[1], lqr_gains(systems[1], np.diag([100.0, 0.1]), 0.01), rtol=1e-12)
    with pytest.raises(ValueError, match="K has 2 rows but the controller drives n = 3 joints"):
        ctrl.reset(3)


@pytest.mark.parametrize("model, poles", [(SYS, [-300.0, -400.0]),
                                          (joint_state_space_with_current(MOTOR, JEFF), [-300.0, -400.0, -500.0])])
def test_observer_poles_are_mapped_continuous_poles(model, poles):
    T = 1e-3
    obs = design_observer(model, T, poles)
    np.testing.assert_allclose(np.sort_complex(obs.poles()), np.sort_complex(np.exp(np.array(poles) * T)),
                               rtol=1e-8)


def test_observer_error_decays_like_its_poles_and_loop_reaches_reference():
    T, obs_poles = 1e-3, np.array([-150.0, -200.0])
    ctrl = ObserverBasedFeedback.from_poles(T, SYS, [-20.0, -20.0], obs_poles)
    ctrl.reset(1)
    plant = ct.c2d(SYS, T, method="zoh")  # the ZOH model itself
    F = plant.A - np.outer(ctrl.L[0], plant.C)  # error dynamics A_d − L C_d
    eigvals, V = np.linalg.eig(F)
    x = np.array([0.1, 2.0])  # the observer starts from (θ_0, 0): a wrong velocity
    e0 = x - np.array([0.1, 0.0])
    z_max, C = np.abs(eigvals).max(), np.linalg.cond(V) * np.linalg.norm(e0)
    for k in range(1, 3001):
        u = ctrl.output(k * T, np.array([0.5]), np.zeros(1), x[:1], x[1:])
        ctrl.commit(u)
        x = plant.A @ x + plant.B.ravel() * u[0]
        e = x - ctrl.estimate[0]  # e_k = (A_d − L C_d)^k e_0
        np.testing.assert_allclose(e, np.linalg.matrix_power(F, k) @ e0, rtol=0, atol=1e-12)
        assert np.linalg.norm(e) <= C * z_max**k * (1 + 1e-9) + 1e-12
    assert x[0] == pytest.approx(0.5, abs=1e-6)


def test_observer_based_feedback_on_the_model_with_current():
    T = 1e-4
    model = joint_state_space_with_current(MOTOR, JEFF)
    ctrl = make_controller("observer", T, sys=model, poles=[-40.0, -40.0, -600.0],
                           observer_poles=[-800.0, -900.0, -1000.0])
    ctrl.reset(1)
    plant = ct.c2d(model, T, method="zoh")
    x = np.zeros(3)
    for k in range(10000):
        u = ctrl.output(k * T, np.array([1.0]), np.zeros(1), x[:1], x[1:2])
        ctrl.commit(u)
        x = plant.A @ x + plant.B.ravel() * u[0]
    assert x[0] == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_allclose(ctrl.estimate[0], x, atol=1e-9)


# --- symmetric optimum -----------------------------------------------------------------------
@pytest.mark.parametrize("a, T2", [(2.0, 0.0), (3.0, 0.0), (2.0, 0.05)])
def test_symmetric_optimum_phase_margin_at_crossover(a, T2):
    Kv, T1 = MOTOR.Km / (MOTOR.R * MOTOR.B_eff), JEFF / MOTOR.B_eff
    G = ct.tf([Kv], np.polymul([T1, 1.0, 0.0], [T2, 1.0]))
    L = G * symmetric_optimum(Kv, T1, a, T2).transfer_function()
    _, pm, _, wc = ct.margin(L)
    assert math.radians(pm) == pytest.approx(math.atan((a * a - 1) / (2 * a)), abs=1e-6)
    assert wc == pytest.approx(1 / (a * T1), rel=1e-6)
    w = wc * np.logspace(-1, 1, 2001)
    phase = np.unwrap(np.angle(fresp(L, w)))
    assert phase[1000] >= phase.max() - 1e-12  # w[1000] = ω_c: the phase peaks at the crossover
    assert np.argmax(phase) == pytest.approx(1000, abs=1)


# --- feedforward, factory --------------------------------------------------------------------
def test_gravity_feedforward_uses_measured_or_reference_position():
    m1, m2, l1, lc1, lc2, g = 2.0, 1.0, 0.5, 0.25, 0.2, 9.81

    def gravity(q):
        return np.array([(m1 * lc1 + m2 * l1) * g * np.cos(q[0]) + m2 * lc2 * g * np.cos(q[0] + q[1]),
                         m2 * lc2 * g * np.cos(q[0] + q[1])])

    q, q_ref = np.array([0.3, -0.2]), np.array([0.0, 0.0])
    np.testing.assert_array_equal(GravityFeedforward(gravity).torque(q, q_ref), gravity(q))
    ff = GravityFeedforward(gravity, use_reference=True)
    assert ff.torque(q, q_ref) == pytest.approx([(m1 * lc1 + m2 * l1 + m2 * lc2) * g, m2 * lc2 * g], rel=1e-15)
    np.testing.assert_array_equal(ff(0.0, q, np.zeros(2), q_ref), ff.torque(q, q_ref))


def test_make_controller_builds_each_kind():
    T = 1e-3
    assert isinstance(make_controller("p", T, Kp=1.0), P)
    assert isinstance(make_controller("pd", T, Kp=1.0, Kd=0.1, tau=0.01), PD)
    assert isinstance(make_controller("tacho", T, Kp=1.0, Kd=0.1), PDTacho)
    pid = make_controller("pid", T, Kp=1.0, Ki=2.0, antiwindup="clamp")
    assert isinstance(pid, PID) and pid.antiwindup == "clamp"
    sf = make_controller("state_feedback", T, sys=SYS, poles=[-20.0, -30.0])
    np.testing.assert_allclose(sf.K[0], place_gains(SYS, [-20.0, -30.0]), rtol=1e-12)
    assert isinstance(make_controller("lqr", T, sys=SYS, Q=np.eye(2), R=1.0), StateFeedback)


def test_make_controller_refuses_unknown_kinds_and_parameters():
    with pytest.raises(ValueError, match=r"unknown controller kind 'pdd'; allowed: p, pd, tacho, pid, "
                                         r"state_feedback, observer, lqr"):
        make_controller("pdd", 1e-3, Kp=1.0)
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) Ki for controller kind 'pd'; allowed: Kp, Kd, tau"):
        make_controller("pd", 1e-3, Kp=1.0, Kd=0.1, Ki=2.0)
    with pytest.raises(ValueError, match=r"controller kind 'lqr' needs the parameter\(s\) Q, R"):
        make_controller("lqr", 1e-3, sys=SYS)
    with pytest.raises(ValueError, match="unknown antiwindup 'clip'; allowed: none, clamp, backcalc"):
        make_controller("pid", 1e-3, Kp=1.0, Ki=1.0, antiwindup="clip")


def test_gain_shapes_and_reset_are_checked():
    with pytest.raises(ValueError, match="Kp has 3 values but the controller drives n = 2 joints"):
        PD(1e-3, Kp=[1.0, 2.0, 3.0], Kd=0.1).reset(2)
    with pytest.raises(RuntimeError, match=r"PID: call reset\(n\) before output\(\)"):
        PID(1e-3, 1.0, 1.0).output(0.0, np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1))
    with pytest.raises(ValueError, match="derivative='measurement'"):
        PID(1e-3, 1.0, 1.0, 0.1, tau=0.01)


def test_clamping_follows_the_sign_of_the_error_not_of_the_integral():
    """Saturated high with e > 0 but a negative integral term: the error would push further into
    the saturation, so the integral is frozen (a rule on the integral's sign would integrate)."""
    ctrl = PID(T_AW, KP_AW, KI_AW, antiwindup="clamp")
    ctrl.integral0 = np.array([-1.0])
    ctrl.reset(1)
    run(ctrl, np.full((10, 1), E_AW), clip=U_MAX)             # demand 5 − 1 = 4 > u_max
    assert ctrl.integral[0] == -1.0
    ctrl.integral0 = np.array([3.0])
    ctrl.reset(1)
    run(ctrl, np.full((10, 1), -0.5), clip=U_MAX)             # demand 2.5 > u_max, e < 0: integrates
    assert ctrl.integral[0] == pytest.approx(3.0 - KI_AW * 0.5 * 10 * T_AW, rel=1e-12)


def test_a_backward_difference_multiplies_white_noise_by_sqrt2_kd_over_t():
    """pd-tacho's statement: Kd (e_k − e_{k−1})/T of white noise σ has the deviation √2 Kd σ/T
    (two independent samples subtracted), not Kd σ/T; within 2 % on 200 000 samples."""
    from app.control.pd import filtered_difference
    Kd, T, sigma = 0.05, 1e-3, 0.01
    e = np.random.default_rng(3).normal(0.0, sigma, 200_001)
    d = filtered_difference(np.array(Kd), np.array(0.0), T, e[1:], e[:-1], np.zeros(e.size - 1))
    assert np.std(d) == pytest.approx(math.sqrt(2) * Kd * sigma / T, rel=0.02)

"""The reworked joint-step exercises (accuracy, actuated-joint, effective-inertia, geared-joint,
pd-tacho): each answer computed here from the course's formula (pinocchio's gravity and
python-control's step responses, not the app's analysis), the check passing there and failing at
plausible wrong answers; and the premises the questions state, measured on the simulated robot."""
from __future__ import annotations

import dataclasses
import math

import control as ct
import numpy as np
import pinocchio as pin
import pytest

from exercise_probe import LESSONS, passes, state, states, values_for
from app.experiments.joint_step import quantity
from app.physics.robot import load_robot

PENDULUM, PUMA = load_robot("pendulum"), load_robot("puma560")


def grid(x: float, step: float, up: bool = True) -> float:
    """x on a slider's grid, rounded up (or down)."""
    n = math.ceil(x / step - 1e-9) if up else math.floor(x / step + 1e-9)
    return round(n * step, 10)


def gravity(robot, q) -> np.ndarray:
    return pin.computeGeneralizedGravity(robot.model, robot.model.createData(), np.asarray(q, float))


def end_load(robot, k: int, motor_rad: float) -> float:
    """d_0 of the course's formulas: the gravity torque on joint k where a move of motor_rad ends."""
    q = robot.q_home().copy()
    q[k] += robot.actuators[k].r * motor_rad
    return float(gravity(robot, q)[k])


def overshoot_pct(num, den, T: float = 2.0) -> float:
    t = np.linspace(0, T, 5001)
    y = ct.step_response(ct.tf(num, den), t).outputs
    final = num[-1] / den[-1]
    return max(0.0, (float(np.max(y)) - final) / final * 100)


def crossing(f, lo: float, hi: float, level: float) -> float:
    """Where the monotonic f crosses level between lo and hi (bisection to 10⁻⁶ of the interval)."""
    rising = f(hi) > f(lo)
    for _ in range(20):
        mid = (lo + hi) / 2
        if (f(mid) >= level) == rising:
            hi = mid
        else:
            lo = mid
    return hi


# --- accuracy --------------------------------------------------------------------------------------
def test_accuracy_1_the_smallest_kp_from_eps_pos():
    act = PENDULUM.actuators[0]
    Kp = act.r * end_load(PENDULUM, 0, 40) * act.R / (act.Km * 0.01)     # ε_pos = 0.01 rad
    assert 10 < Kp < 15
    K = grid(Kp, 0.5)
    assert passes("accuracy", 0, Kp=K) and passes("accuracy", 0, Kp=K + 0.5)
    for wrong in (K - 0.5, K + 1.5, 10.0, 1.25 * Kp, 2 * Kp, 100.0):
        assert not passes("accuracy", 0, Kp=wrong), wrong


def test_accuracy_2_the_smallest_kp_from_eps_vel():
    act = PENDULUM.actuators[0]
    d0 = end_load(PENDULUM, 0, 20 * 1.0)                                # the ramp's end after the 1 s run
    Kp = act.R * (act.B_eff * 20 + act.r * d0) / (act.Km * 0.1)          # ε_vel = 0.1 rad
    assert 40 < Kp < 60
    K = grid(Kp, 0.5)
    assert passes("accuracy", 1, Kp=K) and passes("accuracy", 1, Kp=K + 4.5)
    for wrong in (K - 0.5, 1.2 * Kp, 2 * Kp, 100.0):
        assert not passes("accuracy", 1, Kp=wrong), wrong


def test_accuracy_3_the_voltage_the_design_assumes_and_the_smallest_drive():
    v_step = 40 * 60                                                    # K_p θ*, θ̇ = 0 at the instant of the step
    a, s, _ = states("accuracy", values_for("accuracy", 2))
    assert quantity("step_voltage_pred", a, None) == pytest.approx(v_step, rel=1e-12)
    assert quantity("step_voltage_pred", states("pd-tacho", values_for("pd-tacho"))[0], None) is None  # a kick
    assert a.metrics.settling_time == pytest.approx(0.04, abs=0.006)     # "settles in about 0.04 s"
    assert s.metrics["peak_voltage"] == pytest.approx(40)                # "the drive saturates"
    # the smallest v_max on the 10 V grid, against the estimate of a drive that runs at its top speed
    # K_m v/(R B_eff) for the whole step, plus two mechanical time constants J_eff/B_eff (±30 %)
    settle = {v: state("accuracy", 2, v_max=v).conditions[0].value for v in range(20, 1001, 10)}
    v_min = min(v for v, ts in settle.items() if ts is not None and ts < 0.1)
    act, J = PENDULUM.actuators[0], a.exp.J_eff
    ts_estimate = lambda v: 60 * act.R * act.B_eff / (act.Km * v) + 2 * J / act.B_eff  # noqa: E731
    v_estimate = min(v for v in range(20, 1001, 10) if ts_estimate(v) < 0.1)
    assert v_min == pytest.approx(v_estimate, rel=0.3), (v_min, v_estimate)
    for v in (v_min, v_min + 10):
        assert passes("accuracy", 2, answer=v_step, v_max=v), v
        assert not passes("accuracy", 2, v_max=v)                       # nothing typed
    for typed in (40.0, 1000.0, 0.95 * v_step, 1.05 * v_step, 60.0):   # v_max, the slider's end, ±5 %, the step
        assert not passes("accuracy", 2, answer=typed, v_max=v_min), typed
    for v in (v_min - 10, v_min + 40, 1000, 20):
        assert not passes("accuracy", 2, answer=v_step, v_max=v), v


# --- actuated joint --------------------------------------------------------------------------------
def test_actuated_joint_3_the_smallest_L_for_20_pct_from_the_full_linear_model():
    """The full third-order model with L (and the pendulum's gravity stiffness), python-control's
    step response: the L for 20 % overshoot. The simulated robot (gravity, the 1 ms sampling, the
    integrator) reaches 20 % within about 0.6 mH of it, on either side: 0.2 and 0.5 mH above pass,
    1.5 mH below and 2 mH above do not."""
    act = PENDULUM.actuators[0]
    q0 = PENDULUM.q_home()
    J = act.Jm + act.r**2 * float(pin.crba(PENDULUM.model, PENDULUM.model.createData(), q0)[0, 0])
    eps = 1e-6
    kg = act.r**2 * (gravity(PENDULUM, q0 + eps)[0] - gravity(PENDULUM, q0 - eps)[0]) / (2 * eps)
    Kp = 20.0

    def os_full(L):   # (L s + R) i = v − K_b θ̇,  J θ̈ + B_m θ̇ + k_g θ = K_m i,  v = K_p (θ* − θ)
        den = np.polyadd(np.polymul([L, act.R], [J, act.Bm, kg]), [0, act.Kb * act.Km, 0])
        den = np.polyadd(den, [0, 0, 0, Kp * act.Km])
        return overshoot_pct([Kp * act.Km], den, T=1.0)

    L20 = crossing(os_full, 5e-3, 12e-3, 20.0)
    assert 6e-3 < L20 < 9e-3
    assert passes("actuated-joint", 2, L=grid(L20 + 2e-4, 1e-5)) and passes("actuated-joint", 2, L=grid(L20 + 5e-4, 1e-5))
    for wrong in (4.8e-3, L20 - 1.5e-3, L20 + 2e-3, 0.01, 0.02, 0.05, 1e-5):
        assert not passes("actuated-joint", 2, L=wrong), wrong
    st = state("actuated-joint", 2, L=grid(L20, 1e-5))
    assert st.conditions[0].value == pytest.approx(os_full(L20), abs=3)     # the full model, within 3 points


# --- effective inertia -----------------------------------------------------------------------------
def test_effective_inertia_2_the_shortest_move_from_the_one_over_T_squared_law():
    p1 = state("effective-inertia", 1, T_move=1.0).conditions[0].value
    T = grid(math.sqrt(p1 / 2.5), 0.01)
    assert 1.55 < T < 1.75
    assert passes("effective-inertia", 1, T_move=T) and passes("effective-inertia", 1, T_move=T + 0.04)
    for wrong in (1.0, T - 0.05, T + 0.12, p1 / 2.5, 2.0):              # T² in place of T, the ends
        assert not passes("effective-inertia", 1, T_move=min(max(wrong, 1.0), 2.0)), wrong


# --- geared joint ----------------------------------------------------------------------------------
def _kd_critical(act, J: float, Kp: float) -> float:
    k = act.Km / act.R
    return (2 * math.sqrt(Kp * J * k) - act.B_eff) / k


def test_geared_joint_2_smallest_kp_with_kd_retuned():
    act, J = PUMA.actuators[1], 4.48e-4
    Kp = act.r * end_load(PUMA, 1, 1.5) * act.R / (act.Km * 0.05)
    assert 40 < Kp < 60
    K = grid(Kp, 0.5)
    kd = lambda kp: round(_kd_critical(act, J, kp), 3)                 # noqa: E731
    assert passes("geared-joint", 1, Kp=K, Kd=kd(K)) and passes("geared-joint", 1, Kp=K + 4, Kd=kd(K + 4))
    assert not passes("geared-joint", 1, Kp=K)                          # K_d left at 0.05: ζ ≈ 0.4
    for wrong in (K - 1, 1.2 * Kp, 100.0, 20.0):
        assert not passes("geared-joint", 1, Kp=wrong, Kd=kd(wrong)), wrong
    assert not passes("geared-joint", 1, Kp=K, Kd=round(1.1 * kd(K), 3))


def test_geared_joint_3_integral_action_quick_enough_yet_modest_overshoot():
    """K_i from below: the rest error ε_pos decays like e^{−(K_i/K_p) t} over the 1.5 s run to
    0.001 rad (with the whole ε_pos as the start, a bound). From above: the linear PID loop's
    overshoot (python-control, derivative on the measurement) reaches 10 %."""
    act, J, Kp, Kd = PUMA.actuators[1], 4.48e-4, 20.0, 0.268
    k = act.Km / act.R
    assert _kd_critical(act, J, Kp) == pytest.approx(Kd, abs=0.001)    # "ζ = 1 without integral"
    eps_pos = act.r * end_load(PUMA, 1, 1.5) / (Kp * k)
    ki_lo = Kp * math.log(eps_pos / 0.001) / 1.5

    def os_linear(Ki):
        return overshoot_pct([Kp * k, Ki * k], [J, act.B_eff + Kd * k, Kp * k, Ki * k], T=3.0)

    ki_hi = crossing(os_linear, ki_lo, 400.0, 10.0)
    assert 55 < ki_lo < 75 and 90 < ki_hi < 130 and ki_lo < ki_hi
    for Ki in (grid(ki_lo, 5), grid((ki_lo + ki_hi) / 2, 5), grid(ki_hi, 5, up=False) - 5):
        assert passes("geared-joint", 2, Ki=Ki), Ki
    for wrong in (0, 10, round(0.6 * ki_lo / 5) * 5, grid(1.3 * ki_hi, 5), 400, 800, 2000):
        assert not passes("geared-joint", 2, Ki=wrong), wrong
    for Ki in (grid(ki_lo, 5), 100.0):     # "dies out roughly like e^{−(K_i/K_p) t}": the slow pole
        slow = min(abs(p.real) for p in np.roots([J, act.B_eff + Kd * k, Kp * k, Ki * k]))
        assert slow == pytest.approx(Ki / Kp, rel=0.2), Ki
    s = state("geared-joint", 2, Ki=800)
    assert s.conditions[0].passed and not s.conditions[1].passed       # accurate, yet 45 % overshoot


# --- pd-tacho --------------------------------------------------------------------------------------
def test_pd_tacho_2_the_kick_is_never_clipped_and_the_smallest_kd():
    act = dataclasses.replace(PENDULUM.actuators[0], R=8.0)            # the lesson's winding
    a, s, _ = states("pd-tacho", values_for("pd-tacho", 1))
    J, period = a.exp.J_eff, a.exp.period
    assert period == 1e-3
    k = act.Km / act.R
    for Kd in (0.5, 1.0, 2.0):                                          # the kick K_p θ* + K_d θ*/T, < 1000 V
        _, s, _ = states("pd-tacho", values_for("pd-tacho", 1, Kd=Kd))
        assert s.metrics["peak_voltage"] == pytest.approx(40 * 0.1 + Kd * 0.1 / period, rel=0.02)
        assert s.metrics["peak_voltage"] < 1000
    kd1 = _kd_critical(act, J, 40.0)
    assert 2 < state("pd-tacho", 1, Kd=round(kd1, 3)).conditions[0].value < 4   # "a few percent" at ζ = 1

    def os_pd(Kd):    # F = (K_d s + K_p) k / (J s² + (B_eff + K_d k) s + K_p k), continuous time
        return overshoot_pct([Kd * k, 40 * k], [J, act.B_eff + Kd * k, 40 * k], T=0.5)

    K = grid(crossing(os_pd, kd1, 2.0, 0.5), 0.001)
    assert 1.0 < K < 1.15
    assert passes("pd-tacho", 1, Kd=K) and passes("pd-tacho", 1, Kd=K + 0.02)
    for wrong in (round(kd1, 3), K - 0.04, K + 0.08, 2.0, 0.3, 0.0):
        assert not passes("pd-tacho", 1, Kd=wrong), wrong
    assert not passes("pd-tacho", 1, Kd=K, step=1.0)                    # the given step: 0.1 rad


def test_pd_tacho_3_the_smallest_filter_from_the_kick_formula():
    """The filtered difference's first sample, K_d θ*/(τ + T), plus K_p θ*: the τ for 150 V."""
    period, Kp, Kd, step = 1e-3, 40.0, 0.84, 1.0
    tau = Kd * step / (150 - Kp * step) - period
    T = grid(tau, 0.0005)
    assert 0.006 < T < 0.0075
    peak = state("pd-tacho", 2, tau=T).conditions[0].value
    assert peak == pytest.approx(Kp * step + Kd * step / (T + period), abs=3)   # the noise adds a little
    assert passes("pd-tacho", 2, tau=T) and passes("pd-tacho", 2, tau=T + 0.0005)
    for wrong in (0.0, T - 0.0005, T + 0.0015, 0.01, 0.02, 0.002):
        assert not passes("pd-tacho", 2, tau=wrong), wrong

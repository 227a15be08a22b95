"""The simulator against the course's formulas and independent linear computations.

Linear predictions here are built directly with python-control from the notes' equations
(not through app.analysis), so that the two sides are independent.
"""
from dataclasses import replace
import math

import control as ct
import numpy as np
import pinocchio as pin
import pytest

from app.control import PD, PDTacho, PID
from app.control.base import Controller
from app.physics.motor import Actuator
from app.physics.robot import load_robot
from app.physics.simulator import Simulator
from app.references import Ramp, Step

CTMS = dict(Jm=3.2284e-6, Bm=3.5077e-6, Km=0.0274, Kb=0.0274, R=4.0, L=2.75e-6)  # reference-data.md


def without_gravity(robot):
    model = robot.model.copy()
    model.gravity = pin.Motion.Zero()
    return replace(robot, model=model)


def fast_electrics(robot, L=1e-5):
    """The pendulum's motor has L/R = 3 ms, close to its closed-loop time constants: the
    course's second-order results need L/R far below them, so those tests shrink L."""
    return robot.with_actuators(tuple(replace(a, L=L) for a in robot.actuators))


def j_eff(robot, k=0, q=None):
    q = robot.q_home() if q is None else q
    a = robot.actuators[k]
    return a.Jm + a.r**2 * robot.mass_matrix(q)[k, k]


def full_plant(a: Actuator, J: float) -> ct.TransferFunction:
    """Θ_m/V = K_m / (s (K_b K_m + (R + L s)(B_m + J s))), written out from the notes."""
    return ct.tf([a.Km], np.polyadd(np.polymul([a.L, a.R], [J, a.Bm]), [a.Kb * a.Km]).tolist() + [0.0])


def tacho_closed_loop(a, J, Kp, Kd):
    P = full_plant(a, J)
    inner = ct.feedback(P, ct.tf([Kd, 0.0], [1.0]))     # velocity feedback −K_d θ̇
    return ct.feedback(Kp * inner, 1)


class Constant(Controller):
    """A constant command, to probe the open-loop plant."""

    def __init__(self, period, u):
        super().__init__(period)
        self.u = np.atleast_1d(np.asarray(u, float))

    def reset(self, n, e0=None):
        pass

    def output(self, t, y_ref, y_ref_dot, y, y_dot):
        return self.u.copy()


def test_no_load_speed_and_current_of_the_motor(pendulum):
    """Constant voltage, no gravity: θ̇_m → K_m v / (R B_m + K_b K_m), i → B_m θ̇_m / K_m."""
    robot = without_gravity(pendulum)
    a = robot.actuators[0]
    res = Simulator(robot, "voltage", dt=1e-3).run(Constant(1e-3, 10.0), Step([0.0], [0.0]), 8.0)
    w = res.qd[-1, 0] / a.r
    assert w == pytest.approx(a.Km * 10.0 / (a.R * a.Bm + a.Kb * a.Km), rel=1e-6)
    assert res.i[-1, 0] == pytest.approx(a.Bm * w / a.Km, rel=1e-5)


def test_torque_mode_carries_the_reflected_rotor_inertia(pendulum):
    """q̈ = τ / (d_11 + J_m/r²) from rest (motor friction off); symplectic Euler gives
    q_N = h² a N(N+1)/2 exactly."""
    robot = without_gravity(pendulum)
    a = replace(robot.actuators[0], Bm=0.0)
    robot = robot.with_actuators((a,))
    acc = 2.0 / (robot.mass_matrix(robot.q_home())[0, 0] + a.Jm / a.r**2)
    h, N = 1e-3, 500
    res = Simulator(robot, "torque", dt=h, tau_max=1e3).run(Constant(h, 2.0), Step([0.0], [0.0]), N * h)
    assert res.q[-1, 0] == pytest.approx(h * h * acc * N * (N + 1) / 2, rel=1e-9)


@pytest.mark.parametrize("period, tol", [(1e-4, 0.004), (1e-3, 0.03)])
def test_pd_tacho_step_matches_the_third_order_prediction(pendulum, period, tol):
    """The nonlinear simulation (no gravity, small step) follows the linear closed loop, within the
    sampling error of the zero-order hold (stated tolerance, fraction of the step)."""
    robot = without_gravity(pendulum)
    a = robot.actuators[0]
    J = j_eff(robot)
    Kp, Kd = 5.0, 0.08
    step = 2.0  # motor rad
    res = Simulator(robot, "voltage", dt=period).run(PDTacho(period, Kp, Kd), Step([0.0], [a.r * step]), 0.5)
    assert not res.saturated.any()
    y = ct.forced_response(tacho_closed_loop(a, J, Kp, Kd), T=res.t, U=np.full(res.t.size, step)).outputs
    assert np.max(np.abs(res.theta[:, 0] - y)) < tol * step


def _ctms_robot(tmp_path):
    urdf = tmp_path / "disc.urdf"
    urdf.write_text("""<robot name="disc">
  <link name="base"/>
  <link name="disc"><inertial><origin xyz="0 0 0"/><mass value="0.001"/>
    <inertia ixx="5e-10" iyy="5e-10" izz="1e-9" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="disc"/>
    <axis xyz="0 0 1"/><limit lower="-100" upper="100" effort="1" velocity="100"/></joint>
</robot>""")
    yaml = tmp_path / "disc.yaml"
    yaml.write_text(f"""name: disc
title: CTMS motor on a light disc
urdf: disc.urdf
ee_frame: disc
home: zero
poses: {{zero: [0]}}
actuators:
  - {{joint: j1, Jm: {CTMS['Jm']}, r: 1, Bm: {CTMS['Bm']}, R: 4, L: 2.75e-6, Km: 0.0274, Kb: 0.0274, v_max: 12}}
""")
    return load_robot(yaml)


def test_ctms_stiff_motor_at_1khz_stays_bounded_and_matches(tmp_path):
    """L/R = 0.69 µs against a 1 ms step: explicit Euler would diverge at once (h R/L ≈ 1450000);
    the implicit electrical update stays bounded and follows the linear loop."""
    robot = _ctms_robot(tmp_path)
    a = robot.actuators[0]
    J = a.Jm + robot.mass_matrix(np.zeros(1))[0, 0]
    K = 0.05                                   # PID zeros at −60 and −70 (the CTMS design), pole at 0
    Kd, Kp, Ki = K, 130 * K, 4200 * K
    h, step = 1e-3, 0.2
    res = Simulator(robot, "voltage", dt=h).run(PID(h, Kp, Ki, Kd), Step([0.0], [step]), 0.5)
    assert res.stable and np.all(np.isfinite(res.i)) and not res.saturated.any()
    P = full_plant(a, J)
    s = ct.tf("s")
    closed = ct.feedback((Kp + Ki / s) * ct.feedback(P, Kd * s), 1)   # derivative on θ, the course's PID
    y = ct.forced_response(closed, T=res.t, U=np.full(res.t.size, step)).outputs
    # O(h) discretisation: h is 5 % of the rise time here, so allow 5 % of the step
    assert np.max(np.abs(res.q[:, 0] - y)) < 0.05 * step
    assert res.q[-1, 0] == pytest.approx(step, rel=2e-3)


def test_large_reflected_damping_is_integrated_stably(pendulum):
    """B_m/r² far beyond what explicit Euler tolerates (h·B/J_eff ≈ 2.7 motor side) stays bounded."""
    robot = without_gravity(pendulum)
    a = replace(robot.actuators[0], r=1 / 200, Bm=0.5)
    robot = robot.with_actuators((a,))
    J = j_eff(robot)
    assert 1e-3 * (a.Bm + a.Kb * a.Km / a.R) / J > 2
    Kp, Kd = 40.0, 0.0
    res = Simulator(robot, "voltage", dt=1e-3).run(PDTacho(1e-3, Kp, Kd), Step([0.0], [a.r * 0.5]), 1.0)
    y = ct.forced_response(tacho_closed_loop(a, J, Kp, Kd), T=res.t, U=np.full(res.t.size, 0.5)).outputs
    assert res.stable
    assert np.max(np.abs(res.theta[:, 0] - y)) < 0.02 * 0.5


def test_eps_pos_under_gravity(pendulum):
    """ε_pos = r d_0 / (K_p K_m/R) at the horizontal pose, where d_0 = m g l_c (max gravity)."""
    a = pendulum.actuators[0]
    q1 = np.array([math.pi / 2])
    d0 = pendulum.gravity(q1)[0]
    Kp, Kd = 4.0, 0.1
    res = Simulator(pendulum, "voltage", dt=1e-3).run(PDTacho(1e-3, Kp, Kd), Step(q1, q1), 3.0, q0=q1)
    assert res.motor_error[-1, 0] == pytest.approx(a.r * d0 / (Kp * a.Km / a.R), rel=2e-3)


@pytest.mark.parametrize("controller", ["tacho", "pd"])
def test_eps_vel_on_a_ramp(pendulum, controller):
    """Ramp θ* = θ̇_1 t and constant load d_0: ε_vel = ((K_d K_m/R + B_eff) θ̇_1 + r d_0)/(K_p K_m/R)
    for velocity feedback; the derivative of the error cancels the K_d term."""
    robot = without_gravity(pendulum)
    a = robot.actuators[0]
    Kp, Kd, rate, d0 = 4.0, 0.1, 3.0, 1.5   # rate in motor rad/s, d0 in N·m on the link
    ctrl = PDTacho(1e-3, Kp, Kd) if controller == "tacho" else PD(1e-3, Kp, Kd)
    res = Simulator(robot, "voltage", dt=1e-3).run(ctrl, Ramp([0.0], [a.r * rate]), 3.0,
                                                    disturbance=lambda t, q, qd, qr: np.array([d0]))
    kd_term = Kd * a.Km / a.R if controller == "tacho" else 0.0
    expected = ((kd_term + a.B_eff) * rate + a.r * d0) / (Kp * a.Km / a.R)
    assert res.motor_error[-1, 0] == pytest.approx(expected, rel=5e-3)


def _overshoot(res, final):
    return (np.max(res.theta[:, 0]) - final) / final * 100


def test_critical_damping_gives_no_overshoot_and_zeta_half_the_textbook_one(pendulum):
    robot = fast_electrics(without_gravity(pendulum))
    a = robot.actuators[0]
    J = j_eff(robot)
    Kp = 4.0
    wn = math.sqrt(Kp * a.Km / (a.R * J))
    results = {}
    for zeta in (1.0, 0.5):
        Kd = (2 * zeta * wn * J - a.B_eff) * a.R / a.Km
        res = Simulator(robot, "voltage", dt=1e-4).run(PDTacho(1e-4, Kp, Kd), Step([0.0], [a.r * 1.0]), 1.0)
        results[zeta] = _overshoot(res, 1.0)
    assert results[1.0] < 0.05
    assert results[0.5] == pytest.approx(100 * math.exp(-math.pi * 0.5 / math.sqrt(1 - 0.25)), abs=0.3)


def _routh_ki(a, J, Kp, Kd):
    """Third-order PID loop J s³ + (B_eff + K_d K_m/R) s² + K_p K_m/R s + K_i K_m/R:
    stable iff (B_eff + K_d K_m/R) K_p > J K_i."""
    return (a.B_eff + Kd * a.Km / a.R) * Kp / J


@pytest.mark.parametrize("factor, stable", [(0.85, True), (1.15, False)])
def test_routh_boundary_in_simulation(pendulum, factor, stable):
    robot = fast_electrics(without_gravity(pendulum))
    a = robot.actuators[0]
    J = j_eff(robot)
    Kp, Kd = 5.0, 0.02
    Ki = factor * _routh_ki(a, J, Kp, Kd)
    h = 2e-4
    res = Simulator(robot, "voltage", dt=h, v_max=1e6).run(PID(h, Kp, Ki, Kd), Step([0.0], [a.r * 0.5]), 6.0)
    assert res.stable is stable
    if stable:
        assert res.theta[-1, 0] == pytest.approx(0.5, rel=2e-2)
    else:
        assert res.t_unstable is not None and 0 < res.t_unstable <= 6.0
        assert np.all(np.isfinite(res.q)) and np.all(np.isfinite(res.v))


def test_divergence_is_reported_with_its_time_never_nan(pendulum):
    """A gain far beyond what 1 kHz sampling sustains: the run stops, says when, holds no NaN."""
    a = pendulum.actuators[0]
    res = Simulator(pendulum, "voltage", dt=1e-3, v_max=1e9).run(PDTacho(1e-3, 1e5, 0.0), Step([0.0], [a.r]), 2.0)
    assert res.stable is False and res.t_unstable is not None and res.t_unstable < 2.0
    assert "diverged" in res.reason
    for arr in (res.q, res.qd, res.v, res.i, res.u):
        assert np.all(np.isfinite(arr))


def test_antiwindup_cuts_overshoot_under_saturation(pendulum):
    robot = without_gravity(pendulum)
    a = robot.actuators[0]
    J = j_eff(robot)
    Kp = 6.0
    wn = math.sqrt(Kp * a.Km / (a.R * J))
    Kd = (2 * wn * J - a.B_eff) * a.R / a.Km
    Ki = Kp * wn / 3
    step = 60.0  # motor rad: the first demand is 9 × v_max
    over = {}
    for aw in ("none", "clamp", "backcalc"):
        res = Simulator(robot, "voltage", dt=1e-3).run(PID(1e-3, Kp, Ki, Kd, antiwindup=aw), Step([0.0], [a.r * step]), 3.0)
        assert res.saturated[:, 0].any() and res.saturation_intervals(0)[0][0] == 0.0
        over[aw] = _overshoot(res, step)
    assert over["none"] > 10
    assert over["clamp"] < over["none"] - 5
    assert over["backcalc"] < over["none"] - 5


def test_runs_are_deterministic(pendulum):
    a = pendulum.actuators[0]
    runs = [Simulator(pendulum, "voltage").run(PDTacho(1e-3, 4.0, 0.1), Step([0.0], [a.r * 5]), 0.5, noise_std=0.01, seed=3)
            for _ in range(2)]
    np.testing.assert_array_equal(runs[0].q, runs[1].q)
    np.testing.assert_array_equal(runs[0].v, runs[1].v)


def test_controller_period_must_be_a_multiple_of_the_step(pendulum):
    with pytest.raises(ValueError, match="not a multiple"):
        Simulator(pendulum, dt=1e-3).run(PDTacho(1.5e-3, 1.0, 0.0), Step([0.0], [0.1]), 0.1)


def test_a_joint_still_saturated_at_the_end_is_not_called_unstable(pendulum):
    """A big step under a low voltage limit: the joint creeps towards the target for the whole
    run, saturated — slow, not unstable."""
    robot = without_gravity(pendulum)
    a = robot.actuators[0]
    res = Simulator(robot, "voltage", dt=1e-3, v_max=2.0).run(PDTacho(1e-3, 20.0, 0.0), Step([0.0], [a.r * 200]), 1.0)
    assert res.saturated[-1, 0] and res.stable, res.reason

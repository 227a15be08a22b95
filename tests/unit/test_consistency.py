"""The three sides agree: the controllers that run in the simulator, the linear analysis that
predicts them, and the course's formulas."""
from dataclasses import replace
import math

import numpy as np
import pinocchio as pin
import pytest

from app.analysis import linear
from app.control import PD, PDTacho, PID, GravityFeedforward
from app.physics.robot import load_robot
from app.physics.simulator import Simulator
from app.references import Step

W = np.logspace(-1, 4, 60)


def _fresp(G):
    return np.array([complex(G(1j * w)) for w in W])


@pytest.mark.parametrize("structure, make", [
    ("pd", lambda: PD(1e-3, 5.0, 0.1)),
    ("pd", lambda: PD(1e-3, 5.0, 0.1, tau=2e-3)),
    ("tacho", lambda: PDTacho(1e-3, 5.0, 0.1)),
    ("pid", lambda: PID(1e-3, 5.0, 80.0, 0.1)),
    ("pid_error", lambda: PID(1e-3, 5.0, 80.0, 0.1, tau=1e-3, derivative="error")),
])
def test_controller_transfer_functions_match_the_analysis(pendulum, structure, make):
    """open_loop(loop) = C_y(s)·P(s) with C_y the running controller's own transfer function."""
    ctrl = make()
    a = pendulum.actuators[0]
    loop = linear.JointLoop(a, J_eff=2.1e-4, Kp=float(ctrl.Kp), Kd=float(ctrl.Kd),
                            Ki=float(getattr(ctrl, "Ki", 0.0)), structure=structure, tau=float(getattr(ctrl, "tau", 0.0)))
    expected = _fresp(ctrl.transfer_function() * linear.plant(loop))
    np.testing.assert_allclose(_fresp(linear.open_loop(loop)), expected, rtol=1e-9)
    cl = ctrl.reference_transfer_function() * linear.plant(loop) / (1 + ctrl.transfer_function() * linear.plant(loop))
    np.testing.assert_allclose(_fresp(linear.closed_loop_reference(loop)), _fresp(cl), rtol=1e-8)


def _no_gravity_fast(robot):
    model = robot.model.copy()
    model.gravity = pin.Motion.Zero()
    return replace(robot, model=model).with_actuators(tuple(replace(a, L=1e-5) for a in robot.actuators))


def test_pd_is_tacho_plus_the_zero_in_simulation(pendulum):
    """F_PD = F_TACHO (1 + T_d s): the simulated PD step response equals the tachometer one plus
    T_d times its derivative (small step, so the PD's first-sample kick K_d A/T stays unsaturated)."""
    robot = _no_gravity_fast(pendulum)
    a = robot.actuators[0]
    h, A, Kp, Kd = 1e-4, 0.02, 5.0, 0.05
    sim = Simulator(robot, "voltage", dt=h)
    ref = Step([0.0], [a.r * A])
    y_pd = sim.run(PD(h, Kp, Kd), ref, 0.3).theta[:, 0]
    res_t = sim.run(PDTacho(h, Kp, Kd), ref, 0.3)
    y_t = res_t.theta[:, 0]
    assert np.max(np.abs(sim.run(PD(h, Kp, Kd), ref, 0.3).u)) < a.v_max
    pred = y_t + (Kd / Kp) * np.gradient(y_t, res_t.t)
    assert np.max(np.abs(y_pd[5:] - pred[5:])) < 0.01 * A
    # the zero at −1/T_d speeds the transient up: half the step is reached clearly earlier
    assert np.argmax(y_pd > A / 2) < 0.8 * np.argmax(y_t > A / 2)


def test_gravity_compensation_removes_eps_pos_on_the_puma(pendulum):
    """Course I.4.1: PD alone leaves ε_pos = r d_0/(K_p K_m/R); adding g(q) as a feedforward
    (converted to volts v = R r g / K_m) takes it to ~0."""
    robot = load_robot("puma560")
    q0 = robot.q_home()
    acts = robot.actuators
    Kp = np.array([linear.kp_for_critical_damping(a, robot.j_eff_range(k).worst, 0.2).value for k, a in enumerate(acts)])
    Kd = np.full(robot.nq, 0.2)
    sim = Simulator(robot, "voltage", dt=1e-3, coulomb=0.0)
    plain = sim.run(PDTacho(1e-3, Kp, Kd), Step(q0, q0), 2.0, q0=q0)
    comp = sim.run(PDTacho(1e-3, Kp, Kd), Step(q0, q0), 2.0, q0=q0, feedforward=GravityFeedforward(robot.gravity))
    eps = np.array([a.r * g / (kp * a.Km / a.R) for a, g, kp in zip(acts, robot.gravity(q0), Kp)])
    k = 1  # joint 2 carries the arm
    assert plain.motor_error[-1, k] == pytest.approx(eps[k], rel=0.02)
    assert abs(comp.motor_error[-1, k]) < 1e-3 * abs(eps[k])

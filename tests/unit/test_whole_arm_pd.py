"""Course I.4.1 on the whole arm, torque mode (joint-track's pd and pd-gravity): a PD without
gravity compensation rests where K_p ε = g(q* − ε) (app/analysis/whole_arm.py, Newton), the
simulated arm ends there and the error shrinks like 1/K_p; with ĝ(q) added the arm rests at q*.
The fixed point is checked against the equation itself and against the simulation (tolerances
stated where used)."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from app.analysis.whole_arm import pd_rest_error
from app.experiments.joint_track import load, run_job
from app.params import ParamError
from app.physics.robot import load_robot

PLANAR = load_robot("planar2r")
GAINS = dict(Kp=(200.0, 100.0), Kd=(30.0, 10.0))


@pytest.mark.parametrize("pose", ["home", "folded", "stretched"])
def test_the_rest_error_solves_its_equation(pose):
    q_star = PLANAR.poses[pose]
    eps = pd_rest_error(PLANAR, q_star, GAINS["Kp"])
    g = pin.computeGeneralizedGravity(PLANAR.model, PLANAR.model.createData(), q_star - eps)
    assert np.allclose(np.array(GAINS["Kp"]) * eps, g, atol=1e-10)


def test_the_rest_error_shrinks_like_one_over_kp():
    q_star = PLANAR.poses["stretched"]
    e1 = pd_rest_error(PLANAR, q_star, (200.0, 100.0))
    e10 = pd_rest_error(PLANAR, q_star, (2000.0, 1000.0))
    assert np.allclose(e10 * 10, e1, rtol=0.15)           # ~1/K_p: g barely changes over the smaller sag


@pytest.mark.parametrize("coulomb", [0.0])
def test_the_simulated_pd_ends_at_the_rest_point_and_pd_gravity_at_the_target(coulomb):
    """A 1 s quintic home → folded, then 3 s held: the PD's final error is the fixed point within
    1e-6 rad (the run has settled: ζ ≈ 1 loops, time constants ≪ 3 s), the gravity-compensated
    PD's is zero within 1e-9 rad."""
    kw = dict(mode="torque", q_from="home", q_to="folded", T_move=1.0, duration=3.0, coulomb=coulomb, **GAINS)
    _, m_pd, _ = run_job(load("planar2r", controller="pd", **kw))
    _, m_g, _ = run_job(load("planar2r", controller="pd-gravity", **kw))
    eps = pd_rest_error(PLANAR, PLANAR.poses["folded"], GAINS["Kp"])
    assert np.allclose(m_pd["final_error"], eps, atol=1e-6)
    assert np.max(np.abs(m_g["final_error"])) < 1e-9
    assert max(m_g["max_error"]) < max(m_pd["max_error"])


def test_pd_gravity_is_refused_in_voltage_mode():
    with pytest.raises(ParamError, match="torque"):
        run_job(load("planar2r", controller="pd-gravity", mode="voltage"))


@pytest.mark.parametrize("controller", ["pd", "pd-gravity"])
def test_the_lyapunov_function_never_rises_while_q_star_holds(controller):
    """V = ½ q̇ᵀD q̇ + ½ εᵀK_p ε (+ U(q) for the PD alone) over the hold after the move: its
    largest rise is float round-off (≤ 1e-9 of V at the hold's start), and it falls."""
    _, m, _ = run_job(load("planar2r", controller=controller, mode="torque", q_from="home", q_to="folded",
                           T_move=1.0, duration=3.0, **GAINS))
    assert m["V_increase"] <= 1e-9 * abs(m["V_hold_start"])
    assert m["V_end"] < m["V_hold_start"]


def test_the_lyapunov_function_against_an_independent_sum():
    from app.experiments.joint_track.lyapunov import largest_rise, lyapunov

    q_star = PLANAR.poses["folded"]
    q = np.array([q_star + 0.1, q_star - 0.05])
    qd = np.array([[0.3, -0.2], [0.0, 0.0]])
    V = lyapunov(PLANAR, np.array([0.0, 1.0]), q, qd, q_star, GAINS["Kp"], with_potential=False)
    model = PLANAR.model.copy()
    model.armature = np.array([a.armature for a in PLANAR.actuators])
    M = pin.crba(model, model.createData(), q[0])
    M = np.triu(M) + np.triu(M, 1).T
    assert V[0] == pytest.approx(0.5 * qd[0] @ M @ qd[0] + 0.5 * np.sum(np.array(GAINS["Kp"]) * 0.01))
    assert V[1] == pytest.approx(0.5 * np.sum(np.array(GAINS["Kp"]) * 0.0025))
    assert largest_rise(np.array([3.0, 1.0, 2.0, 0.5])) == 1.0

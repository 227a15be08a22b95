"""Robot variants for model mismatch: an unmodelled payload, scaled link masses; against hand models."""
from __future__ import annotations

import math
import pickle

import numpy as np
import pinocchio as pin
import pytest

from app.physics.simulator import Simulator

GRAV = 9.81
L_PENDULUM = 0.45          # joint axis to the tip frame, robots/pendulum.urdf
L1, L2 = 0.5, 0.4          # robots/planar2r.urdf


def test_payload_on_the_pendulum_adds_m_g_l_sin_q_and_m_l2(pendulum):
    m = 1.5
    heavy = pendulum.variant(payload=m)
    for q in (0.0, 0.4, 1.3, -2.5):
        extra_g = m * GRAV * L_PENDULUM * math.sin(q)      # tip hangs at q = 0, swings to −x
        assert heavy.gravity([q])[0] - pendulum.gravity([q])[0] == pytest.approx(extra_g, abs=1e-12)
        extra_d = m * L_PENDULUM**2
        assert heavy.mass_matrix([q])[0, 0] - pendulum.mass_matrix([q])[0, 0] == pytest.approx(extra_d, abs=1e-12)


def test_payload_on_the_planar_2r_matches_a_point_mass_at_the_tip(planar):
    m = 0.8
    heavy = planar.variant(payload=m)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-2.5, 2.5, 2)
        c1, c12, c2 = math.cos(q[0]), math.cos(q[0] + q[1]), math.cos(q[1])
        g_tip = m * GRAV * np.array([L1 * c1 + L2 * c12, L2 * c12])
        D_tip = m * np.array([[L1**2 + L2**2 + 2 * L1 * L2 * c2, L2**2 + L1 * L2 * c2],
                              [L2**2 + L1 * L2 * c2, L2**2]])
        assert np.abs(heavy.gravity(q) - planar.gravity(q) - g_tip).max() < 1e-12
        assert np.abs(heavy.mass_matrix(q) - planar.mass_matrix(q) - D_tip).max() < 1e-12


def test_mass_scale_doubles_the_links_but_not_the_rotor_inertia(puma):
    double = puma.variant(mass_scale=2.0)
    rng = np.random.default_rng(4)
    armature = np.diag([a.armature for a in puma.actuators])
    sim, sim2 = Simulator(puma, dt=1e-3), Simulator(double, dt=1e-3)
    for _ in range(4):
        q, v = rng.uniform(-1.5, 1.5, 6), rng.normal(size=6)
        assert np.abs(double.mass_matrix(q) - 2 * puma.mass_matrix(q)).max() < 1e-12
        assert np.abs(double.gravity(q) - 2 * puma.gravity(q)).max() < 1e-11
        assert np.abs(double.nle(q, v) - 2 * puma.nle(q, v)).max() < 1e-11
        # the simulator adds J_m/r² (+ h·B_imp) to the links, once, whatever the links weigh
        D_sim = pin.crba(sim._model, sim._model.createData(), q)
        D_sim2 = pin.crba(sim2._model, sim2._model.createData(), q)
        np.testing.assert_allclose(np.triu(D_sim2 - D_sim), np.triu(puma.mass_matrix(q)), atol=1e-12)
        assert np.all(np.diag(D_sim) - np.diag(puma.mass_matrix(q)) >= np.diag(armature))
    assert double.actuators == puma.actuators


def test_variants_are_counted_from_the_file(pendulum):
    both = pendulum.variant(payload=1.0, mass_scale=3.0)
    again = both.variant(payload=1.0)                    # absolute: mass_scale back to 1
    assert again.gravity([0.7])[0] == pytest.approx(pendulum.variant(payload=1.0).gravity([0.7])[0], abs=1e-12)
    assert both.gravity([0.7])[0] == pytest.approx(3 * pendulum.gravity([0.7])[0]
                                                   + GRAV * L_PENDULUM * math.sin(0.7), abs=1e-12)
    assert pendulum.variant() is pendulum and both.variant(0.0, 1.0).model is pendulum.model
    for bad in (dict(payload=-1.0), dict(mass_scale=0.0), dict(payload=math.nan)):
        with pytest.raises(ValueError):
            pendulum.variant(**bad)


def test_variants_travel_by_pickle_with_their_motors(puma):
    motors = tuple(reversed(puma.actuators))
    robot = puma.with_actuators(motors).variant(payload=5.0, mass_scale=1.2)
    back = pickle.loads(pickle.dumps(robot))
    assert (back.payload, back.mass_scale, back.actuators) == (5.0, 1.2, motors)
    q = puma.poses["qn"]
    assert np.array_equal(back.gravity(q), robot.gravity(q))
    assert np.array_equal(back.mass_matrix(q), robot.mass_matrix(q))
    plain = pickle.loads(pickle.dumps(puma))
    assert plain is puma                                   # the cached file robot, as before

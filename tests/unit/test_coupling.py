"""Coupling along a motion: d_k from its parts against pinocchio's rnea, and the gear sweep."""
import numpy as np
import pinocchio as pin
import pytest

from app.analysis.coupling import disturbance_parts, gear_sweep, j_eff_along


def test_parts_add_up_to_rnea(puma):
    """τ_k (rnea, links only) = d_kk q̈_k + coupling + velocity + gravity, at random states."""
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-1, 1, (5, 6)) for _ in range(3))
    k = 1
    parts = disturbance_parts(puma, k, q, qd, qdd)
    data = puma.model.createData()
    for i in range(5):
        tau = pin.rnea(puma.model, data, q[i], qd[i], qdd[i])[k]
        dkk = puma.mass_matrix(q[i])[k, k]
        assert tau == pytest.approx(dkk * qdd[i, k] + parts.total[i], abs=1e-9)
    # gravity part alone equals g_k, and vanishes for joint 1 (vertical axis)
    assert parts.gravity[0] == pytest.approx(puma.gravity(q[0])[k], abs=1e-12)
    assert np.allclose(disturbance_parts(puma, 0, q, 0 * qd, 0 * qdd).total, 0, atol=1e-9)


def test_j_eff_along_a_motion_stays_in_its_range(puma):
    q = np.linspace(puma.q_lower, puma.q_upper, 30) * 0.9
    J = j_eff_along(puma, 0, q)
    rng = puma.j_eff_range(0)
    assert np.all(J <= rng.worst * (1 + 1e-9)) and np.all(J >= rng.min * (1 - 1e-9))


def test_gear_sweep_shrinks_the_spread_with_r(puma):
    """spread = r² (d_max − d_min)/(J_m + r² d_mean): grows monotonically with r, and at the
    robot's own r it equals the spread of its J_eff range."""
    a = puma.actuators[0]
    sweep = gear_sweep(puma, 0, np.array([1 / 200, 1 / 100, a.r, 1 / 20, 1.0]))
    assert np.all(np.diff(sweep.spread) > 0)
    rng = puma.j_eff_range(0)
    assert sweep.spread[2] == pytest.approx((rng.worst - rng.min) / rng.mean, rel=1e-9)
    assert np.all(np.diff(sweep.rotor_share) < 0)
    assert sweep.rotor_share[0] > 0.7 and sweep.rotor_share[-1] < 1e-3   # reduction → the rotor dominates

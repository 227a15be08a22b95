"""References: values at the ends, and derivatives against central finite differences."""
import math

import numpy as np
import pytest

from app.references import Quintic, Ramp, Sine, Step, Trapezoid, make_reference


def _fd_check(ref, ts, h=1e-6, tol=1e-5):
    for t in ts:
        qm, vm, _ = ref.sample(t - h)
        qp, vp, _ = ref.sample(t + h)
        q, v, a = ref.sample(t)
        np.testing.assert_allclose(v, (qp - qm) / (2 * h), atol=tol * (1 + np.max(np.abs(v))))
        np.testing.assert_allclose(a, (vp - vm) / (2 * h), atol=tol * (1 + np.max(np.abs(a))) * 10)


def test_step_values():
    s = Step([0.0, 1.0], [2.0, -1.0], t0=0.5)
    np.testing.assert_array_equal(s.sample(0.49)[0], [0.0, 1.0])
    np.testing.assert_array_equal(s.sample(0.5)[0], [2.0, -1.0])
    assert np.all(s.sample(0.7)[1] == 0)


def test_ramp_value_and_rate():
    r = Ramp([1.0], [0.3], t0=1.0)
    assert r.sample(0.5)[0][0] == 1.0
    assert r.sample(3.0)[0][0] == pytest.approx(1.6, abs=1e-15)
    assert r.sample(3.0)[1][0] == 0.3
    assert r.duration == math.inf


def test_quintic_boundaries_and_derivatives():
    qz = Quintic([0.0, 1.0], [1.0, -1.0], T=2.0, t0=0.1)
    for t, expect in ((0.1, [0.0, 1.0]), (2.1, [1.0, -1.0])):
        q, v, a = qz.sample(t)
        np.testing.assert_allclose(q, expect, atol=1e-15)
        np.testing.assert_allclose(v, 0, atol=1e-15)
        np.testing.assert_allclose(a, 0, atol=1e-12)
    # peak speed of the quintic is 15/8 · Δq / T at mid-time
    assert qz.sample(1.1)[1][0] == pytest.approx(15 / 8 / 2.0, rel=1e-12)
    _fd_check(qz, np.linspace(0.2, 2.0, 17))


def test_trapezoid_respects_limits_and_arrives():
    tr = Trapezoid([0.0, 0.0], [2.0, -1.0], v_max=1.0, a_max=4.0)
    ts = np.linspace(0, tr.duration, 2001)
    v = np.array([tr.sample(t)[1] for t in ts])
    a = np.array([tr.sample(t)[2] for t in ts])
    assert np.max(np.abs(v[:, 0])) == pytest.approx(1.0, rel=1e-9)
    assert np.max(np.abs(a[:, 0])) == pytest.approx(4.0, rel=1e-9)
    assert tr.duration == pytest.approx(2.0 / 1.0 + 1.0 / 4.0)
    np.testing.assert_allclose(tr.sample(tr.duration + 0.1)[0], [2.0, -1.0])
    # the shorter joint is scaled to arrive at the same time
    np.testing.assert_allclose(v[:, 1], -0.5 * v[:, 0], atol=1e-12)
    _fd_check(tr, [0.1, 0.2, 1.0, 1.9, 2.1, 2.2])


def test_trapezoid_triangular_when_short():
    tr = Trapezoid([0.0], [0.1], v_max=1.0, a_max=1.0)
    assert tr.duration == pytest.approx(2 * math.sqrt(0.1))
    peak = max(tr.sample(t)[1][0] for t in np.linspace(0, tr.duration, 1001))
    assert peak == pytest.approx(math.sqrt(0.1), rel=1e-3)


def test_sine_values_and_derivatives():
    A, f, q0 = np.array([0.5, -0.2]), np.array([0.5, 2.0]), np.array([0.1, 1.0])
    s = Sine(q0, A, f, t0=0.3)
    w = 2 * math.pi * f
    for t in (0.3, 0.55, 1.7):
        q, v, a = s.sample(t)
        ph = w * (t - 0.3)
        np.testing.assert_allclose(q, q0 + A * np.sin(ph), rtol=0, atol=1e-15)
        np.testing.assert_allclose(v, A * w * np.cos(ph), rtol=1e-14)
        np.testing.assert_allclose(a, -(w**2) * (q - q0), rtol=1e-12, atol=1e-12)   # q̈ = −ω² (q − q0)
    _fd_check(s, np.linspace(0.31, 2.9, 23))
    # before t0: at rest at q0
    q, v, a = s.sample(0.1)
    assert np.array_equal(q, q0) and not v.any() and not a.any()
    assert s.duration == math.inf


def test_sample_many_is_sample_at_every_time():
    ts = np.linspace(-0.2, 2.5, 41)
    for ref in (Sine([0.0, 1.0], 0.3, [1.0, 0.25], t0=0.1), Quintic([0.0, 1.0], [1.0, -1.0], T=2.0)):
        many = ref.sample_many(ts)
        for k in range(3):
            one = np.array([ref.sample(float(t))[k] for t in ts])
            np.testing.assert_array_equal(many[k], one)


def test_make_reference_refuses_unknown():
    assert isinstance(make_reference("sine", [0.0], amplitude=0.1, frequency=1.0), Sine)
    with pytest.raises(ValueError, match="allowed: step, ramp, sine, quintic, trapezoid"):
        make_reference("chirp", [0.0], [1.0])
    with pytest.raises(ValueError, match="frequency"):
        Sine([0.0], 0.1, 0.0)

"""The DC motor + gear of course I.1 against the notes' formulas and the CTMS reference motor."""
import cmath
import math

import control as ct
import numpy as np
import pytest

from app.physics.motor import Actuator

# Control Tutorials for MATLAB and Simulink, "Motor Position" (reference-data.md).
CTMS = dict(J=3.2284e-6, b=3.5077e-6, K=0.0274, R=4.0, L=2.75e-6)
W = np.geomspace(0.1, 1000.0, 200)


def ctms_actuator(**overrides) -> Actuator:
    c = dict(R=CTMS["R"], L=CTMS["L"], Km=CTMS["K"], Kb=CTMS["K"], Jm=CTMS["J"], Bm=CTMS["b"])
    return Actuator(**{**c, **overrides})


def geared() -> Actuator:
    """A geared joint with distinct K_m, K_b and r (so that no factor hides another)."""
    return Actuator(R=2.0, L=3e-3, Km=0.2, Kb=0.25, Jm=2e-4, Bm=8e-4, r=1 / 100)


def fresp(G: ct.TransferFunction, w: np.ndarray) -> np.ndarray:
    return np.array([complex(G(1j * x)) for x in w])


def quadratic_roots(a: float, b: float, c: float) -> tuple[complex, complex]:
    """a s² + b s + c = 0 by the quadratic formula (cancellation-free form)."""
    sq = cmath.sqrt(b * b - 4 * a * c)
    q = -0.5 * (b + sq)
    return q / a, c / q


@pytest.mark.parametrize("act", [ctms_actuator(), geared()], ids=["ctms", "geared"])
def test_tf_theta_v_is_the_notes_formula(act: Actuator) -> None:
    R, L, Km, Kb, J, B = act.R, act.L, act.Km, act.Kb, act.Jm, act.Bm
    G = act.tf_theta_v()
    s = 1j * W
    notes = Km / (s * (Kb * Km + (R + L * s) * (B + J * s)))
    np.testing.assert_allclose(fresp(G, W), notes, rtol=1e-12)
    # poles: 0 and the roots of (R + L s)(B + J s) + K_b K_m = L J s² + (L B + R J) s + R B + K_b K_m
    p1, p2 = quadratic_roots(L * J, L * B + R * J, R * B + Kb * Km)
    poles = sorted(ct.poles(G), key=abs)
    assert abs(poles[0]) < 1e-9 * abs(p2)
    np.testing.assert_allclose(sorted([poles[1], poles[2]], key=abs), sorted([p1, p2], key=abs), rtol=1e-9)
    # DC: s·G(s) → K_m / (K_b K_m + R B_m) (the steady speed per volt)
    eps = 1e-7 * abs(p2)
    assert complex(1j * eps * G(1j * eps)) == pytest.approx(Km / (Kb * Km + R * B), rel=1e-6)


@pytest.mark.parametrize("act", [ctms_actuator(), geared()], ids=["ctms", "geared"])
def test_tf_theta_load_is_the_notes_formula(act: Actuator) -> None:
    R, L, Km, Kb, J, B, r = act.R, act.L, act.Km, act.Kb, act.Jm, act.Bm, act.r
    s = 1j * W
    notes = -r * (R + L * s) / (s * (Kb * Km + (R + L * s) * (B + J * s)))
    np.testing.assert_allclose(fresp(act.tf_theta_load(), W), notes, rtol=1e-12)
    np.testing.assert_allclose(ct.poles(act.tf_theta_load()), ct.poles(act.tf_theta_v()), rtol=1e-12)
    eps = 1e-7 * abs(quadratic_roots(L * J, L * B + R * J, R * B + Kb * Km)[1])  # the slow pole
    G = act.tf_theta_load()
    assert complex(1j * eps * G(1j * eps)) == pytest.approx(-r * R / (Kb * Km + R * B), rel=1e-6)


def test_reduced_models_are_the_notes_formulas() -> None:
    act, J = geared(), 7e-4
    s = 1j * W
    Be = act.Bm + act.Kb * act.Km / act.R
    np.testing.assert_allclose(fresp(act.tf_theta_v_reduced(J), W), act.Km / act.R / (s * (Be + J * s)), rtol=1e-12)
    np.testing.assert_allclose(fresp(act.tf_theta_load_reduced(J), W), -act.r / (s * (Be + J * s)), rtol=1e-12)


def test_b_eff_of_the_ctms_motor() -> None:
    # 3.5077e-6 + 0.0274²/4 = 3.5077e-6 + 1.8769e-4
    assert ctms_actuator().B_eff == pytest.approx(1.911977e-4, rel=1e-12)


def test_ctms_plant_equals_tf_theta_v() -> None:
    J, b, K, R, L = (CTMS[k] for k in ("J", "b", "K", "R", "L"))
    den = np.polyadd(np.polymul([J, b], [L, R]), [K * K])
    P = ct.tf([K], np.polymul(den, [1.0, 0.0]))
    np.testing.assert_allclose(fresp(ctms_actuator().tf_theta_v(), W), fresp(P, W), rtol=1e-12)


def test_reduced_model_approaches_full_one_for_small_l() -> None:
    act = ctms_actuator()  # L/R = 0.69 µs
    full, red = fresp(act.tf_theta_v(), W), fresp(act.tf_theta_v_reduced(), W)
    assert np.max(np.abs(full - red) / np.abs(red)) < 1e-3
    full, red = fresp(act.tf_theta_load(), W), fresp(act.tf_theta_load_reduced(), W)
    assert np.max(np.abs(full - red) / np.abs(red)) < 1e-3
    # and the gap closes with L: ten times less L, about ten times closer
    small = ctms_actuator(L=CTMS["L"] / 10)
    gap = np.max(np.abs(fresp(small.tf_theta_v(), W) / fresp(small.tf_theta_v_reduced(), W) - 1))
    assert gap < 1.5e-4


def test_reduction_ratio() -> None:
    act = ctms_actuator()
    assert act.reduction_ratio() == pytest.approx((2.75e-6 / 4.0) / (3.2284e-6 / 3.5077e-6), rel=1e-12)
    assert act.reduction_ratio() < 1e-6
    J_eff = 10 * act.Jm
    assert act.reduction_ratio(J_eff) == pytest.approx(act.reduction_ratio() / 10, rel=1e-12)
    big_L = ctms_actuator(L=1.0)  # L/R = 0.25 s against J/B_m = 0.92 s
    assert big_L.reduction_ratio() == pytest.approx(0.25 / 0.920375, rel=1e-5)
    assert big_L.reduction_ratio() > 0.1
    assert ctms_actuator(Bm=0.0).reduction_ratio() == 0.0  # J/B_m infinite


def test_link_side_views() -> None:
    act = geared()
    assert act.armature == pytest.approx(2e-4 * 100**2, rel=1e-12)
    assert act.link_viscous == pytest.approx(8e-4 * 100**2, rel=1e-12)
    assert act.voltage_for_link_torque(5.0) == pytest.approx(2.0 * 0.01 * 5.0 / 0.2, rel=1e-12)
    assert math.isclose(act.electrical_time_constant, 1.5e-3)

"""The motor's disturbance transfer Θ_m/τ_l (actuated-joint): the formula the lesson shows against
the loop algebra's, and the steady speed loss the readout prints against a simulation."""
from __future__ import annotations

import numpy as np
import pytest

from app.analysis import linear
from app.figures.tables import load_speed_drop
from app.physics.robot import load_robot


def test_the_load_transfer_is_the_lessons_formula():
    act = load_robot("pendulum").actuators[0]
    J = 2.1352e-4
    loop = linear.JointLoop(act, J, 0.0, model="full")
    P = linear.plant_disturbance(loop)
    num = -act.r * np.array([act.L, act.R])
    den = np.polymul([1.0, 0.0], np.polyadd([act.Kb * act.Km], np.polymul([act.L, act.R], [J, act.Bm])))
    for s in (1j * 3.0, 1j * 300.0, 5.0 + 40j):
        assert complex(P(s)) == pytest.approx(np.polyval(num, s) / np.polyval(den, s), rel=1e-9)


def test_the_steady_speed_loss_per_newton_metre():
    """J θ̈ = K_m i − B_m θ̇ − r τ_l, L i̇ = −R i − K_b θ̇ (v = 0), integrated to rest from rest."""
    act = load_robot("pendulum").actuators[0]
    J, tau_l, h = 2.1352e-4, 1.0, 1e-6
    w = i = 0.0
    for _ in range(400_000):     # 0.4 s ≫ J/B_eff ≈ 6 ms
        i += h * (-act.R * i - act.Kb * w) / act.L
        w += h * (act.Km * i - act.Bm * w - act.r * tau_l) / J
    assert -w == pytest.approx(load_speed_drop(act), rel=1e-3)
    assert load_speed_drop(act) == pytest.approx(0.30, abs=0.01)
    no_emf = act.r / act.Bm
    assert no_emf / load_speed_drop(act) == pytest.approx(act.B_eff / act.Bm, rel=1e-9)
    assert 38 < no_emf / load_speed_drop(act) < 43          # "forty times larger"

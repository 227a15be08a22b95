"""Full vs reduced motor: same final speed, the reduced time constant J/B_eff, and agreement as L → 0."""
from dataclasses import replace

import pytest

from app.analysis.motor_models import compare_motor_models
from app.physics.motor import Actuator

CTMS = Actuator(R=4.0, L=2.75e-6, Km=0.0274, Kb=0.0274, Jm=3.2284e-6, Bm=3.5077e-6, r=1.0, v_max=12.0)


def test_final_speed_is_the_no_load_speed_in_both():
    c = compare_motor_models(CTMS)
    w = CTMS.Km / (CTMS.R * CTMS.Bm + CTMS.Kb * CTMS.Km)
    assert c.speed_full[-1] == pytest.approx(w, rel=5e-3)
    assert c.speed_reduced[-1] == pytest.approx(w, rel=5e-3)
    assert c.pole_reduced == pytest.approx(-CTMS.B_eff / CTMS.Jm, rel=1e-12)


def test_ctms_reduction_holds_and_a_slow_coil_breaks_it():
    good = compare_motor_models(CTMS)
    assert good.holds and good.max_speed_gap < 1e-3
    slow = compare_motor_models(replace(CTMS, L=2e-2))          # L/R = 5 ms against J/B_eff = 17 ms
    assert not slow.holds and slow.max_speed_gap > 0.05
    assert slow.ratio == pytest.approx((2e-2 / 4.0) / (CTMS.Jm / CTMS.Bm), rel=1e-12)

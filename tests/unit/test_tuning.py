"""Empirical tuning (lesson pid-tuning): the Ziegler–Nichols table, the ultimate gain and period of
the sampled loop with L against the simulated joint, the panel, and the lesson's exercises and
claims."""
from __future__ import annotations

import math

import pytest

from app import figures
from app.analysis import ziegler_nichols as zn
from app.experiments import joint_step
from app.experiments.joint_step import tuning
from app.lessons import load_lessons
from app.page import exercises

LESSON = load_lessons()["pid-tuning"]


def analysis(**values):
    return joint_step.analyse(joint_step.from_lesson(LESSON, {**LESSON.initial_values(), **values}))


def run(**values):
    a = analysis(**values)
    return a, joint_step.simulate_analysis(a)


def test_the_table_of_ziegler_and_nichols():
    t = zn.tunings(100.0, 0.04)
    assert (t["P"].k, t["P"].Ki, t["P"].Kd) == (50.0, 0.0, 0.0)
    assert t["PI"].k == pytest.approx(45.0) and t["PI"].Ti == pytest.approx(0.04 / 1.2)
    assert t["PI"].Ki == pytest.approx(45.0 * 1.2 / 0.04)
    pid = t["PID"]
    assert (pid.Kp, pid.Ti, pid.Td) == pytest.approx((60.0, 0.02, 0.005))
    assert (pid.Ki, pid.Kd) == pytest.approx((3000.0, 0.3))
    assert zn.deviation(60.0, 3000.0, 0.3, pid) == 0.0
    assert zn.deviation(66.0, 3000.0, 0.27, pid) == pytest.approx(0.1)
    with pytest.raises(ValueError):
        zn.tunings(0.0, 0.04)


def test_the_ultimate_gain_is_where_the_simulated_joint_keeps_oscillating():
    Ku, Pu = tuning.ultimate_of(analysis(Ki=0, Kd=0))
    assert Ku == pytest.approx(67.9, rel=0.01) and Pu == pytest.approx(2 * math.pi / 210.9, rel=0.01)
    below, above = run(Kp=0.95 * Ku, Ki=0, Kd=0)[1].metrics, run(Kp=1.05 * Ku, Ki=0, Kd=0)[1].metrics
    assert below["stable"] and not above["stable"]
    a, s = run(Kp=round(Ku, 1), Ki=0, Kd=0)
    assert s.metrics["verdict"] in ("not_settled", "growing")      # at the threshold: it keeps swinging
    assert tuning.measured_period(s) == pytest.approx(Pu, rel=0.02)
    # the reduced model has none: the limit is L and the sampling
    assert a.stable and joint_step.analyse(joint_step.from_lesson(LESSON, {**LESSON.initial_values(), "Kp": 100,
                                                                          "Ki": 0, "Kd": 0})).stable


def test_the_panel_fills_the_table_with_the_current_kp_and_the_measured_period():
    a, s = run(Kp=68, Ki=0, Kd=0)
    p = tuning.measured_period(s)
    text = figures.ziegler_nichols_markdown(figures.ZieglerNicholsPanel(68, 0, 0, s.metrics["verdict_text"], p))
    assert f"P = {p:.3g} s" in text and "| PID | 40.8 |" in text
    assert "Set K_i = K_d = 0" in figures.ziegler_nichols_markdown(figures.ZieglerNicholsPanel(68, 100, 0, "settled", p))
    a, s = run(Kp=20, Ki=0, Kd=0)
    assert tuning.measured_period(s) is None
    assert "below the ultimate gain" in figures.ziegler_nichols_markdown(
        figures.ZieglerNicholsPanel(20, 0, 0, s.metrics["verdict_text"], None))


def passes(number: int, **values) -> bool:
    le = LESSON
    vals = {**le.initial_values(), **dict(le.exercises[number - 1].given), **values}
    a = joint_step.analyse(joint_step.from_lesson(le, vals))
    s = joint_step.simulate_analysis(a) if le.exercises[number - 1].check.quantity in ("overshoot_pct",) else None
    return exercises.evaluate(le, a, s, vals)[number - 1].passed


def test_exercise_1_passes_at_the_ultimate_gain_only():
    Ku, _ = tuning.ultimate_of(analysis(Ki=0, Kd=0))
    assert passes(1, Kp=round(Ku, 1))
    for kp in (1, 20, 0.95 * Ku, 1.05 * Ku, 100):
        assert not passes(1, Kp=kp), kp


def test_exercise_2_passes_at_the_rule_and_not_near_it():
    Ku, Pu = tuning.ultimate_of(analysis(Ki=0, Kd=0))
    t = zn.tunings(Ku, Pu)["PID"]
    got = dict(Kp=round(t.Kp, 1), Ki=5 * round(t.Ki / 5), Kd=round(t.Kd, 3))
    assert passes(2, **got)
    assert not passes(2)                                         # the initial sliders
    assert not passes(2, **{**got, "Ki": 0}) and not passes(2, **{**got, "Kd": 0.4})
    assert not passes(2, **{**got, "Kp": 0.5 * Ku})              # the P rule's gain
    pi = zn.tunings(Ku, Pu)["PI"]
    assert not passes(2, Kp=round(pi.Kp, 1), Ki=5 * round(pi.Ki / 5), Kd=0)


def test_exercise_3_passes_in_its_band_only():
    assert passes(3, Ki=500)
    for ki in (0, 200, 800, 5000):
        assert not passes(3, Ki=ki), ki


def test_the_lessons_claims_about_the_rule():
    """About two thirds of overshoot simulated, about 45 % by the reduced model, for the ZN PID."""
    Ku, Pu = tuning.ultimate_of(analysis(Ki=0, Kd=0))
    t = zn.tunings(Ku, Pu)["PID"]
    a, s = run(Kp=t.Kp, Ki=t.Ki, Kd=t.Kd)
    assert s.metrics["overshoot_pct"] == pytest.approx(66, abs=5)
    assert a.metrics.overshoot_pct == pytest.approx(45, abs=3)
    # "less integral action … a smaller overshoot": at K_i = 500 the settling takes longer than with ZN
    _, s3 = run(Kp=30, Ki=500, Kd=0.1)
    assert s3.metrics["overshoot_pct"] < s.metrics["overshoot_pct"] and s3.metrics["settling_time"] > s.metrics["settling_time"]


@pytest.mark.parametrize("a_factor, pi_lag, margin", [(2.0, 26.57, 36.87), (4.0, 14.04, 61.93)])
def test_the_symmetric_optimum_against_the_pi_rule(a_factor, pi_lag, margin):
    """pid's text: the optimum's corner 1/T_i' is a factor a below ω_c, where the PI's own phase
    −atan(1/(ω T_i')) is −atan(1/a); the margin atan((a² − 1)/(2a)), read on the page's loop."""
    import dataclasses

    from app.analysis import linear
    from app.experiments.joint_step.designs import symmetric_optimum_of
    le = load_lessons()["pid"]
    a = joint_step.analyse(joint_step.from_lesson(le, {**le.initial_values(), "Kd": 0}))
    so = symmetric_optimum_of(a, a_factor).parallel
    loop = dataclasses.replace(a.loop, Kp=so.Kp, Ki=so.Ki, Kd=0.0)
    b = linear.bode_data(loop)
    Ti = so.Kp / so.Ki
    assert 1 / Ti == pytest.approx(b.wcp / a_factor, rel=0.02)
    assert math.degrees(math.atan(1 / (b.wcp * Ti))) == pytest.approx(pi_lag, abs=0.3)
    assert b.pm == pytest.approx(margin, abs=0.3)
    assert math.degrees(math.atan((a_factor**2 - 1) / (2 * a_factor))) == pytest.approx(margin, abs=0.01)

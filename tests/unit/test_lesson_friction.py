"""Dry friction on the page (lesson pid-friction, the PUMA waist): the dead band of the proportional
action against the course-style formula T_s/(K_p K_m/R) from the robot file's numbers, the joint
that does not move below it and does above, hunting with stiction, its period ∝ 1/K_i, the
lesson's claims, and its exercises passed by the understanding they ask for."""
from __future__ import annotations

import numpy as np
import pytest

from app.analysis import friction as fa
from app.analysis import settling
from app.experiments import joint_step
from app.experiments.joint_step import friction
from app.lessons import load_lessons
from app.page import exercises
from app.physics.robot import load_robot

LESSON = load_lessons()["pid-friction"]
WAIST = load_robot("puma560").actuators[0]
TC_POS, TC_NEG, R, KM = 0.395, 0.435, 1.6, 0.228      # the page's joint-data table


def analysis(**values):
    return joint_step.analyse(joint_step.from_lesson(LESSON, {**LESSON.initial_values(), **values}))


def run(**values):
    a = analysis(**values)
    return a, joint_step.simulate_analysis(a)


def state(number: int, answer: float | None = None, **values):
    vals = {**LESSON.initial_values(), **values}
    a = joint_step.analyse(joint_step.from_lesson(LESSON, vals))
    s = joint_step.simulate_analysis(a)
    return exercises.evaluate(LESSON, a, s, vals, {number - 1: answer})[number - 1]


def test_the_pages_joint_data_are_the_robot_files():
    assert (abs(WAIST.tau_c_pos), abs(WAIST.tau_c_neg), WAIST.R, WAIST.Km) == (TC_POS, TC_NEG, R, KM)
    assert 1 / WAIST.r == pytest.approx(62.61, abs=0.005)
    assert load_robot("puma560").gravity(np.array([0, 0.7, -1.2, 0.3, 0.5, 0]))[0] == pytest.approx(0, abs=1e-12)


@pytest.mark.parametrize("kp, stiction", [(20, 1.0), (62, 1.0), (20, 2.0), (35.5, 1.5)])
def test_dead_band_is_the_static_friction_over_the_proportional_torque_gain(kp, stiction):
    a = analysis(Kp=kp, stiction=stiction)
    lo, hi = friction.dead_band(a)
    assert hi == pytest.approx(stiction * TC_POS / (kp * KM / R), rel=1e-12)
    assert lo == pytest.approx(-stiction * TC_NEG / (kp * KM / R), rel=1e-12)
    assert friction.breakaway_voltages(a) == pytest.approx((-stiction * TC_NEG * R / KM, stiction * TC_POS * R / KM))
    assert friction.sliding_voltages(a) == pytest.approx((-TC_NEG * R / KM, TC_POS * R / KM))
    assert fa.dead_band(fa.JointFriction(1, 1, 1, 1), 0.0, R, KM) is None


def test_a_load_at_rest_centres_the_band_on_eps_pos():
    fr = fa.JointFriction(0.1, 0.2, 0.1, 0.2)
    lo, hi = fa.dead_band(fr, 10.0, 2.0, 0.5, r_d=0.05)
    eps_pos = 0.05 * 2.0 / (10.0 * 0.5)
    assert (lo, hi) == pytest.approx((eps_pos - 0.2 * 2.0 / 5.0, eps_pos + 0.1 * 2.0 / 5.0))


@pytest.mark.parametrize("stiction", [1.0, 2.0])
def test_a_step_inside_the_band_leaves_the_joint_exactly_where_it_was_one_outside_moves_it(stiction):
    lo, hi = friction.dead_band(analysis(Ki=0, stiction=stiction))
    for step, edge in ((1, hi), (-1, lo)):
        a, s = run(Ki=0, stiction=stiction, step=0.99 * edge)
        assert not friction.moved(a, s) and np.all(s.theta == s.theta[0])
        assert friction.stuck(a, s).all()
        assert s.metrics["end_error"] == pytest.approx(0.99 * edge, rel=1e-9)
        a, s = run(Ki=0, stiction=stiction, step=1.01 * edge)
        assert friction.moved(a, s)
        assert lo <= s.metrics["end_error"] <= hi                 # and it comes to rest inside the band


@pytest.mark.parametrize("kp", [20, 40, 62])
@pytest.mark.parametrize("step", [1.0, -1.0, 0.4, -1.7])
def test_every_pd_step_ends_at_rest_inside_the_coulomb_band(kp, step):
    a, s = run(Kp=kp, Ki=0, step=step)
    lo, hi = friction.dead_band(a)
    assert s.metrics["verdict"] == "settled" and friction.stuck(a, s)[-1]
    assert lo <= s.metrics["end_error"] <= hi


def test_the_lessons_claims_about_the_band_and_the_integral():
    lo, hi = friction.dead_band(analysis())
    assert (lo, hi) == pytest.approx((-0.153, 0.139), abs=5e-4)             # "from −0.153 to +0.139 rad"
    up, down = run(step=1.0)[1], run(step=-1.0)[1]
    assert up.metrics["end_error"] == pytest.approx(0.100, abs=5e-4)        # "stops 0.100 rad short"
    assert down.metrics["end_error"] == pytest.approx(-0.115, abs=5e-4)     # "0.115 rad short"
    beyond = run(Kp=40, step=1.0)[1]                                        # "stops 0.054 rad beyond"
    assert beyond.metrics["end_error"] == pytest.approx(-0.054, abs=5e-4)
    creep = run(Ki=300)[1]                                                  # T_s = T_c: it creeps to the target
    assert creep.metrics["verdict"] == "settled" and abs(creep.metrics["end_error"]) < 0.0025
    assert WAIST.L / WAIST.R == pytest.approx(3e-3)                         # "L/R = 3 ms"
    a, hunt = run(Ki=300, stiction=2)
    assert hunt.metrics["verdict"] == "hunting" and hunt.metrics["overshoot_pct"] is None
    assert hunt.metrics["stable"]                                            # bounded: not called unstable


def test_hunting_breaks_away_just_beyond_the_static_voltage_and_its_period_falls_like_one_over_ki():
    a, s = run(Ki=300, stiction=2)
    lo_v, hi_v = friction.breakaway_voltages(a)
    st = friction.stuck(a, s)
    k = fa.breakaways(st)
    k = k[1:]                                           # the first break-away is the step's own kick
    v_at, eps_stuck = s.v[k], (s.theta_ref - s.theta)[k - 1]
    up, down = v_at > 0, v_at < 0
    assert up.sum() >= 2 and down.sum() >= 2
    # beyond the static voltage by what the ramp K_i ε adds while the current lags (L/R) and the
    # command is held (one period), no more
    lag = (WAIST.L / WAIST.R + a.exp.period) * 300 * np.abs(eps_stuck)
    assert np.all(v_at[up] > hi_v) and np.all(v_at[up] - hi_v < 1.5 * lag[up])
    assert np.all(v_at[down] < lo_v) and np.all(lo_v - v_at[down] < 1.5 * lag[down])
    periods = {ki: friction.hunting_period(*run(Ki=ki, stiction=2)) for ki in (200, 300, 450)}
    for ki, p in periods.items():
        assert p * ki == pytest.approx(periods[300] * 300, rel=0.03), periods


def test_the_verdict_calls_repeated_stick_slip_hunting_even_when_it_sticks_at_the_end():
    y = np.zeros(1000)
    stuck = np.ones(1000, bool)
    assert settling.verdict(y, None, 0.01, stuck=stuck).kind == "settled"
    for k0 in (520, 700, 900):                          # three spells of sliding over the second half
        stuck[k0:k0 + 20] = False
    v = settling.verdict(y, None, 0.01, stuck=stuck)
    assert v.kind == "hunting" and v.stable and not v.settled
    stuck[:] = True
    stuck[100:120] = stuck[300:320] = stuck[600:620] = False      # one slip only in the second half
    assert settling.verdict(y, None, 0.01, stuck=stuck).kind == "settled"


def test_exercise_1_the_wider_side_of_the_band_decides():
    kp = TC_NEG * R / (0.05 * KM)                        # 61.05 V/rad: T_c− > T_c+ sets it
    assert state(1, Kp=np.ceil(kp / 0.5) * 0.5).passed
    assert not state(1, Kp=np.round(TC_POS * R / (0.05 * KM) / 0.5) * 0.5).passed   # T_c+ alone: too wide below
    for kp_wrong in (20, 100, 70):
        assert not state(1, Kp=kp_wrong).passed
    assert not state(1, Kp=61.5, Ki=100).passed          # the given K_i = 0 is unmet


def test_exercise_2_the_smallest_step_that_moves_the_joint_is_the_bands_edge():
    edge = 2 * TC_POS * R / (20 * KM)                   # 0.2772 rad
    above = np.ceil(edge / 0.005) * 0.005
    assert state(2, answer=edge, Kp=20, Ki=0, stiction=2, step=above).passed
    assert not state(2, answer=edge, Kp=20, Ki=0, stiction=2, step=above - 0.005).passed   # it does not move
    assert not state(2, answer=edge, Kp=20, Ki=0, stiction=2, step=1.1 * edge).passed     # not the smallest
    assert not state(2, answer=edge / 2, Kp=20, Ki=0, stiction=2, step=above).passed      # T_c instead of T_s
    assert not state(2, answer=None, Kp=20, Ki=0, stiction=2, step=above).passed


def test_exercise_3_the_period_predicted_from_one_over_ki():
    p300 = friction.hunting_period(*run(Ki=300, stiction=2))
    ki = np.round(300 * p300 / 1.2 / 5) * 5
    assert state(3, Ki=ki, stiction=2).passed
    for wrong in (300, 0, 1000, 300 * (p300 / 1.2) ** 2):      # the start, the ends, 1/K_i² instead of 1/K_i
        assert not state(3, Ki=np.round(wrong / 5) * 5, stiction=2).passed, wrong
    assert not state(3, Ki=ki, stiction=1).passed                # without stiction it does not hunt

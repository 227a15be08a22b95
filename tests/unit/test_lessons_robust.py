"""The I.4.2–I.4.3 lessons (feedback linearization, sliding mode) on joint-track: their exercises
passed by the values the course's formulas give and failed by others; the statements their text
makes about the page checked against the simulation."""
from __future__ import annotations

import math

import numpy as np
import pytest

from app.experiments.registry import get
from app.experiments.joint_track.own_gains import dkk_range, switching_parts
from app.lessons import load_lessons
from app.page.exercises import evaluate

LESSONS = load_lessons()
TRACK = get("joint-track")


def run(lesson_id: str, k: int | None = None, **changes):
    """(analysis, simulation, exercise states) at the initial values, exercise k's given, changes."""
    lesson = LESSONS[lesson_id]
    values = lesson.initial_values()
    if k is not None:
        values.update(dict(lesson.exercises[k].given))
    values.update(changes)
    a = TRACK.analyse(TRACK.from_lesson(lesson, values))
    s = TRACK.simulation(a)
    return a, s, evaluate(lesson, a, s, TRACK.values_of(a))


def _step(x: float, step: float) -> float:
    return round(x / step) * step


def test_fl_exercise_1_zeta_from_the_overshoot_formula():
    """exp(−ζπ/√(1 − ζ²)) = 0.1 → ζ = −ln 0.1 / √(π² + ln² 0.1) = 0.591."""
    zeta = _step(-math.log(0.1) / math.sqrt(math.pi**2 + math.log(0.1)**2), 0.005)
    assert zeta == pytest.approx(0.59, abs=0.005)
    assert run("feedback-linearization", 0, zeta=zeta)[2][0].passed
    for wrong in (0.45, 0.75, 1.0):
        assert not run("feedback-linearization", 0, zeta=wrong)[2][0].passed


def test_fl_exercise_2_error_falls_as_one_over_wn_squared():
    """The final error at ω_n = 20 scaled by (20/ω_n)² = 5 mrad gives the ω_n to set."""
    _, s, st = run("feedback-linearization", 1, wn=20.0)
    e20 = abs(s.metrics["final_error"][1])
    assert e20 == pytest.approx(0.071, abs=0.002) and not st[1].passed       # the question's 71 mrad
    wn = _step(20.0 * math.sqrt(e20 / 0.005), 0.5)
    assert run("feedback-linearization", 1, wn=wn)[2][1].passed
    for wrong in (40.0, 60.0, 100.0):
        assert not run("feedback-linearization", 1, wn=wrong)[2][1].passed


def test_fl_text_exact_model_within_one_percent_of_the_prediction():
    """'They differ by less than 1 % of e(0) at ω_n = 20 rad/s' (model exact, e(0) = 0.05)."""
    from app.analysis.error_dynamics import second_order_error
    a, s, _ = run("feedback-linearization")
    res = s.result
    pred = second_order_error(res.t, res.error[0], a.exp.wn, a.exp.zeta)
    assert np.max(np.abs(res.error - pred)) < 0.01 * 0.05


def test_fl_beats_the_independent_pd_even_with_the_payload():
    _, fl, _ = run("feedback-linearization", payload=1.0, start_error=0.0)
    _, pd, _ = run("feedback-linearization", controller="pd", payload=1.0, start_error=0.0)
    assert np.all(np.array(fl.metrics["max_error"]) * 2 < np.array(pd.metrics["max_error"]))


def test_smc_exercise_1_the_error_in_the_layer_is_proportional_to_phi():
    _, s, st = run("sliding-mode", 0, phi=0.1)
    e = s.metrics["error_after_reach"][1]
    assert e == pytest.approx(0.004, abs=0.0003) and not st[0].passed        # the question's 4 mrad
    phi = _step(0.1 * 0.002 / e, 0.002)
    assert run("sliding-mode", 0, phi=phi)[2][0].passed
    for wrong in (0.1, 0.02, 0.08):
        assert not run("sliding-mode", 0, phi=wrong)[2][0].passed


def test_smc_exercise_2_the_bound_from_the_reaching_condition():
    """bound = max_k (K_needed,k − η max d̂_kk) / max|ĝ_k|, read at the default bound's run."""
    a, s, st = run("sliding-mode", 1, bound=2.0)          # a bound at which the arm stays on the surface
    g_max, d_max = switching_parts(a.exp)
    need = np.array(s.metrics["K_needed"])
    bound = max((need - a.exp.eta * d_max) / g_max)
    b = math.ceil(bound / 0.05) * 0.05                    # the slider's step, at or above
    assert run("sliding-mode", 1, bound=b)[2][1].passed
    for wrong in (1.0, 2.0, 5.0):
        assert not run("sliding-mode", 1, bound=wrong)[2][1].passed
    _, s1, _ = run("sliding-mode", 1, bound=1.0)          # the question: at 2 kg the default loses the layer
    assert max(s1.metrics["max_error"]) > 0.05


def test_smc_text_robust_where_feedback_linearization_is_not():
    """'sliding mode keeps both joints within a few mrad, where feedback linearization at ω_n = 20
    leaves the forearm about 70 mrad low'."""
    _, sm, _ = run("sliding-mode")
    _, fl, _ = run("sliding-mode", controller="feedback-linearization")
    assert max(sm.metrics["max_error"]) < 0.005
    assert fl.metrics["final_error"][1] == pytest.approx(0.071, abs=0.003)


def test_smc_text_sign_chatters_and_the_layer_gain_limit():
    """sign(s): hundreds of turns per second and thousands of N·m/s; the default layer's gain per
    sample stays below 2 and a thin layer above it oscillates."""
    _, s0, _ = run("sliding-mode", phi=0.0)
    assert min(s0.metrics["sign_changes"]) > 100 and max(s0.metrics["control_tv"]) > 1000
    a, s, _ = run("sliding-mode")
    d_min = dkk_range(a.exp)[0]
    gain = a.exp.period * np.array(a.exp.K) / (np.array(a.exp.phi) * d_min)
    assert np.all(gain < 2) and s.metrics["stable"]
    a2, s2, _ = run("sliding-mode", phi=0.02)
    assert np.max(a2.exp.period * np.array(a2.exp.K) / (0.02 * dkk_range(a2.exp)[0])) > 1.8
    assert not s2.metrics["stable"] or max(s2.metrics["sign_changes"]) > 100


def _readout(lesson_id: str, **changes) -> str:
    """The page's readout text for a run (the view without a browser)."""
    from app.ui.views.robust import RobustReadoutView
    a, s, _ = run(lesson_id, **changes)
    view = object.__new__(RobustReadoutView)
    view.joints, view.controllers = LESSONS[lesson_id].scenario.shown_joints, ("sliding-mode",)
    return view._promise(a, s.metrics)


def test_readouts_say_what_the_laws_promise():
    fl = _readout("feedback-linearization", zeta=0.5)
    assert "K_p = ω_n² = 400 / 400 1/s²" in fl and "16.3 / 16.3 %" in fl     # exp(−0.5π/√0.75) = 16.3 %
    sm = _readout("sliding-mode")
    a, s, _ = run("sliding-mode")
    g_max, d_max = switching_parts(a.exp)
    assert f"max|ĝ_k| = {g_max[0]:.3g} / {g_max[1]:.3g} N·m" in sm
    assert "φ/Λ = 5 / 5 mrad" in sm and "needs K ≥" in sm and "layer gain per sample" in sm


def test_gain_scheduling_exercises_from_the_square_root_law():
    """Fixed worst-case gains: ω_n(q) = ω_n √(J_worst/J_eff(q)), ζ(q) = ζ √(J_worst/J_eff(q))."""
    a, _, st = run("gain-scheduling", 0)
    rob = a.exp.robot
    ratio = math.sqrt(rob.j_eff_range(0).worst / rob.j_eff(0, np.array(a.exp.q_from)))
    assert ratio == pytest.approx(1.47, abs=0.01) and not st[0].passed
    wn = _step(110.0 / ratio, 0.5)
    assert run("gain-scheduling", 0, wn=wn)[2][0].passed
    assert not run("gain-scheduling", 0, wn=wn, schedule=1)[2][0].passed      # scheduled: ω_n = the design
    for wrong in (70.0, 80.0):
        assert not run("gain-scheduling", 0, wn=wrong)[2][0].passed
    zeta = _step(1.2 / ratio, 0.005)
    assert run("gain-scheduling", 1, zeta=zeta)[2][1].passed
    for wrong in (0.9, 1.0):
        assert not run("gain-scheduling", 1, zeta=wrong)[2][1].passed


def test_gain_scheduling_holds_the_design_and_kd_stays_positive():
    from app.experiments.joint_track.scheduling import loop_along
    a, s, _ = run("gain-scheduling", wn=70.0, zeta=0.8)
    L = loop_along(a.exp)
    assert np.allclose(L.wn["scheduled"], 70.0) and np.allclose(L.zeta["scheduled"], 0.8)
    assert np.all(np.array(a.exp.Kd) > 0)                       # at the slider's lowest ω_n and ζ
    assert L.J_eff[:, 0].max() / L.J_eff[:, 0].min() == pytest.approx(2.16, abs=0.02)
    assert not s.metrics["saturated"]


def test_the_camera_frames_both_ends_of_the_motion():
    """The gain-scheduling page starts with the arm straight up (qr) and ends at joint values: both
    poses are framed (the arm left the view at the start when only a named target was)."""
    from app.physics.robot import load_robot
    from app.ui.views.core import scenario_poses
    puma = load_robot("puma560")
    start, end = scenario_poses(LESSONS["gain-scheduling"], puma)
    assert np.allclose(start, puma.poses["qr"]) and np.allclose(end, [1.5, 0, -1.5708, 0, 0, 0])
    assert len(scenario_poses(LESSONS["computed-torque"], puma)) == 2

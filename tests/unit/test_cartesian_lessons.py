"""The chapter II.2.2–II.2.3 lessons and the contact preview on task-track: their exercises passed by
the values the formulas (or the interpolation the question asks for) give and failed by others;
the statements their text makes about the page checked against the simulation."""
from __future__ import annotations

import numpy as np
import pytest

from app.experiments.task_track import predictions as pr
from exercise_probe import states, values_for


def run(lesson_id: str, k: int | None = None, **changes):
    """(analysis, simulation, exercise states) at the initial values, exercise k's given, changes."""
    return states(lesson_id, values_for(lesson_id, k, **changes))


def _step(x: float, step: float) -> float:
    return round(x / step) * step


def _interpolate(x1, y1, x2, y2, y):
    return x1 + (y - y1) * (x2 - x1) / (y2 - y1)


# --- II.2.2: inverse and transpose Jacobian ------------------------------------------------------
def test_feedback_exercise_1_lag_from_the_damper_on_the_velocity():
    """K_px e = K_dx v: K_px = 120 · (15/8 · 0.3/1.5) / 0.015 = 3000 N/m."""
    K = _step(120 * 15 / 8 * 0.3 / 1.5 / 0.015, 10)
    assert K == pytest.approx(3000)
    assert run("task-feedback", 0, Kp_x=K)[2][0].passed
    for wrong in (2000.0, 4500.0):
        assert not run("task-feedback", 0, Kp_x=wrong)[2][0].passed


def test_feedback_exercise_2_sag_scales_as_one_over_the_stiffness():
    """The rest error read at K_px = 1000 N/m, scaled by 1000 / K_px, gives the K_px of a 5 mm sag."""
    _, s, st = run("task-feedback", 1, Kp_x=1000.0)
    e1000 = s.metrics["final_error"]
    assert e1000 > 0.01 and not st[1].passed
    K = _step(1000.0 * e1000 / 0.005, 10)
    assert run("task-feedback", 1, Kp_x=K)[2][1].passed
    for wrong in (0.8 * K, 1.25 * K):
        assert not run("task-feedback", 1, Kp_x=_step(wrong, 10))[2][1].passed


def test_feedback_text_lag_formula_on_the_line():
    """'The transpose scheme trails the reference by about K_dx v / K_px' (the straight line)."""
    for K in (1000.0, 3000.0):
        a, s, _ = run("task-feedback", Kp_x=K)
        assert s.metrics["max_path_error"] == pytest.approx(pr.lag(a.exp, a.design), rel=0.06)


def test_feedback_text_inverse_tracks_within_a_few_mm_and_both_stay_stable():
    for path in ("line", "circle"):
        _, s, _ = run("task-feedback", scheme="inverse-jacobian", path=path)
        assert s.metrics["stable"] and s.metrics["max_path_error"] < 0.008
    _, s, _ = run("task-feedback", scheme="inverse-jacobian", path="circle")
    assert s.metrics["warnings"], "the half circle's top shows the σ_min warning"


def test_feedback_text_transpose_error_no_longer_falls_as_stiffness_rises_near_the_reach():
    """On the line the error falls like 1/K_px; on the half circle raising K_px 1000 → 3000 does not
    lower it."""
    line = [run("task-feedback", Kp_x=K)[1].metrics["max_path_error"] for K in (1000.0, 3000.0)]
    circle = [run("task-feedback", Kp_x=K, path="circle")[1].metrics["max_path_error"] for K in (1000.0, 3000.0)]
    assert line[1] < 0.4 * line[0]
    assert circle[1] >= circle[0]


def test_feedback_text_stretched_arm_answers_the_step_more_slowly():
    """Tip step, two poses: the same gains; nearly stretched, a lower ω, a start about three times
    slower (the displacement at 0.1 s) and a swing past the step, where A's response does not."""
    from app.page import variants
    from app.ui.views.cartesian import STEP, TipStepView
    from app.experiments.task_track.simulate import tip

    a, s, _ = run("task-feedback")
    early, peak, omegas = [], [], []
    for name, job, P, u in TipStepView.__new__(TipStepView)._jobs(a):
        res, m, _ = variants.result_of(job)
        y = (tip(a.exp.robot, res.q)[0] - P) @ u / STEP
        early.append(y[np.searchsorted(res.t, 0.1)])
        peak.append(y.max())
        omegas.append(pr.tip_omega(a.exp.robot.variant(), res.q[0], u, float(a.exp.Kp_x[0])))
    assert omegas[1] < 0.6 * omegas[0]
    assert early[1] < 0.4 * early[0]
    assert peak[0] < 1.01 and peak[1] > 1.05


# --- II.2.3: Cartesian feedback linearization at two rates ---------------------------------------
def test_cfl_exercise_1_interpolated_period():
    e5 = run("cartesian-fl", 0, model_period=0.005)[1].metrics["max_path_error"]
    e20 = run("cartesian-fl", 0, model_period=0.020)[1].metrics["max_path_error"]
    period = _step(_interpolate(0.005, e5, 0.020, e20, 0.002), 0.001)
    assert run("cartesian-fl", 0, model_period=period)[2][0].passed
    for wrong in (period - 0.003, period + 0.003):
        assert not run("cartesian-fl", 0, model_period=wrong)[2][0].passed


def test_cfl_exercise_2_interpolated_outer_loop():
    e30 = run("cartesian-fl", 1, wn=30.0)[1].metrics["max_path_error"]
    e40 = run("cartesian-fl", 1, wn=40.0)[1].metrics["max_path_error"]
    assert e30 > 0.002 > e40
    wn = _step(_interpolate(30.0, e30, 40.0, e40, 0.002), 0.5)
    assert run("cartesian-fl", 1, wn=wn)[2][1].passed
    for wrong in (wn - 6, wn + 8):
        assert not run("cartesian-fl", 1, wn=wrong)[2][1].passed


def test_cfl_text_numbers():
    """Within about 0.1 mm at 1 ms; about 2 mm at 10 ms on the half circle, far less on the chord."""
    assert run("cartesian-fl")[1].metrics["max_path_error"] < 0.00012
    e10 = run("cartesian-fl", model_period=0.01)[1].metrics["max_path_error"]
    assert e10 == pytest.approx(0.002, rel=0.1)
    assert run("cartesian-fl", model_period=0.01, path="line")[1].metrics["max_path_error"] < 0.1 * e10


def test_cfl_text_inertia_grows_near_the_singularity_and_damping_bounds_it():
    """λ_max(M) grows like 1/σ_min² along the half circle; with λ the damped M̂ stays below ‖D‖/(4λ²)."""
    a, _, _ = run("cartesian-fl", damping=0.01)
    d = pr.inertia_along(a.exp, a.design)
    i, j = 0, int(np.argmin(d["sigma"]))
    assert d["sigma"][j] < 0.2 * d["sigma"][i]
    growth = d["exact"][j] / d["exact"][i]
    assert growth == pytest.approx((d["sigma"][i] / d["sigma"][j]) ** 2, rel=0.5)
    from app.control.multivariable import RigidModel
    D_max = max(np.linalg.eigvalsh(RigidModel(a.exp.robot.variant()).mass(q))[-1] for q in a.design.plan.q[::50])
    assert np.all(d["damped"] <= D_max / (4 * 0.01**2) * (1 + 1e-9))
    assert d["damped"][j] < d["exact"][j]


def test_cfl_text_damping_costs_tracking_and_too_much_loses_the_path():
    errors = {lam: run("cartesian-fl", damping=lam)[1].metrics["max_path_error"]
              for lam in (0.0, 0.005, 0.01, 0.018, 0.019, 0.02)}
    assert errors[0.0] < errors[0.005] < errors[0.01] < errors[0.018] < 0.1
    assert errors[0.005] > 0.001                        # 'a few mm of λ cost mm of error'
    assert errors[0.019] > 0.5 and errors[0.02] > 0.5   # 'the error then reads in metres'


# --- the contact preview ------------------------------------------------------------------------
def test_impedance_exercise_1_springs_in_series():
    """F = K K_e δ*/(K + K_e) = 30 N with K_e = 10⁴ N/m, δ* = 0.05 m: K = F K_e / (K_e δ* − F)."""
    K = _step(30 * 1e4 / (1e4 * 0.05 - 30), 10)
    a, s, st = run("impedance-wall", 0, Kp_x=K)
    assert st[0].passed
    assert s.metrics["contact_force"]["final"] == pytest.approx(K * 1e4 / (K + 1e4) * 0.05, rel=1e-3)
    for wrong in (500.0, 800.0):
        assert not run("impedance-wall", 0, Kp_x=wrong)[2][0].passed


def test_impedance_exercise_2_interpolated_approach():
    r2 = run("impedance-wall", 1, T_move=2.0)
    r3 = run("impedance-wall", 1, T_move=3.0)
    ratio = lambda r: r[1].metrics["contact_force"]["peak"] / r[1].metrics["contact_force"]["final"]  # noqa: E731
    assert ratio(r2) > 3.0 > ratio(r3)
    T = _step(_interpolate(2.0, ratio(r2), 3.0, ratio(r3), 3.0), 0.05)
    assert run("impedance-wall", 1, T_move=T)[2][1].passed
    for wrong in (1.5, 3.0):
        assert not run("impedance-wall", 1, T_move=wrong)[2][1].passed


def test_impedance_text_stiff_against_stiff_bounces_and_a_fast_approach_hits_harder():
    soft = run("impedance-wall")[1].metrics
    stiff = run("impedance-wall", Kp_x=3000.0, stiffness=100000.0, Kd_x=5.0, wall_damping=0.0)[1].metrics
    assert soft["contacts"] == 1 and stiff["contacts"] >= 3
    assert stiff["contact_force"]["peak"] > 2.5 * stiff["contact_force"]["predicted"]   # "several times"
    fast = run("impedance-wall", T_move=0.5)[1].metrics["contact_force"]["peak"]
    assert fast > soft["contact_force"]["peak"]
    assert soft["contact_force"]["final"] == pytest.approx(soft["contact_force"]["predicted"], rel=1e-3)


def test_feedback_text_inverse_blows_the_joint_speeds_up_near_the_reach():
    """'The forearm turns at 2.6 rad/s, against 0.15 on the chord, the tip only 1.6 times faster;
    near T_move = 0.8 s joint 1 reaches its motor's no-load speed'; the transpose scheme's joints
    stay slower."""
    a, line, _ = run("task-feedback", scheme="inverse-jacobian", path="line")
    _, circle, _ = run("task-feedback", scheme="inverse-jacobian", path="circle")
    q2 = [s.metrics["peak_joint_speed"]["simulated"][1] for s in (line, circle)]
    assert q2[0] == pytest.approx(0.15, abs=0.01) and q2[1] == pytest.approx(2.6, abs=0.05)
    lengths = [run("task-feedback", path=p)[0].design.path.length for p in ("line", "circle")]
    assert lengths[1] / lengths[0] == pytest.approx(1.6, abs=0.05)
    ratio = lambda s: max(np.array(s.metrics["peak_joint_speed"]["simulated"]) / a.limit)  # noqa: E731
    fast = run("task-feedback", scheme="inverse-jacobian", path="circle", T_move=0.8)[1]
    assert ratio(fast) == pytest.approx(1.0, abs=0.05)
    for T in (1.5, 0.8):
        inverse = run("task-feedback", scheme="inverse-jacobian", path="circle", T_move=T)[1]
        transpose = run("task-feedback", scheme="transpose-jacobian", path="circle", T_move=T)[1]
        assert ratio(transpose) < 0.8 * ratio(inverse)
        assert transpose.metrics["max_path_error"] > 5 * inverse.metrics["max_path_error"]

"""The actuated-joint and effective-inertia figures against the analysis functions they draw
(app.analysis.motor_models.compare_motor_models, app.analysis.coupling, joint_step.j_eff_range) and
the course's formulas (final speed K_m/(R B_m + K_b K_m), B_eff = B_m + K_b K_m/R, J_eff =
J_m + r² d_kk, τ_k = d_kk q̈_k + d_k). No browser."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import plotly.graph_objects as go
import pytest

import app.ui.views  # noqa: F401
from app.analysis import coupling, linear
from app.analysis.joint_loop import reduction_check
from app.analysis.motor_models import compare_motor_models
from app.experiments.joint_step import with_gear
from app.lessons import load_lessons
from app.references import Quintic
from app.experiments import joint_step
from app.experiments.joint_step import motion as js_motion
from app import figures
from app.experiments.joint_step import motor, plots
from app.figures.motion import J_SCALE
from app.ui.views import PLOTS, VIEWS


@pytest.fixture(scope="module")
def lessons():
    return load_lessons()


def analysis(lesson, **values):
    return joint_step.analyse(joint_step.from_lesson(lesson, {**lesson.initial_values(), **values}))


def traces(spec: dict, name: str) -> list[dict]:
    return [t for t in spec["data"] if t.get("name") == name]


def valid(spec: dict) -> None:
    fig = figures.figure(spec)
    go.Figure(fig.to_dict())                       # plotly's own validation
    figures.to_json(spec)                          # raises on NaN / ∞


MOTOR_CASES = [dict(), dict(L=0.02), dict(L=1e-4), dict(L=0.85e-3), dict(Bm=0.0), dict(R=0.5, Km=0.4, Kb=0.4),
               dict(Jm=1e-3, r=0.05)]


# --- lesson "actuated-joint": the motor models --------------------------------------------
@pytest.mark.parametrize("values", MOTOR_CASES)
def test_fast_comparison_equals_compare_motor_models(lessons, values):
    """joint_step.motor.motor_comparison is the analysis function, faster: same grids, same numbers
    (rtol 1e-6 on the step, 1e-9 dB / deg on the Bode, exact poles and verdict)."""
    a = analysis(lessons["actuated-joint"], **values)
    fast = motor.motor_comparison(a.actuator, a.exp.J_eff)
    ref = compare_motor_models(a.actuator, a.exp.J_eff)
    np.testing.assert_allclose(fast.t, ref.t, rtol=1e-12)
    scale = ref.final_speed
    np.testing.assert_allclose(fast.speed_full, ref.speed_full, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(fast.speed_reduced, ref.speed_reduced, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(fast.omega, ref.omega, rtol=1e-12)
    for f in ("mag_full_db", "mag_reduced_db", "phase_full_deg", "phase_reduced_deg"):
        np.testing.assert_allclose(getattr(fast, f), getattr(ref, f), rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.poles_full, ref.poles_full, rtol=1e-9)
    assert (fast.ratio, fast.holds, fast.pole_reduced) == (ref.ratio, ref.holds, ref.pole_reduced)
    assert fast.max_speed_gap == pytest.approx(ref.max_speed_gap, rel=1e-5, abs=1e-9)


@pytest.mark.parametrize("values", MOTOR_CASES)
def test_speed_step_figure(lessons, values):
    a = analysis(lessons["actuated-joint"], **values)
    act, J = a.actuator, a.exp.J_eff
    c = compare_motor_models(act, J)
    spec = figures.motor_speed_step_spec(*plots.motor_speed_step(a))
    valid(spec)
    full, = traces(spec, "full model (R, L)")
    red, = traces(spec, "reduced model (L = 0, B_eff)")
    t = np.asarray(full["x"]) / 1e3
    np.testing.assert_allclose(full["y"], np.interp(t, c.t, c.speed_full), rtol=0, atol=1e-6 * c.final_speed)
    np.testing.assert_allclose(red["y"], np.interp(t, c.t, c.speed_reduced), rtol=0, atol=1e-6 * c.final_speed)
    # the course's final speed, marked exactly; both curves end within e^-6 of it (6 time constants
    # of the slowest pole, plus 0.5 % for the gap of the full model's slow pole)
    final = act.Km / (act.R * act.Bm + act.Kb * act.Km)
    assert spec["layout"]["shapes"][0]["y0"] == pytest.approx(final, rel=1e-12)
    assert final == pytest.approx((act.Km / act.R) / (act.Bm + act.Kb * act.Km / act.R), rel=1e-12)
    assert red["y"][-1] == pytest.approx(final, rel=math.exp(-6) + 0.005)
    assert full["y"][-1] == pytest.approx(final, rel=math.exp(-6) + 0.005)
    # without back-emf: J θ̈ + B_m θ̇ = K_m/R, drawn up to the top of the axis only
    no, = traces(spec, "without back-emf (K_b = 0)")
    tn = np.asarray(no["x"]) / 1e3
    expected = act.Km / (act.R * J) * tn if act.Bm == 0 else act.Km / (act.R * act.Bm) * (1 - np.exp(-act.Bm / J * tn))
    top = spec["layout"]["yaxis"]["range"][1]
    np.testing.assert_allclose(no["y"], np.minimum(expected, top), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("values", MOTOR_CASES)
def test_bode_figure(lessons, values):
    a = analysis(lessons["actuated-joint"], **values)
    act, J = a.actuator, a.exp.J_eff
    spec = figures.motor_bode_spec(*plots.motor_bode(a))
    valid(spec)
    mag_red = [t for t in spec["data"] if t["name"] == "reduced model" and t["yaxis"] == "y"][0]
    mag_full = [t for t in spec["data"] if t["name"] == "full model (R, L)" and t["yaxis"] == "y"][0]
    w = np.asarray(mag_red["x"])
    s = 1j * w
    # the course's transfer functions, evaluated here independently
    red = (act.Km / act.R) / (s * (act.B_eff + J * s))
    full = act.Km / (s * (act.Kb * act.Km + (act.R + act.L * s) * (act.Bm + J * s)))
    np.testing.assert_allclose(mag_red["y"], 20 * np.log10(np.abs(red)), atol=1e-9)
    np.testing.assert_allclose(mag_full["y"], 20 * np.log10(np.abs(full)), atol=1e-9)
    chk = reduction_check(act, J)
    marked = sorted(sh["x0"] for sh in spec["layout"]["shapes"] if sh["xref"] == "x")
    expected = sorted({abs(chk.electrical_pole), abs(chk.mechanical_pole)}) if chk.pole_ratio < 1 else \
        [abs(chk.electrical_pole)]
    np.testing.assert_allclose(marked, expected, rtol=1e-12)


def test_motor_quantities_are_the_course_formulas(lessons):
    le = lessons["actuated-joint"]
    for values in MOTOR_CASES:
        a = analysis(le, **values)
        act, J = a.actuator, a.exp.J_eff
        assert J == pytest.approx(act.Jm + act.r**2 * 0.1352, rel=1e-3)           # d_11 of the pendulum
        assert joint_step.quantity("B_eff", a, None) == pytest.approx(act.Bm + act.Kb * act.Km / act.R, rel=1e-14)
        assert joint_step.quantity("reduction_ratio", a, None) == pytest.approx((act.L / act.R) / (J / act.Bm) if act.Bm else 0.0,
                                                                           rel=1e-12)
        qa, qb, qc = act.L * J, act.L * act.Bm + act.R * J, act.R * act.Bm + act.Kb * act.Km
        roots = np.roots([qa, qb, qc])
        ratio = 1.0 if np.iscomplexobj(roots) and abs(roots[0].imag) > 0 else \
            float(np.min(np.abs(roots)) / np.max(np.abs(roots)))
        assert joint_step.quantity("pole_ratio", a, None) == pytest.approx(ratio, rel=1e-9)


def test_actuated_joint_text_and_exercises_hold(lessons):
    """The numbers the lesson text states, and that each exercise can be met."""
    le = lessons["actuated-joint"]
    a = analysis(le)
    act, J = a.actuator, a.exp.J_eff
    emf = act.Kb * act.Km / act.R
    assert 0.97 <= emf / act.B_eff < 0.98                                   # "97 % of B_eff"
    assert 35 < act.B_eff / act.Bm < 45                                     # "about forty times"
    assert 35 < motor.final_speed(dataclasses.replace(act, Kb=1e-12)) / motor.final_speed(act) < 45
    assert reduction_check(act, J).pole_ratio == 1.0 and a.actuator.reduction_ratio(J) < 0.1   # complex pair
    full = lambda L: dataclasses.replace(analysis(le, L=L).loop, model="full")   # noqa: E731
    assert linear.is_stable(full(0.019)) and not linear.is_stable(full(0.021))   # "near 20 mH"
    # exercise 1: the largest L with pole ratio < 0.1 lies on the slider grid (0.01 mH)
    assert 0.09 <= joint_step.quantity("pole_ratio", analysis(le, L=0.84e-3), None) <= 0.1
    assert joint_step.quantity("pole_ratio", analysis(le, L=0.86e-3), None) > 0.1
    # exercise 2: R = K_b K_m / (0.05 − B_m) ≈ 1.057 Ω
    R = act.Kb * act.Km / (0.05 - act.Bm)
    assert abs(joint_step.quantity("B_eff", analysis(le, R=round(R, 2)), None) - 0.05) <= 0.0005
    # exercise 3: the reduced model's "about 6 %" for every L; the simulated joint overshoots far more
    # at L = 10 mH, past the exercise's band (20 … 24 %: the smallest L, tests/unit/test_exercises_step.py)
    a10 = analysis(le, L=0.01)
    s10 = joint_step.simulate_analysis(a10)
    assert a10.metrics.overshoot_pct == pytest.approx(6, abs=0.5)
    assert joint_step.quantity("overshoot_pct", a10, s10) > 24 > 20 > 3 * a10.metrics.overshoot_pct


def test_readout_states_the_numbers(lessons):
    le = lessons["actuated-joint"]
    a = analysis(le)
    text = figures.motor_readout(plots.motor_readout(a))
    assert figures.fmt(a.actuator.B_eff) in text and figures.fmt(a.actuator.Bm) in text
    assert "does not hold" in text and "UNSTABLE" not in text
    assert "holds**" in figures.motor_readout(plots.motor_readout(analysis(le, L=1e-4)))
    assert "the full model is UNSTABLE" in figures.motor_readout(plots.motor_readout(analysis(le, L=0.03)))


# --- lesson "effective-inertia": J_eff along a motion, the parts of d_k, the gear sweep ----
@pytest.fixture(scope="module")
def motion_run(lessons):
    le = lessons["effective-inertia"]
    a = analysis(le)
    return a, joint_step.simulate_analysis(a)


def test_j_eff_motion_figure(motion_run):
    a, s = motion_run
    k = a.exp.joint
    spec = figures.j_eff_motion_spec(*plots.j_eff_motion(a, s))
    valid(spec)
    curve, = traces(spec, f"J_eff(q(t)), joint {k + 1}")
    m = js_motion.motion(a, s)
    expected = coupling.j_eff_along(a.exp.robot, k, m.q)
    np.testing.assert_allclose(np.asarray(curve["y"]) * J_SCALE, expected, rtol=1e-12)
    act = a.actuator
    D = np.array([a.exp.robot.mass_matrix(q)[k, k] for q in m.q])
    np.testing.assert_allclose(expected, act.Jm + act.r**2 * D, rtol=1e-12)      # J_m + r² d_kk(q)
    rng = joint_step.j_eff_range(a.exp.robot, k)
    lines = sorted(sh["y0"] * J_SCALE for sh in spec["layout"]["shapes"])
    np.testing.assert_allclose(lines, [rng.min, rng.mean, rng.worst], rtol=1e-12)
    # the motion stays inside the range over the joint limits; robot.j_eff_range finds its extremes
    # by sampling + a local search, which here stops 1.3e-4 (relative) below the true maximum
    # (J_eff at q_s exceeds it): allow 1e-3
    assert rng.min * (1 - 1e-3) <= expected.min() and expected.max() <= rng.worst * (1 + 1e-3)
    assert np.ptp(expected) > 0.1 * rng.mean                 # the elbow's motion changes d_22 visibly


def test_disturbance_parts_sum_to_the_inverse_dynamics(motion_run):
    """Σ parts = rnea(q, q̇, q̈)_k − d_kk q̈_k along the logged motion: an identity of the rigid-
    body model, so it holds to rounding (1e-9 of the torques), whatever q̈ is."""
    a, s = motion_run
    k = a.exp.joint
    m = js_motion.motion(a, s)
    robot = a.exp.robot
    spec = figures.disturbance_parts_spec(plots.joint_motion(a, s))
    valid(spec)
    total, = traces(spec, "d_k (sum)")
    ref = coupling.disturbance_parts(robot, k, m.q, m.qd, m.qdd)
    np.testing.assert_allclose(total["y"], ref.total, rtol=1e-12, atol=1e-12)
    data = robot.model.createData()
    for i in range(len(m.t)):
        tau = pin.rnea(robot.model, data, m.q[i], m.qd[i], m.qdd[i])[k]
        d_kk = robot.mass_matrix(m.q[i])[k, k]
        scale = 1.0 + abs(tau)
        assert ref.total[i] == pytest.approx(tau - d_kk * m.qdd[i, k], abs=1e-9 * scale)
        assert ref.total[i] == pytest.approx(robot.disturbance(k, m.q[i], m.qd[i], m.qdd[i]), abs=1e-9 * scale)
        assert m.own[i] == pytest.approx(d_kk * m.qdd[i, k], abs=1e-9 * scale)
    gravity, = traces(spec, "gravity g_k")
    np.testing.assert_allclose(gravity["y"], [robot.gravity(q)[k] for q in m.q], rtol=1e-12)
    assert 35 < ref.gravity.min() < ref.gravity.max() < 50                  # the forearm's weight grows


def test_finite_difference_accelerations_error_bound(motion_run):
    """q̈ from forward differences of q̇ differs from the true q̈ by at most (h/2)·max|q⃛|
    (Taylor). Checked on the quintic of the lesson, where q⃛ is known: max |q⃛| = 60 |Δq|/T³;
    the coupling part computed with it is then within Σ_{j≠k} |d_kj| · that bound."""
    a, _ = motion_run
    robot, k, T = a.exp.robot, a.exp.joint, a.exp.T_move
    q0, q1 = robot.q_home(), robot.poses[a.exp.target_pose]
    ref = Quintic(q0, q1, T=T)
    h = a.exp.dt
    t = np.arange(0.0, T + 0.2, h)
    q, qd, qdd = ref.sample_many(t)
    fd = js_motion.accelerations(qd, h)
    bound = 0.5 * h * 60 * np.abs(q1 - q0) / T**3
    assert np.all(np.abs(fd - qdd[:-1]) <= bound + 1e-12)
    assert np.max(np.abs(fd - qdd[:-1])) > 0.3 * np.max(bound)                 # the bound is not idle
    exact = coupling.disturbance_parts(robot, k, q[:-1], qd[:-1], qdd[:-1])
    approx = coupling.disturbance_parts(robot, k, q[:-1], qd[:-1], fd)
    others = np.arange(robot.nq) != k
    for i in range(0, len(t) - 1, 25):
        D = robot.mass_matrix(q[i])
        tol = np.abs(D[k, others]) @ bound[others] + 1e-12
        assert abs(approx.coupling[i] - exact.coupling[i]) <= tol
    np.testing.assert_array_equal(approx.velocity, exact.velocity)
    np.testing.assert_array_equal(approx.gravity, exact.gravity)


def test_logged_accelerations_are_the_simulators(motion_run):
    """The simulator advances q̇⁺ = q̇ + h q̈ (symplectic Euler), so the forward difference of the
    logged q̇ is its q̈ exactly; then q⁺ = q + h q̇⁺ holds to rounding in the log."""
    a, s = motion_run
    res, h = s.result, a.exp.dt
    qdd = js_motion.accelerations(res.qd, h)
    np.testing.assert_allclose(res.q[1:], res.q[:-1] + h * (res.qd[:-1] + h * qdd), rtol=0, atol=1e-12)


def test_gear_sweep_figure(lessons, motion_run):
    a, _ = motion_run
    k = a.exp.joint
    spec = figures.gear_sweep_spec(*plots.gear_sweep(a))
    valid(spec)
    spread, = traces(spec, "spread of J_eff(q)")
    share, = traces(spec, "rotor share J_m/J_eff")
    here, = traces(spec, "this r")
    r = np.asarray(spread["x"])
    assert r[0] == pytest.approx(1 / 200) and r[-1] == pytest.approx(1.0)
    g = coupling.gear_sweep(a.exp.robot, k, r)
    np.testing.assert_allclose(np.asarray(spread["y"]) / 100, g.spread, rtol=1e-12)
    np.testing.assert_allclose(np.asarray(share["y"]) / 100, g.rotor_share, rtol=1e-12)
    rng = joint_step.j_eff_range(a.exp.robot, k)
    assert here["x"][0] == a.actuator.r
    assert here["y"][0] / 100 == pytest.approx((rng.worst - rng.min) / rng.mean, rel=1e-9)
    assert here["y"][0] / 100 == pytest.approx(joint_step.quantity("j_eff_spread", a, None), rel=1e-9)
    assert here["y"][1] / 100 == pytest.approx(a.actuator.Jm / rng.mean, rel=1e-9)
    # independently: the range of another gear, sampled afresh, is the sweep's value there
    base = load_lessons()["effective-inertia"]
    for r_other in (0.05, 0.2):
        other = joint_step.j_eff_range(with_gear(a.exp.robot, k, r_other), k)
        i = int(np.argmin(np.abs(r - r_other)))
        g1 = coupling.gear_sweep(a.exp.robot, k, np.array([r_other]))
        assert g1.spread[0] == pytest.approx((other.worst - other.min) / other.mean, rel=1e-9)
        assert abs(r[i] - r_other) / r_other < 0.03
    assert base.id == "effective-inertia"
    # the lesson's claims: > 10 % even at 1/200, and the exercise's 20 % reachable on the slider grid
    assert coupling.gear_sweep(a.exp.robot, k, np.array([1 / 200])).spread[0] > 0.10
    le = lessons["effective-inertia"]
    assert 0.19 <= joint_step.quantity("j_eff_spread", analysis(le, r=0.0059), None) <= 0.2
    assert joint_step.quantity("j_eff_spread", analysis(le, r=0.0061), None) > 0.2


def test_coupling_scales_with_the_move_duration(lessons, motion_run):
    """The coupling part peaks at ~1/T²; the exercise's 2.5 N·m is met near T = 1.64 s."""
    le = lessons["effective-inertia"]
    a1, s1 = motion_run
    p1 = joint_step.quantity("coupling_peak", a1, s1)
    assert p1 == pytest.approx(float(np.max(np.abs(js_motion.motion(a1, s1).parts.coupling))), rel=1e-12)
    a15 = analysis(le, T_move=1.5)
    p15 = joint_step.quantity("coupling_peak", a15, joint_step.simulate_analysis(a15))
    assert p1 / p15 == pytest.approx(1.5**2, rel=0.05)
    a165 = analysis(le, T_move=1.65)
    assert joint_step.quantity("coupling_peak", a165, joint_step.simulate_analysis(a165)) <= 2.5 < p1


def test_views_are_registered():
    for name in ("motor_speed_step", "motor_bode", "motor_readout", "j_eff_motion", "disturbance_parts", "gear_sweep"):
        assert name in VIEWS
    assert {"motor_speed_step", "motor_bode", "j_eff_motion", "disturbance_parts", "gear_sweep"} <= set(PLOTS)
    assert "motor_readout" not in PLOTS


@pytest.mark.parametrize("values", MOTOR_CASES)
def test_motor_diagram_shows_the_joints_values(lessons, values):
    a = analysis(lessons["actuated-joint"], **values)
    act = a.actuator
    spec = figures.motor_diagram_spec(a.actuator, a.exp.J_eff)
    valid(spec)
    text = " ".join(n["text"] for n in spec["layout"]["annotations"])
    for x in (act.R, 1e3 * act.L, act.Km, act.Kb, act.Bm, a.exp.J_eff, act.Kb * act.Km / act.R,
              act.Bm + act.Kb * act.Km / act.R):
        assert figures.fmt(x) in text

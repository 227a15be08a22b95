"""The PID-forms, symmetric-optimum, anti-windup and state-space views: their numbers against
hand-written formulas of course I.2.3–I.2.4 and independent computations."""
from __future__ import annotations

import math
import textwrap
from dataclasses import replace

import numpy as np
import plotly.graph_objects as go
import pytest
import scipy.linalg

from app.page import exercises, variants
from app.control.pid_forms import PIDStandard
from app.lessons import LessonError, load_lesson, load_lessons
from app.params import ParamError
from app.experiments import joint_step
from app import figures
from app.experiments.joint_step import designs as js_designs, plots
from app.figures.bode import forms_omega, frequency_response, same_numbers, same_numbers_gap

LESSONS = load_lessons()


def analysis(lesson_id: str, **values) -> joint_step.Analysis:
    le = LESSONS[lesson_id]
    return joint_step.analyse(joint_step.from_lesson(le, {**le.initial_values(), **values}))


def valid(spec: dict) -> None:
    """plotly's own validation, and JSON without NaN."""
    go.Figure(spec)
    figures.to_json(spec)


def hand_parallel(Kp, Ki, Kd, w):
    return Kp + Ki / (1j * w) + Kd * 1j * w


# --- the three forms ------------------------------------------------------------------------------
def test_converted_forms_have_one_frequency_response():
    a = analysis("pid", Kp=18.0, Ki=300.0, Kd=0.02)
    f = js_designs.pid_forms(a)
    assert f.series is not None and f.refusal is None
    w = forms_omega(f)
    ref = hand_parallel(18.0, 300.0, 0.02, w)                  # the course's parallel form, by hand
    for form in (f.parallel, f.standard, f.series):
        np.testing.assert_allclose(frequency_response(form, w), ref, rtol=1e-9)
    s = f.series                                               # and the series form written out
    np.testing.assert_allclose(s.k / (s.Ti * 1j * w) * (1 + s.Ti * 1j * w) * (1 + s.Td * 1j * w), ref, rtol=1e-9)
    spec = figures.pid_forms_spec(js_designs.pid_forms(a))
    valid(spec)
    mags = [t for t in spec["data"] if t["yaxis"] == "y"]
    for t in mags[:3]:                                          # what is drawn: the same curve three times
        np.testing.assert_allclose(t["y"], 20 * np.log10(np.abs(ref)), rtol=1e-9)


def test_same_numbers_in_another_form_is_another_controller():
    a = analysis("pid", Kp=18.0, Ki=300.0, Kd=0.02)
    std = js_designs.pid_forms(a).standard
    w = forms_omega(js_designs.pid_forms(a))
    wrong = frequency_response(same_numbers(std), w)
    k, Ti, Td = std.k, std.Ti, std.Td                           # k(1 + Td/Ti) + k/(Ti s) + k Td s
    np.testing.assert_allclose(wrong, k * (1 + Td / Ti) + k / (Ti * 1j * w) + k * Td * 1j * w, rtol=1e-9)
    right = hand_parallel(18.0, 300.0, 0.02, w)
    assert np.max(np.abs(wrong / right - 1)) > 0.01             # they differ (here by T_d/T_i at mid band)
    spec = figures.pid_forms_spec(js_designs.pid_forms(a))
    red = [t for t in spec["data"] if t["name"].startswith("series with the standard's numbers") and t["yaxis"] == "y"]
    np.testing.assert_allclose(red[0]["y"], 20 * np.log10(np.abs(wrong)), rtol=1e-9)


def test_complex_zeros_have_no_series_form_and_the_page_says_why():
    a = analysis("pid", Kp=5.0, Ki=300.0, Kd=0.1)               # T_i = 1/60 s < 4 T_d = 0.08 s
    f = js_designs.pid_forms(a)
    assert f.series is None
    with pytest.raises(ValueError) as info:
        PIDStandard(k=5.0, Ti=5.0 / 300.0, Td=0.1 / 5.0).to_series()
    assert f.refusal == str(info.value) and "complex" in f.refusal
    text = figures.pid_forms_table(js_designs.pid_forms(a))
    assert "does not exist" in text and f.refusal in text
    spec = figures.pid_forms_spec(js_designs.pid_forms(a))
    valid(spec)
    assert any("no series form" in n["text"].replace("<br>", " ") for n in spec["layout"]["annotations"])
    assert joint_step.quantity("ti_td_ratio", a, None) == pytest.approx((5.0 / 300.0) / (0.1 / 5.0), rel=1e-12)


def test_no_integral_no_standard_form():
    a = analysis("pid", Ki=0.0)
    f = js_designs.pid_forms(a)
    assert f.standard is None and f.series is None
    valid(figures.pid_forms_spec(js_designs.pid_forms(a)))
    assert joint_step.quantity("ti_td_ratio", a, None) is None


# --- symmetric optimum ----------------------------------------------------------------------------
@pytest.mark.parametrize("factor", [1.5, 2.0, 3.0])
def test_symmetric_optimum_phase_margin(factor):
    a0 = analysis("pid")
    act, J = a0.actuator, a0.loop.J_eff
    so = js_designs.symmetric_optimum_of(a0, factor)
    # the plant really is K_v/(s(1 + T_1 s)) with K_v = K_m/(R B_eff), T_1 = J_eff/B_eff
    assert so.Kv == pytest.approx(act.Km / (act.R * act.B_eff), rel=1e-12)
    assert so.T1 == pytest.approx(J / act.B_eff, rel=1e-12)
    from app.analysis import linear
    s = 1j * np.array([1.0, 30.0, 400.0])
    P = linear.plant(a0.loop)
    np.testing.assert_allclose(np.polyval(P.num[0][0], s) / np.polyval(P.den[0][0], s),
                               so.Kv / (s * (1 + so.T1 * s)), rtol=1e-12)
    a = analysis("pid", Kp=so.parallel.Kp, Ki=so.parallel.Ki, Kd=0.0)
    expected = math.degrees(math.atan((factor**2 - 1) / (2 * factor)))
    assert so.pm_deg == pytest.approx(expected, rel=1e-12)
    assert a.bode.pm == pytest.approx(expected, rel=1e-6)
    assert a.bode.wcp == pytest.approx(1 / (factor * so.T1), rel=1e-6)
    assert joint_step.quantity("phase_margin", a, None) == pytest.approx(expected, rel=1e-6)


def test_symmetric_optimum_meets_the_lesson_exercise():
    le = LESSONS["pid"]
    so = js_designs.symmetric_optimum_of(analysis("pid"), 2.0)
    ex = next(e for e in le.exercises if e.check.quantity == "so_a")
    kp_step, ki_step = le.slider("Kp").step, le.slider("Ki").step
    Kp, Ki = round(so.parallel.Kp / kp_step) * kp_step, round(so.parallel.Ki / ki_step) * ki_step
    a = analysis("pid", Kp=Kp, Ki=Ki, Kd=0.0)
    assert ex.check.passes(joint_step.quantity("so_a", a, None))
    assert joint_step.quantity("phase_margin", a, None) == pytest.approx(36.87, abs=0.2)


@pytest.mark.parametrize("factor", [1.5, 2.0, 3.0])
def test_so_a_is_the_symmetric_optimums_a_and_nothing_else(factor):
    so = js_designs.symmetric_optimum_of(analysis("pid"), factor).parallel
    a = analysis("pid", Kp=so.Kp, Ki=so.Ki, Kd=0.0)
    assert joint_step.quantity("so_a", a, None) == pytest.approx(factor, rel=1e-9)
    # the same margin by another PI (K_i held at 400, K_p lowered until 36.9°) is not a symmetric optimum
    from scipy.optimize import brentq
    pm = lambda kp: analysis("pid", Kp=kp, Ki=400.0, Kd=0.0).bode.pm - 36.87          # noqa: E731
    kp = brentq(pm, 5.0, 12.0)
    other = analysis("pid", Kp=kp, Ki=400.0, Kd=0.0)
    assert other.bode.pm == pytest.approx(36.87, abs=0.01)
    assert joint_step.quantity("so_a", other, None) is None


# --- anti-windup ------------------------------------------------------------------------------------
def test_antiwindup_runs_are_the_experiments_own():
    so = js_designs.symmetric_optimum_of(analysis("pid"), 2.0)
    a = analysis("pid", Kp=so.parallel.Kp, Ki=so.parallel.Ki, Kd=0.0, step=30.0)
    runs = {kind: variants.simulation_of(a, replace(a.exp, antiwindup=kind), tuple(a.loops))   # as the view
            for kind in joint_step.ANTIWINDUP}
    spec = figures.antiwindup_spec(plots.frame(a), plots.runs(a, runs), a.exp.antiwindup)
    valid(spec)
    for kind in ("clamp", "backcalc"):                         # independent path: run_joint_step
        direct = joint_step.run_joint_step(replace(a.exp, antiwindup=kind)).metrics
        assert runs[kind].metrics["overshoot_pct"] == pytest.approx(direct["overshoot_pct"], rel=1e-9)
        name = next(t["name"] for t in spec["data"] if t.get("legendgroup") == kind)
        assert f"overshoot {direct['overshoot_pct']:.1f} %" in name
    # windup: without anti-windup the integrator ruins the step (overshoot or no settling at all)
    none = runs["none"].metrics
    assert not none["stable"] or none["overshoot_pct"] > 3 * runs["clamp"].metrics["overshoot_pct"]
    assert runs["clamp"].metrics["overshoot_pct"] < 10


def test_choice_reaches_the_experiment_and_is_validated(tmp_path):
    le = LESSONS["pid"]
    assert le.initial_values()["antiwindup"] == "none"
    assert joint_step.from_lesson(le, {**le.initial_values(), "antiwindup": "clamp"}).antiwindup == "clamp"
    with pytest.raises(ParamError):
        joint_step.from_lesson(le, {**le.initial_values(), "antiwindup": "magic"})
    text = le.source.read_text(encoding="utf-8").replace("options: [none, clamp, backcalc]",
                                                         "options: [none, clamp, wishful]")
    path = tmp_path / "pid.md"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(LessonError) as info:
        load_lesson(path)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "wishful" in s)
    assert f"pid.md:{line}: field 'choices[0].options[2]'" in str(info.value)


# --- state-space designs -------------------------------------------------------------------------------
def hand_model(a: joint_step.Analysis):
    act, J = a.actuator, a.loop.J_eff
    A = np.array([[0.0, 1.0], [0.0, -act.B_eff / J]])
    B = np.array([[0.0], [act.Km / (act.R * J)]])
    return A, B


def sorted_c(z):
    return np.sort_complex(np.asarray(z, dtype=complex))


@pytest.mark.parametrize("values", [{}, {"wn_des": 120.0, "zeta_des": 1.0, "obs_factor": 2.0, "Q_omega": 1.0}])
def test_pole_map_is_eig_of_the_designed_loops(values):
    a = analysis("state-space", **values)
    ds = js_designs.designs(a)
    A, B = hand_model(a)
    # compared as characteristic polynomials: a double pole (ζ = 1) is only known to √ε
    for kind, d in ds.items():
        np.testing.assert_allclose(np.real(np.poly(d.poles)), np.poly(A - B @ d.K[None, :]), rtol=1e-9)
    wn, zeta = a.exp.wn_des, a.exp.zeta_des
    np.testing.assert_allclose(np.real(np.poly(ds["state_feedback"].poles)), [1.0, 2 * zeta * wn, wn**2], rtol=1e-9)
    # LQR: K = R⁻¹ Bᵀ P with P from the Riccati equation (scipy, independent of python-control)
    Q, R = np.diag([a.exp.Q_theta, a.exp.Q_omega]), np.array([[a.exp.R_u]])
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    np.testing.assert_allclose(ds["lqr"].K, (np.linalg.solve(R, B.T @ P)).ravel(), rtol=1e-6)
    # observer: the poles of the discrete error dynamics, brought back by s = ln z / T, are the
    # asked ones, obs_factor × the controller's (a double pole split by 5 %, as the experiment does)
    obs = ds["observer"].observer_poles
    asked = a.exp.obs_factor * np.roots(np.poly(A - B @ ds["observer"].K[None, :])).astype(complex)
    if len(set(np.round(a.exp.obs_factor * ds["observer"].poles, 9))) < 2:
        asked = a.exp.obs_factor * ds["observer"].poles * np.array([1.0, 1.05])
    np.testing.assert_allclose(obs, sorted_c(asked), rtol=1e-6)
    T = a.exp.period                                           # the same by an independent ZOH
    Ad = scipy.linalg.expm(A * T)
    ctrl = joint_step.make_joint_controller(*joint_step.resolve(ds["observer"].exp))
    np.testing.assert_allclose(ctrl.Ad[0], Ad, rtol=1e-9, atol=1e-12)
    z = np.linalg.eigvals(Ad - np.outer(ctrl.L[0], [1.0, 0.0]))
    np.testing.assert_allclose(sorted_c(np.exp(obs * T)), sorted_c(z), rtol=1e-9)
    spec = figures.pole_map_spec(plots.pole_map(ds))
    valid(spec)
    drawn = sorted_c(np.concatenate([np.asarray(t["x"]) + 1j * np.asarray(t["y"]) for t in spec["data"]]))
    allp = sorted_c(np.concatenate([d.poles for d in ds.values()] + [obs]))
    np.testing.assert_allclose(drawn, allp, rtol=1e-12)


def test_lqr_lesson_zeta_is_the_lqr_design():
    a = analysis("state-space", Q_theta=5000.0)
    p = js_designs.designs(a)["lqr"].poles
    z = -p.real / np.abs(p)
    assert joint_step.quantity("zeta", a, None) == pytest.approx(float(z[0]), rel=1e-9)
    assert z[0] > 1 / math.sqrt(2)                              # the LQR's damping floor with Q_ω = 0


def test_state_space_comparison_runs_each_design():
    a = analysis("state-space")
    s = joint_step.simulate_analysis(a)
    ds = js_designs.designs(a)
    runs = {k: s if k == a.exp.controller else variants.simulation_of(a, d.exp, tuple(d.loops)) for k, d in ds.items()}
    spec = figures.state_space_spec(plots.frame(a), plots.runs(a, runs), a.exp.controller)
    valid(spec)
    for kind, r in runs.items():
        assert r.metrics["stable"]
        direct = joint_step.run_joint_step(ds[kind].exp).metrics
        assert r.metrics["final_error"] == pytest.approx(direct["final_error"], rel=1e-9, abs=1e-12)
        assert r.metrics["overshoot_pct"] == pytest.approx(direct["overshoot_pct"], rel=1e-9, abs=1e-12)
        # the designs reuse resolved loops: they are the ones a fresh resolve gives
        assert joint_step.resolve(replace(a.exp, controller=kind))[1] == list(ds[kind].loops)


def test_same_numbers_gap_is_what_the_figure_says():
    a = analysis("pid", Kp=12.0, Ki=400.0, Kd=0.07)
    f = js_designs.pid_forms(a)
    w = forms_omega(f)
    k, Ti, Td = f.standard.k, f.standard.Ti, f.standard.Td
    D = k * (1 + 1 / (Ti * 1j * w) + Td * 1j * w)
    W = k / (Ti * 1j * w) * (1 + Ti * 1j * w) * (1 + Td * 1j * w)
    gap_db, gap_deg = same_numbers_gap(f.standard, w)
    assert gap_db == pytest.approx(np.max(np.abs(20 * np.log10(np.abs(W / D)))), rel=1e-9)
    assert gap_deg == pytest.approx(np.max(np.abs(np.degrees(np.angle(W / D)))), rel=1e-9)
    assert gap_db > 1.0                                         # visible: T_d/T_i ≈ 0.19 at these gains
    spec = figures.pid_forms_spec(js_designs.pid_forms(a))
    assert any(figures.fmt(gap_db) + " dB" in n["text"].replace("<br>", " ") for n in spec["layout"]["annotations"])


def test_a_dropdown_shows_each_option_by_its_name_and_a_lesson_may_rename_them(tmp_path):
    """The dropdown shows words, not the model's field values ("backcalc"); the exercise's
    "First set …" says what the dropdown shows; labels a lesson gives are checked."""
    from app.figures.tables import _given

    (aw,) = [c for c in LESSONS["pid"].choices if c.name == "antiwindup"]
    assert aw.options == ("none", "clamp", "backcalc")
    assert aw.labels == ("none", "clamping", "back-calculation")
    assert aw.option_of("back-calculation") == "backcalc" and aw.option_of("backcalc") is None
    assert _given(LESSONS["pid"], "antiwindup", "clamp") == "Anti-windup: clamping"
    (ctl,) = [c for c in LESSONS["computed-torque"].choices if c.name == "controller"]
    assert ctl.labels == ("PD", "PD + feedforward", "computed torque")
    text = LESSONS["pid"].source.read_text(encoding="utf-8")
    for labels, field, why in (("[a, b]", "choices[0].labels", "list of 3"), ("[a, a, b]", "choices[0].labels", "different")):
        path = tmp_path / "pid.md"
        path.write_text(text.replace("initial: none, group: Controller}",
                                     f"initial: none, group: Controller, labels: {labels}}}"), encoding="utf-8")
        with pytest.raises(LessonError, match=why) as info:
            load_lesson(path)
        assert f"field '{field}'" in str(info.value)
    path.write_text(text.replace("initial: none, group: Controller}",
                                 "initial: none, group: Controller, labels: [off, clamped, tracking]}"), encoding="utf-8")
    assert [c for c in load_lesson(path).choices if c.name == "antiwindup"][0].labels == ("off", "clamped", "tracking")

"""The numbers the pid and state-space lessons state, computed from the model: the symmetric
optimum's margins and overshoots (reduced model, with L, simulated), the prefilter, windup, and
the observer whose model is or is not the simulated plant. Each against an independent
computation (transfer functions written out here) where one exists, with the tolerance the
text's "about" allows."""
from __future__ import annotations

import math
from dataclasses import replace

import control as ct
import numpy as np
import pytest

from app import figures
from app.control import ObserverBasedFeedback
from app.control.state_space import design_observer, joint_state_space
from app.experiments import joint_step
from app.experiments.joint_step import designs, plots
from app.lessons import load_lessons
from app.references import FilteredStep

LESSONS = load_lessons()


def analysis(lesson_id: str, **values) -> joint_step.Analysis:
    le = LESSONS[lesson_id]
    return joint_step.analyse(joint_step.from_lesson(le, {**le.initial_values(), **values}))


def so_analysis(**values) -> joint_step.Analysis:
    so = designs.symmetric_optimum_of(analysis("pid"), 2.0).parallel
    return analysis("pid", Kp=so.Kp, Ki=so.Ki, Kd=0.0, **values)


def hand_loop(a: joint_step.Analysis, with_L: bool):
    """C(s) = K_p + K_i/s and Θ/V written out: K_m/(s(K_b K_m + (R + L s)(B_m + J s))), or L = 0."""
    act, J, lp = a.actuator, a.loop.J_eff, a.loop
    s = ct.tf("s")
    L = act.L if with_L else 0.0
    P = act.Km / (s * (act.Kb * act.Km + (act.R + L * s) * (act.Bm + J * s)))
    return (lp.Kp + lp.Ki / s) * P


def overshoot(F, t_end=1.0, n=20001) -> float:
    t = np.linspace(0, t_end, n)
    y = ct.step_response(F, t).outputs
    return float(ct.step_info(y, T=t)["Overshoot"])


# --- pid: the symmetric optimum with a = 2 -------------------------------------------------------
def test_margins_reduced_and_with_L():
    a = so_analysis()
    m = designs.loop_models(a)
    assert m.pm_reduced == pytest.approx(math.degrees(math.atan(3 / 4)), rel=1e-6)       # 36.87°
    gm, pm, sm, wg, wc, ws = ct.stability_margins(hand_loop(a, with_L=True))
    assert m.pm_full == pytest.approx(pm, rel=1e-4) and m.wc_full == pytest.approx(wc, rel=1e-4)
    assert 32.5 < m.pm_full < 33.5                                                      # "about 33°"
    assert joint_step.quantity("phase_margin_full", a, None) == m.pm_full
    text = figures.symmetric_optimum_text(designs.symmetric_optimum_of(a, 2.0), m)
    assert f"| phase margin | {figures.fmt(m.pm_reduced)}° | {figures.fmt(m.pm_full)}° |" in text


def test_overshoot_reduced_with_L_and_simulated():
    a = so_analysis(step=1.0)
    m = designs.loop_models(a)
    red = overshoot(ct.feedback(hand_loop(a, False), 1))
    full = overshoot(ct.feedback(hand_loop(a, True), 1))
    assert m.overshoot_reduced == pytest.approx(red, abs=0.1) and 42.5 < red < 44.0      # "about 43 %"
    assert m.overshoot_full == pytest.approx(full, abs=0.1) and 52.0 < full < 54.0       # "about 53 %"
    s = joint_step.simulate_analysis(a)
    assert not s.metrics["saturated"]                                                   # the 1 rad step is linear
    assert 55.0 < s.metrics["overshoot_pct"] < 57.0                                     # "about 56 %"
    assert joint_step.simulate_analysis(so_analysis()).metrics["saturated"]            # the default 10 rad is not


def test_the_prefilter_cancels_the_zero():
    a_off, a_on = so_analysis(step=1.0), so_analysis(step=1.0, prefilter="on")
    T = a_on.exp.Kp / a_on.exp.Ki
    assert T == pytest.approx(4 * a_on.loop.J_eff / a_on.actuator.B_eff, rel=1e-9)      # T_i' = a² T_1
    pf = ct.tf([1.0], [T, 1.0])
    red = overshoot(pf * ct.feedback(hand_loop(a_on, False), 1))
    full = overshoot(pf * ct.feedback(hand_loop(a_on, True), 1))
    m = designs.loop_models(a_on)
    assert m.overshoot_reduced == pytest.approx(red, abs=0.1) and 7.6 < red < 8.6         # "about 8 %" (8.1 %)
    assert m.overshoot_full == pytest.approx(full, abs=0.1) and 6.0 < full < 7.4         # "7 %"
    s_off, s_on = joint_step.simulate_analysis(a_off), joint_step.simulate_analysis(a_on)
    assert 8.5 < s_on.metrics["overshoot_pct"] < 9.6                                     # "9 %"
    assert s_on.metrics["overshoot_pct"] < s_off.metrics["overshoot_pct"] / 5
    assert a_on.metrics.overshoot_pct < a_off.metrics.overshoot_pct / 5
    # the margins are the loop's, untouched by the prefilter
    assert m.pm_full == designs.loop_models(a_off).pm_full
    # the prediction drawn is the prefiltered step response, and the simulated reference is filtered
    y = ct.step_response(pf * ct.feedback(hand_loop(a_on, False), 1), a_on.t).outputs
    np.testing.assert_allclose(a_on.theta, y, atol=1e-6)
    np.testing.assert_allclose(s_on.theta_ref, 1.0 - np.exp(-s_on.t / T), atol=1e-12)
    tr = figures.common.reference_trace(plots.frame(a_on))
    np.testing.assert_allclose(tr["y"], 1.0 - np.exp(-np.asarray(tr["x"]) / T), rtol=1e-12)


def test_filtered_step_derivatives():
    ref = FilteredStep(np.array([0.0]), np.array([2.0]), 0.05, t0=0.1)
    ts = np.array([0.0, 0.1, 0.13, 0.4])
    q, qd, qdd = ref.sample_many(ts)
    np.testing.assert_allclose(q[:, 0], [0.0, 0.0, 2 * (1 - math.exp(-0.6)), 2 * (1 - math.exp(-6.0))], rtol=1e-12)
    h = 1e-6
    fd = (ref.sample(0.13 + h)[0] - ref.sample(0.13 - h)[0]) / (2 * h)
    assert qd[2, 0] == pytest.approx(fd[0], rel=1e-6)
    assert qdd[2, 0] == pytest.approx(-qd[2, 0] / 0.05, rel=1e-12)
    assert FilteredStep(0.0, 1.0, 0.0).sample(0.0)[0][0] == 1.0


def test_windup_at_30_rad():
    a = so_analysis(step=30.0)
    m = {aw: joint_step.run_joint_step(replace(a.exp, antiwindup=aw)).metrics for aw in joint_step.ANTIWINDUP}
    assert not m["none"]["stable"] or m["none"]["overshoot_pct"] is None               # no settled step
    none = joint_step.simulate_analysis(a)                                               # the lesson's own: none
    assert not none.metrics["stable"] and 1.7 < np.max(none.theta) / 30.0 < 2.0         # "nearly twice the step"
    assert 1.6 < m["clamp"]["overshoot_pct"] < 2.6                                      # "about 2 %"
    assert 6.5 < m["backcalc"]["overshoot_pct"] < 7.5                                   # "about 7 %"


# --- state-space: the observer and separation ------------------------------------------------------
def gaps(model: str, factors=(1.0, 10.0)) -> dict[float, float]:
    return {f: joint_step.quantity("observer_gap", a := analysis("state-space", obs_factor=f, observer_model=model),
                                   joint_step.simulate_analysis(a)) for f in factors}


def test_the_reduced_observer_changes_the_step():
    g = gaps("reduced")
    assert 5.0 < g[1.0] < 6.0 and 0.6 < g[10.0] < 1.0                                   # "5.5 %", "0.8 %"
    g_grav = gaps("reduced+gravity")
    assert abs(g_grav[1.0] - g[1.0]) < 0.3                                              # "almost nothing"
    a = analysis("state-space", obs_factor=1.0)
    d = designs.designs(a)
    over = {k: joint_step.run_joint_step(d[k].exp).metrics["overshoot_pct"] for k in ("observer", "state_feedback")}
    assert 9.7 < over["observer"] < 10.7 and 6.5 < over["state_feedback"] < 7.4          # "10 % instead of 7 %"


def test_the_complete_observer_does_not():
    g = gaps("full+gravity")
    assert g[1.0] < 0.25 and g[10.0] < 0.15                                              # "0.2 %", "0.1 %"
    over = []
    for f in (1.0, 2.0, 5.0, 10.0):
        d = designs.designs(analysis("state-space", obs_factor=f, observer_model="full+gravity"))
        over.append(joint_step.run_joint_step(d["observer"].exp).metrics["overshoot_pct"])
    assert max(over) - min(over) < 0.2
    red = [joint_step.run_joint_step(designs.designs(analysis("state-space", obs_factor=f))["observer"].exp)
           .metrics["overshoot_pct"] for f in (1.0, 10.0)]
    assert red[0] - red[1] > 3.0


def test_the_complete_observer_rests_at_rest():
    """Started at its own rest (the true state), the load-aware observer holds the arm still."""
    a = analysis("state-space", observer_model="full+gravity")
    d = designs.designs(a)["observer"]
    res, q0, m = joint_step.run_job(replace(d.exp, step=0.0, duration=0.05), d.loops)
    assert np.max(np.abs(res.q[:, 0] - res.q[0, 0])) < 1e-9


def test_an_exact_observer_is_not_excited_by_the_input_nor_by_a_known_load():
    """On the exact discrete model with a load w entering through E, an observer told w keeps
    x̂ = x for any input; one not told drifts away."""
    sys = joint_state_space(2e-4, 3e-2, 0.14)
    E = np.array([0.0, -50.0])
    T = 1e-3
    told = design_observer(sys, T, [-30.0, -31.0], E)
    plain = design_observer(sys, T, [-30.0, -31.0])
    w = lambda y: np.array([0.3 + 0.2 * np.sin(y[0])])                                   # noqa: E731
    runs = {}
    for name, obs, known in (("told", told, w), ("plain", plain, None)):
        ctrl = ObserverBasedFeedback(T, np.array([5.0, 0.1]), 5.0, obs, known_input=known)
        ctrl.estimate0 = np.array([[0.2, 0.0]])
        ctrl.reset(1)
        x, worst = np.array([0.2, 0.0]), 0.0
        for k in range(300):
            u = ctrl.output(k * T, np.array([1.0]), np.zeros(1), x[:1], x[1:])
            ctrl.commit(u)
            x = told.Ad @ x + told.Bd * u[0] + told.Ed * w(x[:1])[0]
            worst = max(worst, float(np.max(np.abs(ctrl.estimate[0] - x))))
        runs[name] = worst
    assert runs["told"] < 1e-10 and runs["plain"] > 1e-3


def test_the_observer_factors_figure_draws_the_runs_and_their_gaps():
    import plotly.graph_objects as go
    from app.page import variants
    a = analysis("state-space", obs_factor=1.0)
    jobs = designs.observer_jobs(a, designs.OBSERVER_FACTORS)
    sims = [variants.simulation_of(a, e, lp) for e, lp in jobs]
    keys = ["sf"] + [f"{f:g}" for f in designs.OBSERVER_FACTORS]
    gaps = {k: designs.gap_pct(sims[0].theta, s.theta, a.exp.step) for k, s in zip(keys[1:], sims[1:])}
    spec = figures.observer_factors_spec(plots.frame(a), plots.runs(a, dict(zip(keys, sims))), gaps, "reduced", "1")
    go.Figure(spec)
    figures.to_json(spec)
    assert gaps["1"] == pytest.approx(joint_step.quantity("observer_gap", a, joint_step.simulate_analysis(a)), rel=1e-9)
    names = [t["name"] for t in spec["data"] if t.get("legendgroup") == "1"]
    assert f"gap {gaps['1']:.2f} %" in names[0] and "(slider)" in names[0]
    assert sum(1 for t in spec["data"] if t.get("showlegend", True)) == 1 + len(keys)      # θ* and one per run

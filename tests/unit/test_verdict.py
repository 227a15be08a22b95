"""A simulated run's verdict before its step metrics (app.analysis.settling, joint-step metrics),
and the stability limits of the loop with L and with the controller's sampling (Routh of the
third-order polynomial, app.analysis.sampled), against formulas derived here and the simulation."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from app import figures
from app.analysis import linear, sampled, settling
from app.experiments.joint_step import plots
from app.experiments.joint_step.analysis import analyse, simulate_analysis
from app.experiments.joint_step.design import resolve
from app.experiments.joint_step.simulate import run_job
from app.experiments.joint_step.spec import load

T = np.linspace(0.0, 1.0, 1001)


# --- the verdict on synthetic signals ----------------------------------------------------------
def test_a_decaying_response_has_settled():
    y = 1 - np.exp(-T / 0.05) * np.cos(60 * T)
    assert settling.verdict(y, None, 0.02).kind == "settled"


def test_a_sustained_swing_through_the_limit_is_a_limit_cycle():
    y = 1 + 0.5 * np.sign(np.sin(2 * np.pi * 10 * T))
    v = settling.verdict(y, np.ones_like(T, bool), 0.02)
    assert (v.kind, v.text, v.stable, v.settled) == ("limit_cycle", "unstable: limit cycle through the voltage limit",
                                                     False, False)


def test_a_swing_that_grows_unsaturated_is_unstable_and_one_that_dies_slowly_has_not_settled():
    grow = np.exp(2 * T) * np.sin(2 * np.pi * 10 * T)
    assert settling.verdict(grow, np.zeros_like(T, bool), 0.02).kind == "growing"
    ring = 1 + np.exp(-T) * np.sin(2 * np.pi * 10 * T)            # e^-1 at the end: still ringing
    v = settling.verdict(ring, np.ones_like(T, bool), 0.02)     # saturated or not: it is dying out
    assert (v.kind, v.stable) == ("not_settled", True)


def test_a_creeping_joint_has_not_settled_and_a_stopped_run_diverged():
    assert settling.verdict(T, None, 0.02).kind == "not_settled"
    v = settling.verdict(T, None, 0.02, diverged="the motion diverged (the state grew without bound)")
    assert v.kind == "diverged" and v.text.startswith("unstable: the motion diverged")
    assert settling.verdict(np.full_like(T, np.nan), None, 0.02).kind == "diverged"


# --- the course's example: L beyond the limit on the pendulum ----------------------------------
def l_critical(a, J: float, Kp: float) -> float:
    """Routh on L J s³ + (L B_m + R J) s² + (R B_m + K_b K_m) s + K_m K_p (velocity feedback,
    K_d = 0): a2 a1 > a3 a0 ⇔ L < R J c/(J K_m K_p − B_m c), c = R B_m + K_b K_m."""
    c = a.R * a.Bm + a.Kb * a.Km
    return a.R * J * c / (J * a.Km * Kp - a.Bm * c)


def kp_critical(a, J: float, Kd: float) -> float:
    """The same condition solved for K_p at K_d: K_p < (L B_m + R J)(c + K_d K_m)/(L J K_m)."""
    c = a.R * a.Bm + a.Kb * a.Km
    return (a.L * a.Bm + a.R * J) * (c + Kd * a.Km) / (a.L * J * a.Km)


def example(L: float):
    return load("pendulum", joint=0, controller="tacho", Kp=20, Kd=0, step=1.8, L=L, duration=0.4)


def test_the_issue_example_is_a_limit_cycle_with_no_step_metrics():
    m = run_job(example(0.05))[2]
    assert m["verdict"] == "limit_cycle" and m["stable"] is False and m["settled"] is False
    assert m["saturated"] and m["peak_voltage"] == pytest.approx(40.0)
    assert all(m[k] is None for k in ("overshoot_pct", "settling_time", "rise_time", "final_error"))
    assert abs(m["end_error"]) > 1.0                       # it ends far from the target, mid-swing


def test_the_inductance_limit_is_routh_on_the_third_order_polynomial():
    a = analyse(example(0.01))
    act, J = a.actuator, a.exp.J_eff
    L_c = l_critical(act, J, 20.0)
    assert L_c == pytest.approx(0.0196, abs=0.0005)        # the lesson's 19.6 mH
    for L, stable in ((0.97 * L_c, True), (1.03 * L_c, False)):
        loop = dataclasses.replace(analyse(example(L)).loop, model="full")
        assert linear.is_stable(loop) is stable
    # the reduced model never notices L
    assert linear.is_stable(analyse(example(0.05)).loop)


def test_the_simulated_joint_follows_the_sampled_verdict_as_L_grows():
    """actuated-joint's text: settled at 12 mH, not settled within the 0.4 s run from ~14 mH,
    unstable near 19 mH (the sampled loop's limit, a little under Routh's 19.6 mH)."""
    got = {L: run_job(example(L))[2]["verdict"] for L in (0.012, 0.0145, 0.0185, 0.0195, 0.025)}
    assert got[0.012] == "settled"
    assert got[0.0145] == "not_settled" and got[0.0185] == "not_settled"
    assert got[0.0195] in ("growing", "limit_cycle") and got[0.025] == "limit_cycle"
    full = dataclasses.replace(analyse(example(0.0185)).loop, model="full")
    assert sampled.is_stable(full, 1e-3) and not sampled.is_stable(dataclasses.replace(
        full, actuator=dataclasses.replace(full.actuator, L=0.0195)), 1e-3)


# --- the gain limits ---------------------------------------------------------------------------
@pytest.mark.parametrize("kd", [0.0, 0.05, 0.2])
def test_the_full_models_kp_range_is_the_routh_bound(kd):
    a = analyse(load("pendulum", joint=0, controller="tacho", Kd=kd))
    reduced, full = dataclasses.replace(a.loop, model="reduced"), dataclasses.replace(a.loop, model="full")
    assert linear.stable_intervals(reduced) == ((0.0, math.inf),)
    ((lo, hi),) = linear.stable_intervals(full)
    assert lo == 0.0 and hi == pytest.approx(kp_critical(a.actuator, a.exp.J_eff, kd), rel=1e-9)


def test_a_reduced_pid_needs_a_least_kp_and_with_L_also_a_largest():
    """Routh on J s³ + (B_eff + K_d k) s² + K_p k s + K_i k (k = K_m/R): K_p > K_i J/(B_eff + K_d k)."""
    a = analyse(load("puma560", joint=1, controller="pid"))
    act, J, lp = a.actuator, a.exp.J_eff, a.loop
    k = act.Km / act.R
    ((lo, hi),) = linear.stable_intervals(lp)
    assert lo == pytest.approx(lp.Ki * J / (act.B_eff + lp.Kd * k), rel=1e-9) and hi == math.inf
    ((lo_f, hi_f),) = linear.stable_intervals(dataclasses.replace(lp, model="full"))
    assert lo < lo_f < 1.05 * lo and 100 < hi_f < 200


def test_sampling_lowers_the_limit_and_vanishes_as_T_goes_to_zero():
    a = analyse(load("pendulum", joint=0, controller="tacho", Kd=0.0))
    full = dataclasses.replace(a.loop, model="full")
    k_c = kp_critical(a.actuator, a.exp.J_eff, 0.0)
    limits = {T: sampled.stable_intervals(full, T, "Kp", (k_c,))[0][1] for T in (1e-3, 1e-4, 1e-5)}
    assert limits[1e-3] < limits[1e-4] < limits[1e-5] < k_c
    assert limits[1e-5] == pytest.approx(k_c, rel=0.005)
    assert limits[1e-3] == pytest.approx(67.9, rel=0.01)   # the half-period delay costs 14 %


def test_the_sampled_matrix_is_the_zoh_of_the_plant_under_the_law():
    """The tacho law u_k = −K_p θ_k − K_d θ̇_k on the ZOH plant: z_{k+1} = (A_d − B_d K) z_k,
    with A_d, B_d from python-control's c2d of the same state space."""
    import control as ct
    a = analyse(load("pendulum", joint=0, controller="tacho"))
    full = dataclasses.replace(a.loop, model="full")
    act, J = a.actuator, a.exp.J_eff
    A = np.array([[0, 1, 0], [0, -act.Bm / J, act.Km / J], [0, -act.Kb / act.L, -act.R / act.L]])
    B = np.array([[0], [0], [1 / act.L]])
    d = ct.c2d(ct.ss(A, B, np.eye(3), 0), 1e-3, method="zoh")
    expected = np.asarray(d.A) - np.asarray(d.B) @ np.array([[full.Kp, full.Kd, 0.0]])
    assert np.allclose(sampled.closed_loop_matrix(full, 1e-3), expected, rtol=1e-9, atol=1e-12)


def test_the_simulated_pendulum_goes_unstable_at_the_sampled_limit():
    """Velocity feedback, K_d = 0, a small step (no saturation before the swing grows): below
    the sampled limit the run settles, above it the swing grows."""
    a = analyse(load("pendulum", joint=0, controller="tacho", Kd=0.0))
    k_s = sampled.stable_intervals(dataclasses.replace(a.loop, model="full"), 1e-3, "Kp",
                                   (kp_critical(a.actuator, a.exp.J_eff, 0.0),))[0][1]
    run = lambda kp: run_job(load("pendulum", joint=0, controller="tacho", Kp=kp, Kd=0.0, step=0.05,  # noqa: E731
                                  duration=2.0, coulomb=0))[2]
    assert run(0.93 * k_s)["settled"]
    assert not run(1.07 * k_s)["stable"]


def test_the_geared_shoulder_limits_the_lesson_states():
    """geared-joint: with L about 95 V/rad, sampled about 81 V/rad (K_d = 0.05, K_i = 0); the
    simulated arm gives way near 90 V/rad."""
    a = analyse(load("puma560", joint=1, controller="pid", Kp=20, Kd=0.05, Ki=0, J_eff=4.48e-4, coulomb=0))
    reduced, full, samp = plots.stability(a)
    assert reduced.intervals == ((0.0, math.inf),)
    assert full.intervals[0][1] == pytest.approx(95, abs=1.5)
    assert samp.intervals[0][1] == pytest.approx(81, abs=1.5)
    run = lambda kp: run_job(load("puma560", joint=1, controller="pid", Kp=kp, Kd=0.05, Ki=0,  # noqa: E731
                                  J_eff=4.48e-4, coulomb=0, step=0.2, duration=1.5))[2]
    assert run(80)["settled"] and run(86)["verdict"] == "not_settled"
    assert run(92)["verdict"] == "limit_cycle" and not run(96)["stable"]


def test_the_pd_tacho_ceiling_the_lesson_states():
    a = analyse(load("pendulum", joint=0, controller="pd", R=8.0, Kp=40, Kd=0.0, coulomb=0))
    _, full, samp = plots.stability(a)
    assert full.intervals[0][1] == pytest.approx(430, rel=0.01)
    assert samp.intervals[0][1] == pytest.approx(235, rel=0.01)


# --- what the page shows -------------------------------------------------------------------------
def test_the_panel_and_the_locus_show_the_three_verdicts():
    a = analyse(load("puma560", joint=1, controller="pid", Kp=20, Kd=0.05, Ki=0, J_eff=4.48e-4))
    text = figures.stability_panel(plots.stability(a))
    assert "reduced (L = 0) | every K_p > 0 V/rad" in text and "K_p < 95.1 V/rad" in text
    assert "sampled every 1 ms (as simulated) | K_p < 81.1 V/rad" in text and "s³" in text
    spec = figures.root_locus_spec(plots.locus_plot(a, "Kp"))
    names = {t.get("name") for t in spec["data"]}
    assert {"with L (as simulated)", "jω crossing with L"} <= names
    note = next(n["text"].replace("<br>", " ") for n in spec["layout"]["annotations"] if n["text"].replace("<br>", " ").startswith("with L"))
    assert "K_p < 95.1" in note and "K_p < 81.1" in note and note.endswith("here stable")
    above = analyse(load("puma560", joint=1, controller="pid", Kp=90, Kd=0.05, Ki=0, J_eff=4.48e-4))
    note = next(n["text"].replace("<br>", " ") for n in figures.root_locus_spec(plots.locus_plot(above, "Kp"))["layout"]["annotations"]
                if n["text"].replace("<br>", " ").startswith("with L"))
    assert note.endswith("here UNSTABLE")


def test_the_readout_and_the_chart_say_why_there_are_no_metrics():
    a = analyse(example(0.05))
    s = simulate_analysis(a)
    text = figures.readout(plots.readout(a, s))
    assert "**Simulated robot: unstable: limit cycle through the voltage limit**" in text
    assert "| overshoot [%] | 5.64 | unstable |" in text and "| peak voltage [V] | — | 40 |" in text
    notes = [n["text"].replace("<br>", " ") for n in figures.step_response_spec(plots.step_plot(a, s))["layout"]["annotations"]]
    assert any(n == "simulated robot: UNSTABLE — limit cycle through the voltage limit" for n in notes)


def test_a_finer_step_where_a_mode_is_lightly_damped():
    """Backward Euler adds ζ ≈ ωh/2: the step is cut for a lightly damped mode, not for ζ = 1."""
    assert resolve(load("pendulum", joint=0, controller="tacho", Kp=60, Kd=0))[0].dt < 1e-4
    assert resolve(load("pendulum", joint=0, controller="pd", R=8.0, Kp=40, Kd=0.3))[0].dt == 1e-3


def test_the_worst_case_inertia_overdamps_the_light_postures():
    """geared-joint: ζ ∝ 1/√J_eff, so ζ = 1 at the worst J_eff gives ζ = √(J_worst/J_least) ≈ 1.19
    at the least; tuned at the mean, the worst posture gets √(J_mean/J_worst) ≈ 0.92."""
    a = analyse(load("puma560", joint=1, controller="pid", Ki=0))     # K_d for ζ = 1 at the worst J_eff
    assert a.zeta_wn[0] == pytest.approx(1.0, abs=1e-9)
    J, z, w = plots.at_least_inertia(a)
    assert J == a.j_eff.min and J / a.j_eff.worst == pytest.approx(0.70, abs=0.01)
    assert z == pytest.approx(math.sqrt(a.j_eff.worst / J), rel=1e-9) and z == pytest.approx(1.19, abs=0.01)
    assert w == pytest.approx(a.zeta_wn[1] * math.sqrt(a.j_eff.worst / J), rel=1e-9)
    assert math.sqrt(a.j_eff.mean / a.j_eff.worst) == pytest.approx(0.92, abs=0.01)
    assert "at the least" in figures.readout(plots.readout(a)) and "1.19, " in figures.readout(plots.readout(a))
    assert plots.at_least_inertia(analyse(load("pendulum", joint=0, controller="tacho"))) is None

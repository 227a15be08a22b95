"""The I.4.4 lesson adaptive-control (planar 2R, torque mode, Slotine–Li and RLS): its quantities,
figures, views and exercises against independent computations — the base parameters written
out by hand from the URDF's and the robot file's numbers, the error envelope and the estimate
error recomputed from the run's raw samples. Tolerances are stated where they are used."""
from __future__ import annotations


import numpy as np
import plotly.graph_objects as go
import pytest

from app import figures
from app.experiments.registry import get
from app.figures import adaptive as fa
from app.lessons import load_lessons
from app.page.exercises import evaluate
from app.ui.views import adaptive as views
from fake_view import fake_context

LESSON = load_lessons()["adaptive-control"]
TRACK = get("joint-track")

# planar2r.urdf / planar2r.yaml, by hand
M1, L1, C1, I1 = 3.0, 0.5, 0.25, 0.06296875        # link 1: mass, length, COM, inertia about its COM (x)
M2, L2, C2, I2 = 2.0, 0.4, 0.2, 0.026866666666666674
IA = (200e-6 * 50**2, 33e-6 * 30**2)                 # J_m / r², r = 1/G
FV = (0.817e-3 * 50**2, 71.2e-6 * 30**2)             # B_m / r²
LIMITS = (0.228 * 40 / (1.6 / 50), 0.07 * 40 / (3.5 / 30))   # K_m v_max / (R r): 285 and 24 N·m


def base_parameters(p: float) -> np.ndarray:
    """β of the arm with a point mass p at the tip, in the regressor's order: m1·cy1 + 0.5·m2,
    m1·cz1, Ixx1 + 0.25·m2 + Ia1, m2·cy2, m2·cz2, Ixx2 (about joint 2), Ia2, Fv1, Fv2."""
    m2 = M2 + p
    first2 = M2 * C2 + p * L2
    return np.array([M1 * C1 + L1 * m2, 0.0, I1 + M1 * C1**2 + L1**2 * m2 + IA[0], first2, 0.0,
                     I2 + M2 * C2**2 + p * L2**2, IA[1], FV[0], FV[1]])


def run(**changes):
    a = TRACK.analyse(TRACK.from_lesson(LESSON, {**LESSON.initial_values(), **changes}))
    s = TRACK.simulation(a)
    return a, s, evaluate(LESSON, a, s, TRACK.values_of(a))


@pytest.fixture(scope="module")
def initial():
    return run()


# --- the estimates and the quantities -----------------------------------------------------------------
def test_the_base_parameters_are_the_hand_ones(initial):
    """Names and values (1e-12) of β with the 1 kg payload and of the nominal â₀; the payload moves
    exactly four of them, by 0.5p, 0.25p, 0.4p and 0.16p."""
    _, s, _ = initial
    est = s.metrics["estimates"]
    assert est["names"] == ["m1·cy1 + 0.5·m2", "m1·cz1", "Ixx1 + 0.25·m2 + Ia1", "m2·cy2", "m2·cz2", "Ixx2",
                            "Ia2", "Fv1", "Fv2"]
    assert np.allclose(est["true"], base_parameters(1.0), rtol=1e-12, atol=1e-12)
    assert np.allclose(est["initial"], base_parameters(0.0), rtol=1e-12, atol=1e-12)
    moved = base_parameters(1.0) - base_parameters(0.0)
    assert np.allclose(moved, [0.5, 0, 0.25, 0.4, 0, 0.16, 0, 0, 0], atol=1e-12)


def test_the_quantities_from_the_raw_run(initial):
    """estimate_error = ‖â − β‖/‖â₀ − β‖ from the hand β (1e-12); last_second_error = max |q* − q|
    over t ∈ [9, 10] s from the samples (exact); estimate_4 = the final m2·cy2; the drive of joint 2
    saturates in the catch-up (share 1). Measured: 4.2 % and 1.38 mrad (asserted within 3–6 % and
    1–2 mrad, against 51 mrad without adaptation)."""
    a, s, _ = initial
    q = TRACK.quantities
    final = np.asarray(s.metrics["estimates"]["final"])
    beta, beta0 = base_parameters(1.0), base_parameters(0.0)
    want = np.linalg.norm(final - beta) / np.linalg.norm(beta0 - beta)
    assert q["estimate_error"].get(a, s) == pytest.approx(want, rel=1e-12)
    assert 0.03 < want < 0.06
    res = s.result
    last = np.max(np.abs(res.q_ref - res.q)[res.t >= 9.0 - 1e-9])
    assert q["last_second_error"].get(a, s) == last
    assert 1e-3 < last < 2e-3
    assert q["estimate_4"].get(a, s) == final[3]
    assert q["peak_torque_share"].get(a, s) == 1.0 and s.metrics["saturated_joints"] == [2]


def test_the_torque_share_against_the_hand_limits():
    """With one sine per joint nothing saturates: the share is max_k peak |τ_k| / (285, 24) N·m
    (1e-12), the limits by hand from K_m, v_max, R and the gear."""
    a, s, _ = run(amplitude2=0.0)
    peak = np.max(np.abs(s.result.tau), axis=0)
    assert not s.result.saturated.any()
    assert TRACK.quantities["peak_torque_share"].get(a, s) == pytest.approx(max(peak / LIMITS), rel=1e-12)
    assert LIMITS == pytest.approx((285.0, 24.0), rel=1e-12)


def test_no_payload_leaves_nothing_to_learn():
    a, s, _ = run(payload=0.0)
    assert TRACK.quantities["estimate_error"].get(a, s) is None
    spec = fa.estimates_spec(*_history(s), s.metrics["estimates"]["names"], "Slotine–Li")
    assert any("nothing to learn" in n["text"].replace("<br>", " ") for n in spec["layout"]["annotations"])


def test_persistency_of_excitation_and_rls():
    """One sine per joint: Slotine–Li's estimate ends > 25 % off (measured 41 %) while its last
    second's error is below 10 mrad (6.0); RLS on the same motion ends below 2 % (0.8 %)."""
    a, s, _ = run(amplitude2=0.0)
    assert TRACK.quantities["estimate_error"].get(a, s) > 0.25
    assert TRACK.quantities["last_second_error"].get(a, s) < 0.010
    a, s, _ = run(amplitude2=0.0, controller="adaptive-rls")
    assert TRACK.quantities["estimate_error"].get(a, s) < 0.02


# --- the figures ----------------------------------------------------------------------------------------
def assert_valid(spec: dict) -> None:
    go.Figure(figures.figure(spec).to_dict())      # plotly's own validation
    figures.to_json(spec)                          # raises on NaN / ∞


def _history(s):
    est = s.metrics["estimates"]
    h = est["history"]
    return h["t"], np.asarray(h["values"]), est["true"], est["initial"]


def test_the_estimates_figure(initial):
    """Top: ‖â − β‖/‖â₀ − β‖ along the history from the hand β (1e-12), 1 at t = 0 within the
    first recorded commit's change; below: â_i/β_i of the 7 parameters with β ≠ 0, clipped to
    the band; the two zero ones named in a note."""
    _, s, _ = initial
    t, values, _, _ = _history(s)
    spec = fa.estimates_spec(t, values, base_parameters(1.0), base_parameters(0.0), s.metrics["estimates"]["names"],
                             "Slotine–Li")
    assert_valid(spec)
    top = spec["data"][0]
    want = np.linalg.norm(values - base_parameters(1.0), axis=1) / np.linalg.norm(base_parameters(0.0) - base_parameters(1.0))
    assert np.allclose(top["y"], np.maximum(want, fa.ERROR_FLOOR), rtol=1e-12)
    ratios = [d for d in spec["data"] if d.get("yaxis") == "y2" and d["name"] != "the arm's β"]
    assert [d["name"] for d in ratios] == ["m1·cy1 + 0.5·m2", "Ixx1 + 0.25·m2 + Ia1", "m2·cy2", "Ixx2", "Ia2", "Fv1",
                                           "Fv2"]
    m2cy2 = next(d for d in ratios if d["name"] == "m2·cy2")
    assert np.allclose(m2cy2["y"], np.clip(values[:, 3] / 0.8, -1.1, 3.1), rtol=1e-12)
    assert m2cy2["y"][-1] == pytest.approx(1.0, abs=0.01)          # the estimate ends on the arm's value
    assert any("m1·cz1, m2·cz2" in n["text"].replace("<br>", " ") for n in spec["layout"]["annotations"])


def test_the_envelope_figure_is_the_per_second_maximum(initial):
    """Each marker is 1000 × the largest |e| of its second from the raw samples (1e-12 mrad),
    placed at the second's middle."""
    _, s, _ = initial
    res = s.result
    env = np.asarray(s.metrics["error_envelope"])
    spec = fa.envelope_spec([fa.EnvelopeRun("this page", env)], (1, 2))
    assert_valid(spec)
    for j, axis in enumerate(("y", "y2")):
        trace = next(d for d in spec["data"] if d["yaxis"] == axis)
        assert np.allclose(trace["x"], np.arange(10) + 0.5)
        for k in (0, 4, 9):
            rows = (res.t >= k - 1e-9) & (res.t < k + 1 - 1e-9) if k < 9 else res.t >= 9 - 1e-9
            assert trace["y"][k] == pytest.approx(1000 * np.max(np.abs(res.error[rows, j])), rel=1e-12)


@pytest.mark.parametrize("name, unit", [("m1·cy1 + 0.5·m2", "kg·m"), ("Ixx1 + 0.25·m2 + Ia1", "kg·m²"),
                                        ("Ia2", "kg·m²"), ("Fv1", "N·m·s/rad"), ("m2", "kg"), ("m2·cz2", "kg·m")])
def test_parameter_units(name, unit):
    assert fa.parameter_unit(name) == unit


# --- the views ------------------------------------------------------------------------------------------
def _ctx():
    return fake_context(LESSON)


@pytest.mark.parametrize("controller, fixed", [("adaptive-slotine-li", 0.0508), ("adaptive-rls", 0.0471)])
def test_the_views_compare_with_the_law_without_adaptation(controller, fixed):
    """The envelope chart's dashed run is the law without adaptation (Slotine–Li at γ = 0; for
    RLS feedback linearization at the same ω_n, ζ); its last second (measured 50.8 and 47.1 mrad,
    asserted within 2 mrad) is in the readout beside the page's; the readout's table has the hand β."""
    a, s, _ = run(controller=controller)
    shown = {}
    for cls in (views.EnvelopeView, views.EstimatesView):
        v = cls(_ctx())
        v.show = lambda spec, name=cls.__name__: shown.__setitem__(name, spec)
        v.simulated(a, s)
    env = shown["EnvelopeView"]["data"]
    other = next(d for d in env if d["line"]["dash"] == "dash" and d["yaxis"] == "y")
    assert ("γ = 0" if controller == "adaptive-slotine-li" else "feedback linearization") in other["name"]
    last_fixed = max(d["y"][-1] for d in env if d["line"]["dash"] == "dash") / 1000
    assert last_fixed == pytest.approx(fixed, abs=2e-3)
    text = views.AdaptiveReadoutView(_ctx()).text(a, s)
    assert f"| m2·cy2 | kg·m | {figures.fmt(0.8)} | {figures.fmt(0.4)} |" in text
    assert f"without adaptation ({views.fixed_name(a.exp)}): {figures.fmt(1000 * last_fixed)} mrad" in text


def test_the_views_say_when_there_is_no_estimate():
    a = TRACK.analyse(TRACK.from_lesson(LESSON, LESSON.initial_values()))
    from dataclasses import replace
    a = replace(a, exp=replace(a.exp, controller="pd"))
    assert "No estimate" in views.AdaptiveReadoutView(_ctx()).text(a, None)
    assert views.fixed_counterpart(a) is None


# --- the exercises --------------------------------------------------------------------------------------
def test_exercise_1_rich_enough_but_within_the_drives():
    """The estimate error falls with the second amplitude (41 % at 0, 15 % at 0.10, 7 % at 0.12);
    joint 2's drive saturates from about 0.15 rad. 0.12 and 0.13 pass; 0.10 (not learnt) and
    0.2 (saturated) do not."""
    for a2 in (0.12, 0.13):
        assert run(amplitude2=a2)[2][0].passed
    for a2 in (0.10, 0.2):
        assert not run(amplitude2=a2)[2][0].passed


def test_exercise_2_a_faster_rate_up_to_a_point():
    """γ = 1.6: 0.82 mrad and 3.7 % (passes); γ = 1 (1.38 mrad) and γ = 5 (estimate 2.4× its start)
    do not."""
    assert run(gamma=1.6)[2][1].passed
    _, s, st = run(gamma=5.0)
    assert not st[1].passed and TRACK.quantities["estimate_error"].get(None, s) > 1
    assert not run(gamma=1.0)[2][1].passed


def test_exercise_3_payload_from_the_first_moment():
    """m2·cy2 = m2 c2 + p l2 = 0.70 kg·m → p = 0.75 kg: RLS finds it (passes); 0.7 and 0.8 kg do not."""
    p = (0.70 - M2 * C2) / L2
    assert p == pytest.approx(0.75, abs=1e-12)
    assert run(controller="adaptive-rls", amplitude2=0.0, payload=p)[2][2].passed
    for wrong in (0.7, 0.8):
        assert not run(controller="adaptive-rls", amplitude2=0.0, payload=wrong)[2][2].passed


def test_log_ticks_are_written_in_full():
    """1-2-3-5 ticks about the data (a factor 1.5 beyond each end), decades alone past seven ticks."""
    assert fa.log_ticks(150, 350) == pytest.approx([100, 200, 300, 500])
    assert fa.log_ticks(3, 30) == pytest.approx([2, 3, 5, 10, 20, 30])
    assert fa.log_ticks(0.1, 300) == pytest.approx([0.1, 1, 10, 100])

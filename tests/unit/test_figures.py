"""The page's data and figures against independent computations: python-control's step
response, the linear module's poles and margins, the course's formulas. No browser."""
from __future__ import annotations

import base64
import json
import math

import control as ct
import numpy as np
import plotly.graph_objects as go
import pytest

from app.analysis.step import step_response
from app.analysis import linear
from app.lessons import load_lessons
from app.physics.robot import load_robot
from app.experiments import joint_step
from app.page import exercises
from app import figures
from app.figures import common as fcommon
from app.experiments.joint_step import plots
from app.ui.inbox import Inbox


@pytest.fixture(scope="module")
def lesson():
    return load_lessons()["geared-joint"]


def analysis(lesson, **values):
    return joint_step.analyse(joint_step.from_lesson(lesson, {**lesson.initial_values(), **values}))


def trace(fig: go.Figure, name: str):
    return next(t for t in fig.data if t.name == name)


def assert_valid_and_finite(fig: go.Figure) -> None:
    go.Figure(fig.to_dict())                                  # plotly's own validation
    text = fig.to_json()
    assert "NaN" not in text and "Infinity" not in text
    for t in fig.data:
        for arr in (t.x, t.y):
            if arr is not None:
                assert np.all(np.isfinite(np.asarray(arr, dtype=float)))


def _distance_to_polyline(p: complex, z: np.ndarray) -> float:
    a, b = z[:-1], z[1:]
    ab = b - a
    t = np.clip(np.real((p - a) * np.conj(ab)) / np.maximum(np.abs(ab) ** 2, 1e-300), 0, 1)
    return float(np.min(np.abs(a + t * ab - p)))


SETTINGS = [dict(), dict(Kd=0.268), dict(Ki=300.0), dict(Kp=60.0, Kd=0.5, Ki=1000.0), dict(r=0.03, J_eff=2.5e-3)]


@pytest.mark.parametrize("values", SETTINGS)
@pytest.mark.parametrize("gain", ["Kp", "Kd"])
def test_root_locus_marks_the_closed_loop_poles(lesson, values, gain):
    a = analysis(lesson, **values)
    fig = figures.root_locus(plots.locus_plot(a, gain))
    t = trace(fig, "current poles")
    marked = np.sort_complex(np.asarray(t.x) + 1j * np.asarray(t.y))
    np.testing.assert_allclose(marked, linear.closed_loop_poles(a.loop), rtol=1e-12, atol=1e-9)
    # the marked poles lie on the drawn branches (within 2 % of their size: the branches are
    # drawn through sampled gains, the current gain falls between two samples)
    for p in marked:
        d = min(_distance_to_polyline(p, np.asarray(b.x) + 1j * np.asarray(b.y))
                for b in fig.data if b.name == "locus")
        assert d <= 0.02 * max(1.0, abs(p)), (p, d)
    assert_valid_and_finite(fig)


@pytest.mark.parametrize("values", SETTINGS)
def test_step_prediction_is_pythons_controls_step_response(lesson, values):
    a = analysis(lesson, **values)
    fig = figures.step_response(plots.step_plot(a, None))
    t = trace(fig, "linear model")
    x = np.asarray(t.x)
    F = linear.closed_loop_reference(a.loop)
    expected = a.exp.step * np.asarray(ct.step_response(F, T=a.t).outputs) - (a.eps_pos or 0.0)
    np.testing.assert_allclose(np.asarray(t.y), np.interp(x, a.t, expected), rtol=1e-10, atol=1e-12)
    assert set(x) <= set(a.t)                                   # drawn at the computed times
    # ε_pos is the course's r d0 / (K_p K_m / R) (0 with an integrator)
    act = a.actuator
    want = 0.0 if a.exp.Ki else act.r * a.d0 / (a.exp.Kp * act.Km / act.R)
    assert a.eps_pos == pytest.approx(want, rel=1e-12)
    assert_valid_and_finite(fig)


@pytest.mark.parametrize("num, den", [([1.0], [1.0, 1.0]), ([4.0], [1.0, 4.0, 4.0]),   # ζ = 1 exactly
                                      ([2.0, 3.0], [1.0, 2.0, 3.0]), ([1.0, 2.0, 5.0], [2.0, 3.0, 4.0, 5.0]),
                                      ([0.5, 1.0], [1.0, 0.0, 1.0])])                       # marginal
def test_fast_step_response_is_exact(num, den):
    t = np.linspace(0.0, 6.0, 301)
    F = ct.tf(num, den)
    want = np.asarray(ct.step_response(F, T=t).outputs)
    np.testing.assert_allclose(step_response(F, t), want, rtol=1e-9, atol=1e-11)


def test_step_figure_draws_the_simulation(lesson):
    a = analysis(lesson)
    s = joint_step.simulate_analysis(a)
    fig = figures.step_response(plots.step_plot(a, s))
    sim = trace(fig, "simulated robot")
    x, y = np.asarray(sim.x), np.asarray(sim.y)
    idx = np.searchsorted(s.t, x)
    np.testing.assert_allclose(y, s.theta[idx])
    r = a.actuator.r
    np.testing.assert_allclose(s.theta, s.result.q[:, 1] / r - a.q0[1] / r)
    # the simulated final error agrees with ε_pos of the linear model (no friction in this lesson)
    assert s.metrics["final_error"] == pytest.approx(a.eps_pos, rel=0.02)
    assert_valid_and_finite(fig)
    stale = figures.step_response(plots.step_plot(a, s, stale=True))
    assert trace(stale, "simulated robot (previous values)")


def test_zeta_wn_follow_the_course_formulas(lesson):
    a = analysis(lesson, Kp=20.0, Kd=0.05, Ki=0.0)
    act, J = a.actuator, a.exp.J_eff
    k = act.Km / act.R
    wn = math.sqrt(20.0 * k / J)
    zeta = (act.B_eff + 0.05 * k) / (2 * math.sqrt(20.0 * k * J))
    assert a.zeta_wn == pytest.approx((zeta, wn), rel=1e-9)
    kd = linear.kd_for_critical_damping(act, J, 20.0).value
    b = analysis(lesson, Kp=20.0, Kd=kd, Ki=0.0)
    assert b.zeta_wn[0] == pytest.approx(1.0, abs=1e-9)
    ok = [passed for _, passed in figures.exercises(lesson, exercises.evaluate(lesson, b, None, joint_step.values_of(b)))]
    assert ok[0] is True                                       # "set K_d for ζ = 1" is met
    ok = [passed for _, passed in figures.exercises(lesson, exercises.evaluate(lesson, a, None, joint_step.values_of(a)))]
    assert ok[0] is False


def test_bode_annotates_the_margins(lesson):
    a = analysis(lesson)
    fig = figures.bode(a.bode, a.stable)
    b = linear.bode_data(a.loop)
    text = " ".join(n.text for n in fig.layout.annotations)
    assert f"phase margin {figures.fmt(b.pm)}°" in text and f"ω = {figures.fmt(b.wcp)} rad/s" in text
    assert "gain margin ∞" in text                            # a 2nd-order loop never reaches −180°
    assert fig.layout.xaxis2.type == "log" and "rad/s" in fig.layout.xaxis2.title.text
    assert_valid_and_finite(fig)
    pid = analysis(lesson, Ki=2000.0, Kd=0.0, Kp=5.0)         # a PID past its Routh bound
    assert not pid.stable
    assert "UNSTABLE" in " ".join(n.text for n in figures.bode(pid.bode, pid.stable).layout.annotations)


def test_unstable_loop_is_said_not_drawn_as_nan(lesson):
    a = analysis(lesson, Kp=5.0, Kd=0.0, Ki=2000.0)
    assert not a.stable and a.zeta_wn is not None
    s = joint_step.simulate_analysis(a)
    for fig in (figures.step_response(plots.step_plot(a, s)), figures.root_locus(plots.locus_plot(a, "Kp")), figures.bode(a.bode, a.stable)):
        assert_valid_and_finite(fig)
        assert "UNSTABLE" in " ".join(n.text for n in fig.layout.annotations)
    text = figures.readout(plots.readout(a, s))
    assert "unstable" in text and "nan" not in text.lower()


def test_every_axis_has_a_unit(lesson):
    a = analysis(lesson)
    for fig in (figures.step_response(plots.step_plot(a, joint_step.simulate_analysis(a))), figures.root_locus(plots.locus_plot(a, "Kp")), figures.bode(a.bode, a.stable)):
        titled = [fig.layout[k].title.text for k in fig.layout
                  if k.startswith(("xaxis", "yaxis")) and fig.layout[k].title.text]
        assert titled and all("[" in t and "]" in t for t in titled), titled


def test_j_eff_range_scales_with_the_gear(lesson):
    puma = load_robot("puma560")
    from app.experiments.joint_step import with_gear

    for r in (0.005, 0.02, 0.05):
        geared = with_gear(puma, 1, r)
        got = joint_step.j_eff_range(geared, 1)
        want = geared.j_eff_range(1)                            # sampled anew on the geared robot
        # the same samples, so the same mean; the extremes are refined by a local search, whose
        # end point depends a little on the scaling of the objective
        assert got.mean == pytest.approx(want.mean, rel=1e-9)
        assert got.min == pytest.approx(want.min, rel=1e-3)
        assert got.worst == pytest.approx(want.worst, rel=1e-3)


def test_readout_reports_the_analysis(lesson):
    a = analysis(lesson)
    s = joint_step.simulate_analysis(a)
    text = figures.readout(plots.readout(a, s))
    assert figures.fmt(a.zeta_wn[0]) in text and figures.fmt(a.eps_pos) in text
    assert figures.fmt(s.metrics["overshoot_pct"]) in text
    assert "—" in figures.readout(plots.readout(a, None)) or "…" in figures.readout(plots.readout(a, None))


def test_thinning_keeps_every_extreme_and_draws_only_samples():
    t = np.linspace(0.0, 1.5, 1501)
    y = np.exp(-3 * t) * np.sin(40 * t)
    y[777] = 5.0                                  # a one-sample spike (a derivative kick)
    v = -np.cos(7 * t)
    x2, y2, v2 = fcommon._thin(t, y, v, n=500)
    assert len(x2) <= 502 and np.all(np.diff(x2) > 0)
    idx = np.searchsorted(t, x2)
    np.testing.assert_array_equal(t[idx], x2)     # every point drawn is a sample
    np.testing.assert_array_equal(y[idx], y2)
    np.testing.assert_array_equal(v[idx], v2)
    assert (x2[0], x2[-1]) == (t[0], t[-1])
    assert y2.max() == y.max() == 5.0 and y2.min() == y.min() and v2.max() == v.max() and v2.min() == v.min()
    # in every run of consecutive samples, the extremes of each curve are drawn
    size = math.ceil(len(t) / (500 // 4))
    for k in range(0, len(t), size):
        for full, drawn in ((y, y2), (v, v2)):
            block = full[k:k + size]
            assert block.max() in drawn and block.min() in drawn
    ts, ys = t[:100], y[:100]
    assert all(a is b for a, b in zip(fcommon._thin(ts, ys, n=500), (ts, ys)))   # short: as it is


def test_step_figure_draws_the_simulated_overshoot_exactly(lesson):
    a = analysis(lesson, Kd=0.02)                 # underdamped: a clear overshoot
    s = joint_step.simulate_analysis(a)
    sim, volt = trace(figures.step_response(plots.step_plot(a, s)), "simulated robot"), trace(figures.step_response(plots.step_plot(a, s)), "voltage v")
    assert len(s.t) > figures.MAX_POINTS >= len(sim.x) - 2
    assert max(sim.y) == s.theta.max() and min(volt.y) == s.v.min() and max(volt.y) == s.v.max()


def test_figure_json_is_small_enough_to_resend(lesson):
    a = analysis(lesson)
    s = joint_step.simulate_analysis(a)
    sizes = [len(f.to_json()) for f in (figures.step_response(plots.step_plot(a, s)), figures.root_locus(plots.locus_plot(a, "Kp")),
                                        figures.root_locus(plots.locus_plot(a, "Kd")), figures.bode(a.bode, a.stable))]
    assert max(sizes) < 120_000, sizes


def test_inbox_keeps_only_the_newest_values():
    box = Inbox()
    for i in range(10):
        box.post_values("l", {"Kp": float(i)})
    assert box.pending() and box.dropped == 9
    assert box.take() == ("values", ("l", {"Kp": 9.0}))
    assert not box.pending()
    box.post_values("l", {"Kp": 1.0})
    box.post_lesson("other")                                    # a lesson change drops old values
    assert box.take() == ("lesson", "other") and not box.pending()
    box.close()
    assert box.take() is None


def test_fmt_never_prints_nan():
    assert figures.fmt(None) == "—" and figures.fmt(math.inf) == "not reached"
    assert figures.fmt(1.234e-5) == "1.23×10⁻⁵" and figures.fmt(-0.5, unit="rad") == "−0.5 rad"
    # thousands are written whole (3 significant digits), a million and more with a power of ten
    assert [figures.fmt(x) for x in (1000.0, 1234.5, -45678.0, 999_499.0, 2.5e6)] == [
        "1000", "1230", "−45700", "999000", "2.5×10⁶"]
    # float round-off of a zero is a zero; a small number that means something is kept
    assert figures.fmt(2.61e-15, unit="m") == "0 m" and figures.fmt(-3e-13) == "0"
    assert figures.fmt(4.2e-9, unit="m") == "4.2×10⁻⁹ m"
    assert json.dumps(figures.fmt(0.0)) == '"0"'


def _decoded(v):
    if isinstance(v, dict) and "bdata" in v:
        return np.frombuffer(base64.b64decode(v["bdata"]), dtype=v["dtype"])
    return None if v is None else np.asarray(v, dtype=float)


def test_fast_json_is_plotlys_json(lesson):
    """What the page receives (figures.to_json of a spec) is what plotly.py would send."""
    a = analysis(lesson)
    s = joint_step.simulate_analysis(a)
    for spec in (figures.step_response_spec(plots.step_plot(a, s)), figures.root_locus_spec(plots.locus_plot(a, "Kp")), figures.bode_spec(a.bode, a.stable)):
        ours, theirs = json.loads(figures.to_json(spec)), json.loads(figures.figure(spec).to_json())
        assert ours["layout"] == theirs["layout"] and len(ours["data"]) == len(theirs["data"])
        for t1, t2 in zip(ours["data"], theirs["data"]):
            assert {k for k in t1 if k not in ("x", "y", "customdata")} == \
                   {k for k in t2 if k not in ("x", "y", "customdata")}
            for key in ("x", "y", "customdata"):
                a1, a2 = _decoded(t1.get(key)), _decoded(t2.get(key))
                assert (a1 is None) == (a2 is None)
                if a1 is not None:
                    np.testing.assert_array_equal(a1, a2)


def test_an_overshoot_below_the_metrics_rounding_reads_zero():
    from app.figures.tables import pct

    assert pct(4.96e-7) == "0" and pct(-1e-4) == "0"
    assert pct(0.233) == "0.233" and pct(12.0) == "12" and pct(None) == "—"

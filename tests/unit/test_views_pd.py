"""The PD-law and accuracy views (app/ui/views/pd.py, their figures and joint_step.loops) against the course's
formulas and independent computations. Tolerances are stated where they are used."""
from __future__ import annotations

import contextlib
import dataclasses
import math
from pathlib import Path

import control as ct
import numpy as np
import plotly.graph_objects as go
import pytest

import app.ui.views  # noqa: F401
from app.analysis import linear
from app.lessons import ACTIONS, HOLDABLE, LessonError, load_lesson, load_lessons
from app.experiments import joint_step
from app.experiments.joint_step import analysis as js_analysis
from app import figures
from app.experiments.joint_step import loops, plots
from app.figures.time_response import STRUCTURE_NAME
from app.ui.views import pd as views_pd
from app.ui.views import ViewContext

REL = 1e-12          # a plotted formula value against the same formula computed here


@pytest.fixture(scope="module")
def lessons():
    return load_lessons()


def analysis(lesson, **values):
    return joint_step.analyse(joint_step.from_lesson(lesson, {**lesson.initial_values(), **values}))


def trace(spec: dict, name: str) -> dict:
    return next(t for t in spec["data"] if t.get("name") == name)


def assert_valid(spec: dict) -> None:
    fig = figures.figure(spec)
    go.Figure(fig.to_dict())                    # plotly's own validation
    figures.to_json(spec)                       # raises on NaN / ∞


# --- registry and lesson schema ------------------------------------------------------------
def test_actions_and_views_are_implemented():
    assert set(ACTIONS) == set(views_pd.ACTION_RULES)
    for name in views_pd.VIEWS:
        assert name in app.ui.views.VIEWS
    assert set(views_pd.PLOTS) <= set(app.ui.views.PLOTS)


def test_lessons_parse_hold_and_actions(lessons):
    le = lessons["pd-tacho"]
    assert le.held("root_locus_kp") == {"Kd": 0.0}
    assert le.held("root_locus_kd") == {}
    assert le.actions == ("kd_for_critical_damping",)
    assert "pd-root-locus" not in lessons          # folded into pd-tacho


def _with_front(tmp_path: Path, extra: str) -> Path:
    src = (Path(__file__).resolve().parents[2] / "lessons" / "pd-tacho.md").read_text()
    src = src.replace("hold: {root_locus_kp: {Kd: 0}}", extra)
    p = tmp_path / "pd-tacho.md"
    p.write_text(src)
    return p


@pytest.mark.parametrize("extra, field", [
    ("hold: {root_locus_kp: {Kp: 0}}", "hold.root_locus_kp.Kp"),
    ("hold: {bode: {Kd: 0}}", "hold.bode"),
    ("hold: {root_locus_kp: {Kd: -1}}", "hold.root_locus_kp.Kd"),
    ("actions: [kd_for_critical_damping, nonsense]\nhold: {}", "actions"),
])
def test_bad_hold_or_action_is_refused_with_its_field(tmp_path, extra, field):
    text = _with_front(tmp_path, extra).read_text()
    if "nonsense" in extra:
        text = text.replace("actions: [kd_for_critical_damping]\n", "", 1)
        (tmp_path / "pd-tacho.md").write_text(text)
    with pytest.raises(LessonError, match=field.replace("[", r"\[").split(".")[0]):
        load_lesson(tmp_path / "pd-tacho.md")
    assert set(HOLDABLE) == {"root_locus_kp", "root_locus_kd"}


# --- the two structures ------------------------------------------------------------------------
@pytest.mark.parametrize("values", [dict(), dict(Kp=20, Kd=0.1), dict(Kp=40, Kd=1.0, tau=0.005)])
def test_pd_is_tacho_times_one_plus_td_s(lessons, values):
    a = analysis(lessons["pd-tacho"], **values)
    pd, tacho = loops.pd_and_tacho(a)
    assert pd.structure == "pd" and tacho.structure == "tacho" and tacho.tau == 0.0
    Fpd, Ft = linear.closed_loop_reference(pd), linear.closed_loop_reference(tacho)
    if pd.tau == 0:
        # same poles, F_PD = F_TACHO (1 + T_d s), T_d = K_d/K_p (course I.2.2), rel 1e-12
        assert np.allclose(np.roots(Fpd.den[0][0]), np.roots(Ft.den[0][0]), rtol=1e-12)
        Td = pd.Kd / pd.Kp
        expected = np.polymul(np.atleast_1d(Ft.num[0][0]), [Td, 1.0])
        assert np.allclose(np.atleast_1d(Fpd.num[0][0]), expected, rtol=1e-12)
        assert math.isclose(loops.zero_of_pd(pd), -1.0 / Td, rel_tol=REL)
        assert math.isclose(loops.zero_of_pd(pd), linear.zero_of_pd(pd), rel_tol=REL)
    else:   # the filtered numerator K_p(1 + τ s) + K_d s
        z = loops.zero_of_pd(pd)
        assert abs(pd.Kp * (1 + pd.tau * z) + pd.Kd * z) < 1e-12 * pd.Kp


def test_structure_compare_predictions_match_python_control(lessons):
    """Each dashed curve = step·(step response of its Θ/Θ*) − ε_pos, against ct.step_response
    (abs 1e-6 of the step)."""
    a = analysis(lessons["pd-tacho"], Kp=40, Kd=0.84)
    spec = figures.structure_compare_spec(plots.structure_compare(a, None, None))
    assert_valid(spec)
    for loop in loops.pd_and_tacho(a):
        tr = trace(spec, f"{STRUCTURE_NAME[loop.structure]} · linear")
        t = np.asarray(tr["x"])
        idx = np.searchsorted(a.t, t)
        np.testing.assert_array_equal(a.t[idx], t)        # drawn at computed times (min/max thinned)
        _, y = ct.step_response(linear.closed_loop_reference(loop), T=a.t)
        y = np.asarray(y)[idx]
        eps = linear.eps_pos(loop, a.d0)
        assert np.max(np.abs(np.asarray(tr["y"]) - (a.exp.step * y - eps))) < 1e-6 * a.exp.step


def test_structure_compare_simulates_both_and_they_agree_with_the_model(lessons):
    """With the drive open (v_max = 1000 V) each simulated structure overshoots as its linear
    model says, within 1 percentage point (sampling, inductance); the tacho not at all."""
    le = lessons["pd-tacho"]
    a = analysis(le, Kp=40, Kd=0.84, v_max=1000)
    s = joint_step.simulate_analysis(a)
    s_other = views_pd.extra_simulation(a, controller="tacho")
    spec = figures.structure_compare_spec(plots.structure_compare(a, s, s_other))
    assert_valid(spec)
    for name in ("PD on the error · simulated", "velocity feedback · simulated"):
        assert len(trace(spec, name)["x"]) > 10
    pd, tacho = loops.pd_and_tacho(a)
    m_pd = js_analysis._predicted_metrics(pd, a.exp.step, np.linspace(0, 1, 2001))
    m_t = js_analysis._predicted_metrics(tacho, a.exp.step, np.linspace(0, 1, 2001))
    assert m_pd.overshoot_pct > 2.0 and m_t.overshoot_pct < 1e-6     # the zero's overshoot
    assert abs(s.metrics["overshoot_pct"] - m_pd.overshoot_pct) < 1.0
    assert s_other.metrics["overshoot_pct"] < 0.1
    # the derivative kick: the PD's first voltage sample is K_p A + K_d A / T (clipped at v_max)
    A, T = a.exp.step, a.exp.period
    assert math.isclose(float(np.max(s.v)), min(1000.0, pd.Kp * A + pd.Kd * A / T), rel_tol=1e-9)
    assert float(np.max(s_other.v)) <= tacho.Kp * A * (1 + 1e-9)


def test_pole_zero_marks_the_common_poles_and_the_zero(lessons):
    a = analysis(lessons["pd-tacho"], Kp=30, Kd=0.5)
    spec = figures.pole_zero_spec(*plots.pole_zero(a))
    assert_valid(spec)
    poles = linear.closed_loop_poles(a.loop)
    for name in ("poles, PD on the error", "poles, velocity feedback"):
        tr = trace(spec, name)
        marked = np.sort_complex(np.asarray(tr["x"]) + 1j * np.asarray(tr["y"]))
        assert np.allclose(marked, poles, rtol=1e-9)
    z = trace(spec, "zeros, PD on the error")
    assert math.isclose(float(z["x"][0]), -30 / 0.5, rel_tol=1e-9) and abs(float(z["y"][0])) < 1e-9
    assert not any(t.get("name") == "zeros, velocity feedback" for t in spec["data"])


# --- root locus with K_d held at 0 ------------------------------------------------------------
def _distance_to_polyline(p: complex, z: np.ndarray) -> float:
    a, b = z[:-1], z[1:]
    ab = b - a
    t = np.clip(np.real((p - a) * np.conj(ab)) / np.maximum(np.abs(ab) ** 2, 1e-300), 0, 1)
    return float(np.min(np.abs(a + t * ab - p)))


def test_kp_locus_is_drawn_at_kd_zero(lessons):
    """The notes' K_p locus: starts at 0 and −B_eff/J_eff (rel 1e-9), breaks away at
    −B_eff/(2 J_eff); the marked poles are those of (K_p as set, K_d = 0), on the locus."""
    le = lessons["pd-tacho"]
    a = analysis(le, Kp=25, Kd=0.6)
    spec = figures.root_locus_spec(plots.locus_plot(a, "Kp", le.held("root_locus_kp")))
    assert_valid(spec)
    act, J = a.actuator, a.loop.J_eff
    start = trace(spec, "K_p = 0")
    s0 = np.sort(np.asarray(start["x"]))
    assert np.allclose(s0, [-act.B_eff / J, 0.0], rtol=1e-9, atol=1e-9)
    held = dataclasses.replace(a.loop, Kd=0.0)
    mark = next(t for t in spec["data"] if str(t.get("name", "")).startswith("poles at K_p as set"))
    marked = np.sort_complex(np.asarray(mark["x"]) + 1j * np.asarray(mark["y"]))
    assert np.allclose(marked, linear.closed_loop_poles(held), rtol=1e-9)
    loci = [np.asarray(t["x"]) + 1j * np.asarray(t["y"]) for t in spec["data"] if t.get("name") == "locus"]
    scale = act.B_eff / J
    for p in marked:
        assert min(_distance_to_polyline(p, z) for z in loci) < 1e-3 * scale
    # the vertical part sits at −B_eff/(2 J_eff)
    far = np.concatenate(loci)
    far = far[np.abs(far.imag) > scale]
    assert np.allclose(far.real, -act.B_eff / (2 * J), rtol=1e-6)
    assert "K_d = 0" in spec["layout"]["title"]["text"]


def test_kd_locus_keeps_the_slider_kp(lessons):
    a = analysis(lessons["pd-tacho"], Kp=25, Kd=0.6)
    spec = figures.root_locus_spec(plots.locus_plot(a, "Kd"))
    tr = trace(spec, "current poles")
    marked = np.sort_complex(np.asarray(tr["x"]) + 1j * np.asarray(tr["y"]))
    assert np.allclose(marked, linear.closed_loop_poles(a.loop), rtol=1e-9)


# --- Routh readout -------------------------------------------------------------------------------
def test_routh_readout_shows_the_course_coefficients(lessons):
    """Reduced PD: a2 = J_eff, a1 = B_eff + K_d K_m/R, a0 = K_p K_m/R (3 significant digits shown,
    the values from linear.routh equal to the formulas rel 1e-12)."""
    a = analysis(lessons["pd-tacho"], Kp=40, Kd=0.3)
    act, loop = a.actuator, a.loop
    conds = linear.routh(loop).conditions
    k = act.Km / act.R
    expect = [loop.J_eff, act.B_eff + loop.Kd * k, loop.Kp * k]
    assert [c[0] for c in conds] == ["a2 > 0", "a1 > 0", "a0 > 0"]
    for (_, value, ok), e in zip(conds, expect):
        assert ok and math.isclose(value, e, rel_tol=1e-12)
    text = figures.routh_markdown(*plots.routh(a))
    for e in expect:
        assert figures.fmt(e) in text
    assert "**stable**" in text
    # with the filter the polynomial is cubic: the extra first-column condition appears
    a3 = analysis(lessons["pd-tacho"], Kp=40, Kd=0.3, tau=0.01)
    assert len(linear.routh(a3.loop).conditions) == 5 and "(a2·a1 − a3·a0)/a2" in figures.routh_markdown(*plots.routh(a3)).replace(" · ", "·")


# --- the tuning action ---------------------------------------------------------------------------
class _Handle:
    def __init__(self):
        self.clicks = []

    def on_click(self, fn):
        self.clicks.append(fn)

    def remove(self):
        pass


class _Gui:
    def __init__(self):
        self.buttons = []

    def add_folder(self, title):
        return contextlib.nullcontext()

    def add_button(self, label):
        h = _Handle()
        h.label = label
        self.buttons.append(h)
        return h


class _Client:
    def __init__(self):
        self.gui = _Gui()
        self.notes = []

    def add_notification(self, **kw):
        self.notes.append(kw)


def test_tune_button_sets_kd_for_zeta_one_through_the_session_path(lessons):
    le = lessons["pd-tacho"]
    sent = []
    client = _Client()
    ctx = ViewContext(client, le, contextlib.nullcontext, lambda title: contextlib.nullcontext(),
                      set_values=sent.append)
    view = views_pd.ActionsView(ctx)
    a = analysis(le, Kp=40, Kd=0.3)
    view.linear(a)
    client.gui.buttons[0].clicks[0](None)
    assert len(sent) == 1 and set(sent[0]) == {"Kd"}
    kd = sent[0]["Kd"]
    act, J = a.actuator, a.loop.J_eff
    k = act.Km / act.R
    assert math.isclose(kd, (2 * math.sqrt(40 * k * J) - act.B_eff) / k, rel_tol=REL)   # course formula
    assert math.isclose(linear.zeta_wn(dataclasses.replace(a.loop, Kd=kd))[0], 1.0, rel_tol=1e-12)
    # B_eff alone overdamps at a small K_p: the rule clamps K_d at 0 and says so
    values, msg = views_pd.ACTION_RULES["kd_for_critical_damping"][1](analysis(le, Kp=1))
    assert values == {"Kd": 0.0} and "overdamps" in msg


# --- voltage, saturation, filter -------------------------------------------------------------
def test_saturated_intervals_shade_exactly_the_clipped_samples(lessons):
    le = lessons["accuracy"]
    a = analysis(le, Kp=40, Kd=0.256, step=60, v_max=40)
    s = joint_step.simulate_analysis(a)
    spec = figures.voltage_spec(plots.frame(a), a.exp.tau, plots.run(a, s))
    assert_valid(spec)
    sat = s.result.saturated[:, a.exp.joint]
    rects = [sh for sh in spec["layout"]["shapes"] if sh["type"] == "rect"]
    shaded = sum(r["x1"] - r["x0"] for r in rects)
    assert sat.sum() > 100
    assert abs(shaded - sat.sum() * a.exp.dt) <= len(rects) * a.exp.dt + 1e-12
    lims = sorted(sh["y0"] for sh in spec["layout"]["shapes"] if sh["type"] == "line")
    assert lims == [-40.0, 40.0]
    assert np.max(np.abs(s.v)) <= 40.0 + 1e-12


def test_saturated_intervals_merge_beyond_the_limit():
    t = np.arange(1000) * 1e-3
    sat = (np.arange(1000) % 4) == 0              # 250 short runs
    runs = figures.saturated_intervals(t, sat, max_n=10)
    assert len(runs) == 10 and runs[0][0] == 0.0 and runs[-1][1] >= t[996]


def test_filter_view_compares_with_the_unfiltered_run(lessons):
    """With noise, the derivative filter lowers the rms voltage (the unfiltered run is the same
    experiment with τ = 0: same seed, same noise)."""
    a = analysis(lessons["pd-tacho"], Kp=40, Kd=0.84, v_max=1000, noise=0.002, tau=0.005)
    s = joint_step.simulate_analysis(a)
    plain = views_pd.extra_simulation(a, tau=0.0)
    spec = figures.voltage_spec(plots.frame(a), a.exp.tau, plots.run(a, s), plots.run(a, plain), "without filter (τ = 0)")
    assert_valid(spec)
    rms = lambda v: float(np.sqrt(np.mean(v ** 2)))  # noqa: E731
    assert rms(s.v) < 0.5 * rms(plain.v)
    drawn = trace(spec, "without filter (τ = 0)")     # samples of the unfiltered run, thinned
    rows = np.searchsorted(plain.t, np.asarray(drawn["x"], dtype=float))
    assert np.array_equal(np.asarray(drawn["y"], dtype=float), plain.v[rows]) and np.max(np.abs(drawn["y"])) == np.max(np.abs(plain.v))


# --- accuracy: the course formulas and the simulation -----------------------------------------
def test_error_vs_gain_curves_are_the_course_formulas(lessons):
    """Every plotted ε_pos(K_p), ε_vel(K_p) equals linear.eps_pos / eps_vel of the loop at that
    K_p and the course's formulas, rel 1e-12."""
    le = lessons["accuracy"]
    a = analysis(le, Kd=0.05, rate=15)
    d0r = joint_step.ramp_load(a, a.exp.rate)
    spec = figures.error_vs_gain_spec(plots.error_vs_gain(a, (2, 100), d0r, [], [], (None, None)))
    assert_valid(spec)
    act = a.actuator
    k = act.Km / act.R
    pos, vel = trace(spec, "ε_pos, formula"), spec["data"][1]
    for kp, e_pos, e_vel in zip(pos["x"], pos["y"], vel["y"]):
        loop = dataclasses.replace(a.loop, Kp=float(kp))
        assert math.isclose(e_pos, linear.eps_pos(loop, a.d0), rel_tol=REL)
        assert math.isclose(e_pos, act.r * a.d0 / (kp * k), rel_tol=REL)
        assert math.isclose(e_vel, linear.eps_vel(loop, d0r, 15.0), rel_tol=REL)
        assert math.isclose(e_vel, ((0.05 * k + act.B_eff) * 15.0 + act.r * d0r) / (kp * k), rel_tol=REL)
    assert math.isclose(joint_step.quantity("eps_vel", a, None), linear.eps_vel(a.loop, d0r, 15.0), rel_tol=REL)


@pytest.mark.parametrize("Kp", [5.0, 20.0, 80.0])
def test_simulated_errors_match_the_formulas(lessons, Kp):
    """The simulated pendulum's error at the end of the run against ε_pos (step) and ε_vel
    (ramp): within 0.5 % (g(q) at where the link stops vs at the target; the run's last
    transient)."""
    le = lessons["accuracy"]
    a0 = analysis(le, Kp=Kp)
    a = analysis(le, Kp=Kp, Kd=round(linear.kd_for_critical_damping(a0.actuator, a0.loop.J_eff, Kp).value, 3))
    s = joint_step.simulate_analysis(a)
    assert math.isclose(s.metrics["final_error"], a.eps_pos, rel_tol=5e-3)
    ramp = views_pd.extra_simulation(a, reference="ramp")
    e_vel = joint_step.eps_vel(a)
    assert math.isclose(ramp.metrics["final_error"], e_vel, rel_tol=5e-3)
    spec = figures.tracking_error_spec(a.exp.duration, plots.run(a, ramp), e_vel, "ramp")
    assert_valid(spec)


def test_error_vs_gain_view_collects_points_of_the_runs(lessons):
    """The view adds each run's final error at its K_p, keeps them while only K_p moves and
    drops them when another value changes."""
    le = lessons["accuracy"]
    client = _Client()

    class _PlotGui(_Gui):
        def add_plotly(self, fig, aspect, config):
            return type("H", (), {"remove": lambda self: None})()

    client.gui = _PlotGui()
    ctx = ViewContext(client, le, contextlib.nullcontext, lambda title: contextlib.nullcontext())
    view = views_pd.ErrorVsGainView(ctx)
    for kp in (5.0, 10.0, 20.0):
        a = analysis(le, Kp=kp)
        view.linear(a)
        view.simulated(a, joint_step.simulate_analysis(a))
    assert sorted(view.points_pos) == [5.0, 10.0, 20.0] and len(view.points_vel) == 3
    for kp, e in view.points_pos.items():
        loop = dataclasses.replace(a.loop, Kp=kp)
        assert math.isclose(e, linear.eps_pos(loop, a.d0), rel_tol=5e-3)
    a = analysis(le, Kp=20.0, Kd=0.1)
    view.linear(a)
    assert view.points_pos == {}


def test_tune_button_moves_the_slider_in_a_live_session():
    """Through a real server and viser's websocket: the button sets K_d for ζ = 1, the K_d
    slider shows it (to the digits its box holds) and the next computation runs with it."""
    import socket

    from app.ui.server import LabServer
    from app.headless.wsclient import LabClient

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    lab = LabServer(sim_processes=0).start("pd-tacho", port=port)
    try:
        with LabClient(lab.url) as client:
            client.wait_status(1, timeout=60)
            (session,) = lab.sessions.values()
            client.click("Set K_d for ζ = 1")
            client.wait_status(2, timeout=60)
            a = analysis(session.lesson, **session.shown_values)
            exact = linear.kd_for_critical_damping(a.actuator, a.loop.J_eff, 40.0).value
            # set to the digits the K_d box holds: the box shows the value the model runs
            spec = session.lesson.slider("Kd")
            kd = round(exact / spec.scale, session.controls.entries["Kd"].decimals) * spec.scale
            assert math.isclose(kd, exact, rel_tol=1e-4)
            assert math.isclose(session.shown_values["Kd"], kd, rel_tol=1e-12)
            slider = client.find("K_d", "Slider")
            client.wait(lambda s: math.isclose(float(slider.value), kd / spec.scale, rel_tol=1e-12), what="the K_d slider")
            assert math.isclose(a.zeta_wn[0], 1.0, rel_tol=1e-4)
    finally:
        lab.stop()

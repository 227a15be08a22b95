"""The task-track page (app/ui/views/task.py): the velocity ellipsoid at the tip, the singularity
banner, both sent in the arm's own frames, the trace of x*(t), the path-error chart; on fake
scene/GUI objects (tests/unit/test_timeline.py's), the replay posed at chosen times."""
from __future__ import annotations

import math

import numpy as np
import pytest

from app.analysis.kinematics import singular_values, velocity_ellipsoid
from app.experiments.registry import get
from app.figures.task import path_error_spec, singularity_banner
from app.lessons import load_lessons
from app.physics.robot import load_robot
from app.ui import ellipsoid as ell
from app.ui.banner import Banner
from app.ui.views.base import ViewContext
from app.ui.views.task import PathErrorView, TaskArmView, warning_spans
from test_timeline import Recorder, _Client

import contextlib

PLANAR, PUMA = load_robot("planar2r"), load_robot("puma560")


def test_ellipsoid_axes_are_the_singular_values_and_u_a_rotation():
    for robot, q in ((PLANAR, PLANAR.poses["home"]), (PUMA, PUMA.poses["qn"]), (PLANAR, np.array([0.3, -2.0]))):
        J = robot.jacobian(q)
        axes, U = velocity_ellipsoid(J)
        assert np.allclose(np.linalg.det(U), 1.0) and np.allclose(U.T @ U, np.eye(3))
        assert np.allclose(axes, np.sort(axes)[::-1])
        # J_v Jᵥᵀ = U diag(σ²) Uᵀ: the ellipsoid {J_v q̇ : |q̇| ≤ 1}
        assert np.allclose(J[:3] @ J[:3].T, U @ np.diag(axes**2) @ U.T, atol=1e-12)
    axes, U = velocity_ellipsoid(PLANAR.jacobian(PLANAR.poses["home"]))
    assert np.allclose(axes[:2], singular_values(PLANAR, PLANAR.poses["home"])) and axes[2] == 0.0
    assert abs(U[0, 2]) == pytest.approx(1.0)           # the flat axis: the plane's normal, x
    axes, _ = velocity_ellipsoid(PUMA.jacobian(PUMA.poses["qn"]))
    assert np.allclose(axes, (0.690, 0.613, 0.263), atol=1e-3)   # the notes' numbers


def test_ellipsoid_changes_scale_as_the_arm_stretches_and_sends_nothing_when_still():
    sc = Recorder()
    e = ell.Ellipsoid(sc, PLANAR)
    Q = np.array([[math.pi / 4, -math.pi / 2], [math.pi / 4, -math.pi / 2], [0.2, -0.02]])
    first = e.changes(Q, 0)
    assert {p for _, p, _ in first} == {"scale", "wxyz", "position"}
    assert e.changes(Q, 1) == []                          # the same pose: nothing sent
    scale = dict((p, v) for _, p, v in e.changes(Q, 2))["scale"]
    sigma = singular_values(PLANAR, Q[2])
    assert scale[0] == pytest.approx(ell.K_S * sigma[0]) and scale[1] == pytest.approx(max(ell.K_S * sigma[1], ell.FLAT))
    assert scale[2] == ell.FLAT                          # the planar ellipse: flat across the plane
    assert np.allclose(e.sent["position"], PLANAR.ee_position(Q[2]))


def test_banner_shows_inside_a_span_only_and_sends_only_when_it_changes():
    b = Banner(Recorder())
    spans = [(0.3, 0.5, "A"), (0.8, None, "B")]
    assert b.changes(spans, 0.1) == []                  # hidden already
    assert [(p, v) for _, p, v in b.changes(spans, 0.3)] == [("content", "A"), ("visible", True)]
    assert b.changes(spans, 0.4) == [] and b.shown == "A"
    assert [(p, v) for _, p, v in b.changes(spans, 0.5)] == [("visible", False)]
    assert [(p, v) for _, p, v in b.changes(spans, 9.0)] == [("content", "B"), ("visible", True)]


@pytest.fixture(scope="module")
def run():
    le = load_lessons()["task-elementary"]
    etype = get("task-track")
    a = etype.analyse(etype.from_lesson(le, le.initial_values()))
    return le, a, etype.simulation(a)


def _ctx(client, lesson):
    return ViewContext(client, lesson, contextlib.nullcontext, lambda title: contextlib.nullcontext())


def test_arm_view_sends_the_ellipsoid_and_banner_in_the_poses_frame(run):
    le, a, s = run
    assert len(s.metrics["warnings"]) == 1
    w = s.metrics["warnings"][0]
    client = _Client()
    view = TaskArmView(_ctx(client, le))
    view.replay.stop()
    view.simulated(a, s)
    # the trace is the simulated tip and x*(t) itself
    assert np.allclose(view.trace.ref_points, s.x_ref[view.trace.indices])
    scales, shown = [], []
    for t in np.arange(0.0, float(s.t[-1]), 0.02):
        view.replay._show(t, gap=0.0, with_label=False)
        scales.append(view.ellipsoid.sent["scale"].copy())
        shown.append(view.banner.shown)
    ts = np.arange(0.0, float(s.t[-1]), 0.02)
    inside = (ts >= w["t"]) & (ts < w["t_end"])
    assert all(x is not None for x in np.array(shown, object)[inside])
    assert all(x is None for x in np.array(shown, object)[~inside])
    text = next(x for x in shown if x)
    assert "stretched singularity" in text and f"{w['sigma_min']:.3g} m/rad" in text
    smallest = np.array(scales)[:, 1]
    assert smallest[inside].min() < 0.5 * smallest[0]      # the ellipse collapses near the stretched arm
    view.close()


def test_warning_spans_name_the_joint_speeds_asked(run):
    _, a, s = run
    (t0, t1, text), = warning_spans(a, s)
    inside = (a.design.plan.t >= t0) & (a.design.plan.t <= t1)
    asked = np.max(np.abs(a.design.plan.qd[inside]), axis=0)
    assert text == singularity_banner("stretched", s.metrics["warnings"][0]["sigma_min"], "m/rad", asked, a.limit)
    assert f"limit {a.limit[0]:.3g}" in text


def test_path_error_chart_shades_the_warning_and_the_saturation():
    err = np.zeros(5)
    qd = np.ones((5, 2))
    sat = np.zeros((5, 2), bool)
    sat[2, 0] = True
    spec = path_error_spec(np.arange(5) * 0.1, err, qd, np.array([3.4, 18.1]), sat,
                           [{"t": 0.1, "t_end": None}], 0.4)
    rects = [sh for sh in spec["layout"]["shapes"] if sh["type"] == "rect"]
    assert len(rects) == 4                               # saturation and warning on both rows
    assert {round(r["x1"], 6) for r in rects} == {0.3, 0.4}
    names = [d["name"] for d in spec["data"]]
    assert names[:3] == ["|x* − x| tip", "|q̇1|", "|q̇2|"] and "drive saturated" in names


def test_path_error_view_draws_the_run(run):
    le, a, s = run
    client = _Client()
    view = PathErrorView(_ctx(client, le))
    view.simulated(a, s)
    assert view.sends == 1 and view.time_axes == ("x", "x2")


def test_the_lessons_exercises_pass_at_their_answers():
    from exercise_probe import passes

    assert passes("task-elementary", 0, l1_error=0.015) and not passes("task-elementary", 0, l1_error=0.012)
    # joint speeds ∝ 1/T_move: ratio 0.508 at 1.5 s → 1 at 0.76 s; the drive saturates from ~0.79 s
    assert passes("task-elementary", 1, T_move=0.82)
    assert not passes("task-elementary", 1, T_move=0.76) and not passes("task-elementary", 1, T_move=0.9)

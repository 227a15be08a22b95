"""The timeline of the 3D arm (app/ui/timeline.py), its ghost and trace (app/ui/scene.py) and the
plots' time cursor (app/ui/views/base.py), on fake scene/GUI objects and a fake wall clock: no
thread, no sleeps, every time is exact arithmetic."""
from __future__ import annotations

import contextlib
import json
import math

import numpy as np
import pinocchio as pin
import pytest

from app.experiments import joint_step
from app.lessons import load_lessons
from app.physics.robot import load_robot
from app.ui import scene, timeline
from app.ui.timeline import (CURSOR_PERIOD_S, FIRST_FRAME_DELAY_S, HOLD_END_S, HOLD_START_S, REPLAY_FPS,
                             IDLE_S, SCRUB_PERIOD_S, Clock, Controls, Replay, Throttle)
from app.ui.views.base import CURSOR_NAME, PlotView, ViewContext, with_cursor
from app.ui.views.core import ArmView, BodeView, StepResponseView, arm_label, magnification


# --- fakes -------------------------------------------------------------------------------------
class Handle:
    """A scene or GUI element: remembers its constructor arguments and every assignment."""

    def __init__(self, kind: str, args: tuple, kw: dict):
        self.kind, self.args, self.kw = kind, args, kw
        self.removed = False
        self.callbacks: list = []
        for k, v in kw.items():
            setattr(self, k, v)
        if "initial_value" in kw:
            self.value = kw["initial_value"]
        self.label = args[0] if args and kind in ("add_button", "add_slider", "add_dropdown") else kw.get("label")

    def remove(self) -> None:
        self.removed = True

    def on_update(self, fn):
        self.callbacks.append(fn)
        return fn

    on_click = on_update

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class Recorder:
    """scene / gui: every add_* returns a Handle, kept in .added."""

    def __init__(self):
        self.added: list[Handle] = []

    def __getattr__(self, name):
        def add(*args, **kw):
            h = Handle(name, args, kw)
            self.added.append(h)
            return h
        return add

    def named(self, name: str) -> Handle:
        return next(h for h in self.added if h.args and h.args[0] == name and not h.removed)


class FakeTime:
    def __init__(self):
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


class Event:
    def __init__(self, client):
        self.client = client


@pytest.fixture(scope="module")
def puma():
    return load_robot("puma560")


@pytest.fixture(scope="module")
def motion(puma):
    """A made-up 1 s run at 1 ms: q moves every joint, q* = q + 0.15 rad."""
    t = np.arange(1001) * 1e-3
    base = puma.q_home()
    Q = base + np.outer(np.sin(2 * t), np.linspace(0.2, 0.7, puma.nq))
    Q_ref = Q + 0.15
    return t, Q, Q_ref


def make_replay(puma, controls=None, on_time=None):
    sc = Recorder()
    arm = scene.ArmScene(sc, puma, 1)
    ghost = scene.ArmScene(sc, puma, None, root="/armlab/ghost", ghost=True)
    clock = FakeTime()
    r = Replay(arm, contextlib.nullcontext, ghost=ghost, controls=controls, on_time=on_time, now=clock,
               start_thread=False)
    return r, sc, clock


def run_for(r: Replay, clock: FakeTime, seconds: float) -> None:
    """Advance the fake wall clock by `seconds`, ticking whenever the replay asks to be woken."""
    end = clock.t + seconds
    while True:
        wait = r.tick()
        if wait is None or clock.t + wait > end:
            clock.t = end
            r.tick()
            return
        clock.t += max(wait, 1e-9)


def _pose(h: Handle) -> np.ndarray:
    T = np.eye(4)
    w, x, y, z = np.asarray(h.wxyz, dtype=float)
    T[:3, :3] = pin.Quaternion(w, x, y, z).toRotationMatrix()
    T[:3, 3] = np.asarray(h.position, dtype=float)
    return T


def link_positions(sc: Recorder, root: str, puma) -> dict[str, np.ndarray]:
    """Each link's world position as the browser composes it: the frames sent under `root`
    nest by name (root/base_link/link1/…), each one's pose relative to the frame it is in."""
    frames = {h.args[0]: h for h in sc.added if h.kind == "add_frame" and not h.removed
              and h.args[0].startswith(root + "/")}
    out = {}
    for name in frames:
        parts = name[len(root) + 1:].split("/")
        T = np.eye(4)
        for k in range(1, len(parts) + 1):
            T = T @ _pose(frames[root + "/" + "/".join(parts[:k])])
        out[parts[-1]] = T[:3, 3]
    assert set(out) == {link for link, _ in puma.fk(puma.q_home())}
    return out


def assert_posed(sc, root, puma, q) -> None:
    want = {link: T[:3, 3] for link, T in puma.fk(q)}
    got = link_positions(sc, root, puma)
    for link in want:
        # a link's local pose is re-sent when it changed by more than scene._MOVED (position)
        # or scene._TURNED (rotation entries): along the PUMA's chain (≤ 6 links, ≤ 1 m) the
        # error in the world stays under 6·_TURNED·1 m + _MOVED
        assert np.abs(got[link] - want[link]).max() <= 6 * scene._TURNED + scene._MOVED, link


# --- the clock --------------------------------------------------------------------------------
def test_clock_at_speed_a_tenth_takes_ten_times_as_long():
    fast, slow = Clock(duration=2.0), Clock(duration=2.0)
    fast.start(10.0, 0.0)
    slow.set_speed(0.1, 10.0)
    slow.start(10.0, 0.0)
    assert fast.at(10.5) == pytest.approx(0.5) and slow.at(10.5) == pytest.approx(0.05)
    assert slow.at(15.0) == pytest.approx(fast.at(10.5))          # 10× the wall time, same run time
    assert fast.wall_to_end(10.0) == pytest.approx(2.0) and slow.wall_to_end(10.0) == pytest.approx(20.0)
    assert fast.at(13.0) == 2.0 and fast.at_end(13.0)              # clamped at the end
    # a speed change mid-way is continuous: 1 s at ×1 then 1 s at ×0.25
    c = Clock(duration=5.0)
    c.start(0.0, 0.0)
    c.set_speed(0.25, 1.0)
    assert c.at(1.0) == pytest.approx(1.0) and c.at(2.0) == pytest.approx(1.25)
    c.pause(2.0)
    assert c.at(50.0) == pytest.approx(1.25)
    with pytest.raises(ValueError):
        c.set_speed(0.0, 3.0)


def test_throttle_sends_at_most_once_per_gap_and_never_loses_the_last_value():
    now = FakeTime()
    sent = []
    th = Throttle(sent.append, now)
    assert th.offer(0.1, 0.3) and sent == [0.1]
    now.t += 0.1
    assert not th.offer(0.2, 0.3) and sent == [0.1]               # too soon: held back
    assert th.due() == pytest.approx(0.2)
    now.t += 0.2
    assert th.due() is None and sent == [0.1, 0.2]                 # its time came
    assert not th.offer(0.2, 0.0)                                  # the same value: not again
    assert th.offer(0.9, 0.0) and sent[-1] == 0.9                  # gap 0: at once


# --- the replay -------------------------------------------------------------------------------
def test_a_new_run_loops_until_the_student_is_idle_then_pauses(puma, motion):
    t, Q, Q_ref = motion
    r, sc, clock = make_replay(puma)
    r.play(t, Q, Q_ref=Q_ref)
    assert r.tick() == pytest.approx(FIRST_FRAME_DELAY_S) and r.frames == 0
    run_for(r, clock, FIRST_FRAME_DELAY_S)
    assert r.shown == (0.0, 0)
    assert_posed(sc, "/armlab/arm", puma, Q[0])
    assert_posed(sc, "/armlab/ghost", puma, Q_ref[0])
    run_for(r, clock, HOLD_START_S + 0.5)                          # half-way through the run
    pos, i = r.shown
    assert pos == pytest.approx(0.5, abs=1.0 / REPLAY_FPS)
    assert_posed(sc, "/armlab/arm", puma, Q[i])
    assert_posed(sc, "/armlab/ghost", puma, Q_ref[i])
    cycle = HOLD_START_S + t[-1] + HOLD_END_S
    f0 = r.frames
    run_for(r, clock, 10 * cycle)                                   # it loops on …
    assert r.mode == "auto"
    per_cycle = (r.frames - f0) / 10
    assert per_cycle == pytest.approx(2 + t[-1] * REPLAY_FPS, abs=3)   # start pose, 40 poses/s, end pose
    run_for(r, clock, IDLE_S / 2)
    r.active()                                                      # the student moved a slider
    run_for(r, clock, IDLE_S - cycle)                               # … for IDLE_S after their last move
    assert r.mode == "auto"
    run_for(r, clock, 2 * cycle)
    assert r.mode == "idle" and r.shown == (t[-1], len(t) - 1)      # paused at the end pose
    frames = r.frames
    assert r.tick() is None                                        # nothing left to do …
    run_for(r, clock, 30.0)
    assert r.frames == frames                                      # … and nothing sent: an idle tab is free


def test_a_pose_sends_only_the_joints_that_turned(puma):
    """The link frames nest: a one-joint motion changes one local orientation; the links beyond
    it follow in the browser (link_positions composes them as the browser does)."""
    sc = Recorder()
    arm = scene.ArmScene(sc, puma, 1)
    q = puma.q_home()
    assert arm.changes(q) == []
    q2 = q.copy()
    q2[1] += 0.2
    changes = arm.changes(q2)
    assert [(h.args[0], prop) for h, prop, _ in changes] == [(arm.path("link2"), "wxyz")]
    scene.apply(changes)
    assert_posed(sc, "/armlab/arm", puma, q2)
    assert arm.changes(q2) == []                                    # at rest: nothing more
    q3 = q2 + np.linspace(0.1, 0.6, 6)
    assert len(arm.changes(q3)) == 6                               # every joint turned: one each


def test_scrub_poses_arm_and_ghost_at_that_time_and_pauses(puma, motion):
    t, Q, Q_ref = motion
    r, sc, clock = make_replay(puma)
    r.play(t, Q, Q_ref=Q_ref)
    run_for(r, clock, FIRST_FRAME_DELAY_S + HOLD_START_S + 0.2)
    for x in (0.731, 0.25, 0.0, 1.0):
        r.scrub(x)
        run_for(r, clock, 0.001)
        i = r.index_at(x)
        assert abs(t[i] - x) <= 0.5e-3 + 1e-12 and r.shown[1] == i
        assert_posed(sc, "/armlab/arm", puma, Q[i])
        assert_posed(sc, "/armlab/ghost", puma, Q_ref[i])
        assert r.mode == "idle"
        frames = r.frames
        run_for(r, clock, 2.0)
        assert r.frames == frames, "a scrubbed replay stays where it was put"
    # the ghost follows q*, the arm q: at t = 0.731 they differ by more than a pixel
    r.scrub(0.731)
    run_for(r, clock, 0.001)
    arm, ghost = link_positions(sc, "/armlab/arm", puma), link_positions(sc, "/armlab/ghost", puma)
    assert max(np.abs(arm[k] - ghost[k]).max() for k in arm) > 10 * scene._MOVED


def test_play_resumes_from_the_scrubbed_time_at_the_chosen_speed(puma, motion):
    t, Q, Q_ref = motion
    r, sc, clock = make_replay(puma)
    r.play(t, Q, Q_ref=Q_ref)
    run_for(r, clock, 0.2)
    r.scrub(0.3)
    run_for(r, clock, 0.01)
    r.set_speed(0.1)
    r.resume()
    run_for(r, clock, 2.0)                                         # 2 s of wall time at ×0.1 …
    assert r.shown[0] == pytest.approx(0.3 + 0.2, abs=0.1 / REPLAY_FPS + 1e-9)   # … is 0.2 s of the run
    r.set_speed(1.0)
    run_for(r, clock, 0.3)
    assert r.shown[0] == pytest.approx(0.8, abs=1.0 / REPLAY_FPS + 1e-9)
    run_for(r, clock, 0.2 + HOLD_END_S / 2)                         # to the end, resting there …
    assert r.mode == "auto" and r.shown[0] == t[-1]
    run_for(r, clock, HOLD_END_S / 2 + HOLD_START_S + 0.1)          # … then it loops on from the start
    assert r.shown[0] == pytest.approx(0.1, abs=1.0 / REPLAY_FPS + 1e-9)
    r.toggle()
    assert r.mode == "idle"
    run_for(r, clock, 1.0)
    r.scrub(t[-1])
    r.resume()                                                     # at the end: from the start
    run_for(r, clock, 0.1)
    assert r.shown[0] == pytest.approx(0.1, abs=1.0 / REPLAY_FPS + 1e-9)


def test_the_cursor_is_throttled_while_playing_and_sent_at_once_on_scrub_and_pause(puma, motion):
    t, Q, Q_ref = motion
    calls = []
    r, sc, clock = make_replay(puma, on_time=lambda x, send: calls.append((clock.t, x, send)))
    r.rewind()                                                     # as the session does before drawing
    calls.clear()
    r.play(t, Q, Q_ref=Q_ref)
    run_for(r, clock, FIRST_FRAME_DELAY_S + HOLD_START_S + t[-1] + 0.01)   # one whole run
    sends = [c for c in calls if c[2]]
    gaps = np.diff([c[0] for c in sends])
    # the jump to the start pose (t = 0) is the value the figures were drawn with: not re-sent
    assert sends[0][1] > 0 and sends[-1][1] == t[-1]               # the end of the run goes at once
    assert np.all(gaps[:-1] >= CURSOR_PERIOD_S - 1e-9)              # while playing: ≤ 1 per period
    assert len(sends) <= math.ceil(t[-1] / CURSOR_PERIOD_S) + 1
    assert len(sends) >= math.floor(t[-1] / CURSOR_PERIOD_S)
    assert len(calls) == len(sends)                                 # the replay never sends only part
    # scrub: at once; a drag's values faster than SCRUB_PERIOD_S are held back, the last one sent
    calls.clear()
    clock.t += SCRUB_PERIOD_S                                      # (the end of the run was just sent)
    r.scrub(0.4)
    r.tick()
    assert calls[-1][1:] == (t[r.index_at(0.4)], True)
    clock.t += 0.02
    r.scrub(0.45)
    r.tick()
    clock.t += 0.02
    r.scrub(0.5)
    wait = r.tick()
    assert len(calls) == 1 and wait == pytest.approx(SCRUB_PERIOD_S - 0.04)
    run_for(r, clock, 0.2)
    assert [c[1] for c in calls] == [t[r.index_at(0.4)], t[r.index_at(0.5)]]
    # pause: at once, where it paused
    calls.clear()
    r.resume()
    run_for(r, clock, 0.1)
    r.pause()
    r.tick()
    assert calls[-1][1] == pytest.approx(r.shown[0], abs=1e-3) and calls[-1][2]
    # rewind (a new run about to be drawn): the figures are told 0 without a send
    calls.clear()
    r.rewind()
    assert calls == [(clock.t, 0.0, False)]


def test_controls_drive_the_replay_and_ignore_values_the_server_sets(puma, motion):
    t, Q, Q_ref = motion
    gui = Recorder()
    controls = Controls(gui, duration=1.0)
    r, sc, clock = make_replay(puma, controls=controls)
    r.play(t, Q, Q_ref=Q_ref)
    run_for(r, clock, 0.8)
    assert controls.button.label == timeline.PAUSE_LABEL
    assert controls.slider.value == pytest.approx(0.8 - FIRST_FRAME_DELAY_S - HOLD_START_S,
                                                  abs=timeline.LABEL_EVERY / REPLAY_FPS + 0.01)   # at 10 Hz
    (slider_cb,) = controls.slider.callbacks
    slider_cb(Event(client=None))                                   # the replay moving the slider
    assert r.mode == "auto"
    controls.slider.value = 0.62
    slider_cb(Event(client=object()))                               # the student
    r.tick()
    assert r.mode == "idle" and r.shown[1] == r.index_at(0.62)
    assert controls.button.label == timeline.PLAY_LABEL
    controls.speed.value = "×0.25"
    controls.speed.callbacks[0](Event(client=object()))
    assert r.clock.speed == 0.25
    controls.button.callbacks[0](Event(client=object()))           # ▶ Play
    assert r.mode == "auto" and controls.button.label == timeline.PAUSE_LABEL
    run_for(r, clock, 0.4)
    assert r.shown[0] == pytest.approx(0.72, abs=0.25 / REPLAY_FPS + 1e-9)


# --- the trace and the end effector ---------------------------------------------------------------
def test_end_effector_is_pinocchios_ee_frame(puma, motion):
    _, Q, _ = motion
    data = puma.model.createData()
    fid = puma.model.getFrameId(puma.ee_frame)
    for q in Q[::250]:
        pin.framesForwardKinematics(puma.model, data, q)
        np.testing.assert_allclose(puma.ee_position(q), data.oMf[fid].translation, atol=1e-12)


def test_trace_is_the_end_effector_path_thinned_and_replaced(puma, motion):
    _, Q, Q_ref = motion
    sc = Recorder()
    tr = scene.Trace(sc, puma)
    tr.show(Q, Q_ref)
    idx = scene.thinned(len(Q))
    assert len(idx) == scene.TRACE_POINTS and idx[0] == 0 and idx[-1] == len(Q) - 1
    np.testing.assert_array_equal(tr.indices, idx)
    want = np.array([puma.ee_position(Q[i]) for i in idx])
    np.testing.assert_allclose(tr.points, want, atol=1e-12)
    sim, ref = sc.named("/armlab/trace/sim"), sc.named("/armlab/trace/ref")
    seg = np.asarray(sim.args[1])
    assert seg.shape == (len(idx) - 1, 2, 3)
    np.testing.assert_allclose(seg[:, 0], want[:-1], atol=1e-6)     # float32 on the wire
    np.testing.assert_allclose(seg[:, 1], want[1:], atol=1e-6)
    ref_seg = np.asarray(ref.args[1])
    assert len(ref_seg) == math.ceil((len(idx) - 1) / 2)            # dashed: every other segment
    np.testing.assert_allclose(ref_seg[0, 0], puma.ee_position(Q_ref[0]), atol=1e-6)
    tr.show(Q[:500], None)                                          # a new simulation replaces both
    assert sim.removed and ref.removed
    assert len(tr.points) == scene.TRACE_POINTS and "/armlab/trace/ref" not in [
        h.args[0] for h in sc.added if not h.removed]
    short = Q[:50]
    tr.show(short, np.repeat(Q_ref[:1], 50, axis=0))                # a reference at rest: no dashes
    assert len(tr.points) == 50
    assert [h.args[0] for h in sc.added if not h.removed and h.args[0].startswith("/armlab/trace")] == ["/armlab/trace/sim"]


def test_ghost_is_one_translucent_colour_without_shadows_ring_or_label(puma):
    sc = Recorder()
    ghost = scene.ArmScene(sc, puma, 2, root="/armlab/ghost", ghost=True)
    shapes = [h for h in sc.added if h.kind in ("add_box", "add_cylinder", "add_icosphere")]
    assert len(shapes) == len(puma.visuals)
    assert {h.kw["color"] for h in shapes} == {scene.GHOST_RGB}
    assert {h.kw["opacity"] for h in shapes} == {scene.GHOST_OPACITY}
    assert all(h.kw["cast_shadow"] is False and h.kw["receive_shadow"] is False for h in shapes)
    assert ghost.label is None and not [h for h in sc.added if h.kind in ("add_label", "add_light_hemisphere")]


# --- the cursor on the plots --------------------------------------------------------------------
def cursor_shapes(spec: dict) -> list[dict]:
    return [s for s in (spec.get("layout") or {}).get("shapes", []) if s.get("name") == CURSOR_NAME]


def test_with_cursor_draws_one_line_per_time_axis_and_keeps_the_figures_shapes():
    spec = {"data": [], "layout": {"xaxis": {"anchor": "y"}, "xaxis2": {"anchor": "y2"},
                                    "shapes": [{"type": "rect", "x0": 0, "x1": 1}]}}
    out = with_cursor(spec, 0.42, ("x", "x2"))
    lines = cursor_shapes(out)
    assert [(s["xref"], s["yref"], s["x0"], s["x1"], s["y0"], s["y1"]) for s in lines] == [
        ("x", "y domain", 0.42, 0.42, 0, 1), ("x2", "y2 domain", 0.42, 0.42, 0, 1)]
    assert out["layout"]["shapes"][0] == {"type": "rect", "x0": 0, "x1": 1}
    assert spec["layout"]["shapes"] == [{"type": "rect", "x0": 0, "x1": 1}]      # the input is untouched
    assert with_cursor(spec, None, ("x", "x2")) is spec
    assert len(cursor_shapes(with_cursor(spec, 0.1, ("x", "x3")))) == 1        # an axis it lacks: none


class _Gui(Recorder):
    pass


class _Client:
    def __init__(self):
        self.gui = _Gui()
        self.scene = Recorder()
        self.client_id = 7

    def atomic(self):
        return contextlib.nullcontext()


def sent(view: PlotView) -> dict:
    return json.loads(view.handle._plotly_json_str)


def test_a_time_plot_carries_the_cursor_and_a_frequency_plot_does_not():
    le = load_lessons()["geared-joint"]
    client = _Client()
    ctx = ViewContext(client, le, contextlib.nullcontext, lambda title: contextlib.nullcontext())
    view = StepResponseView(ctx)
    a = joint_step.analyse(joint_step.from_lesson(le, le.initial_values()))
    s = joint_step.simulate_analysis(a)
    assert not view.cursor(0.3)                                    # nothing drawn yet: nothing sent
    view.simulated(a, s)
    assert [sh["x0"] for sh in cursor_shapes(sent(view))] == [0.3, 0.3]
    sends = view.sends
    assert view.cursor(0.55) and view.sends == sends + 1 and view.cursor_sends == 1
    assert sorted((sh["xref"], sh["x0"]) for sh in cursor_shapes(sent(view))) == [("x", 0.55), ("x2", 0.55)]
    assert not view.cursor(0.55) and view.sends == sends + 1       # the same time: not again
    view.cursor(0.7, send=False)
    assert view.sends == sends + 1 and view.cursor_time == 0.7
    view.simulated(a, s)                                           # the next figure carries it
    assert [sh["x0"] for sh in cursor_shapes(sent(view))] == [0.7, 0.7]
    assert view.cursor(None) and cursor_shapes(sent(view)) == []
    bode = BodeView(ctx)                                           # frequency axes: no cursor
    bode.linear(a)
    assert not bode.cursor(0.5) and cursor_shapes(sent(bode)) == []


def test_arm_label_uses_theta_only_when_the_simulation_has_it():
    class Plain:
        t = np.array([0.0, 0.25])

    class Step(Plain):
        theta = np.array([0.0, 0.125])

    class Result:
        r = np.array([0.5, 0.01])

    class Geared(Step):
        result = Result()

    assert arm_label(Plain())(1) == "t = 0.25 s"
    assert arm_label(Step())(1) == "t = 0.25 s · θ − θ*(0⁻) = 0.125 rad"
    # the link turns r θ_m: 0.01 · 0.125 rad = 0.0716°
    assert arm_label(Geared(), 1)(1) == "t = 0.25 s · θ − θ*(0⁻) = 0.125 rad motor, 0.07° link"


def test_auto_magnification_shows_a_small_motion_at_most_15_degrees_and_a_large_one_true():
    Q = np.zeros((5, 2))
    Q[:, 1] = np.radians([0, 0.5, 1.0, 0.8, 0.9])              # 1° at most
    assert magnification(Q, None) == 10                          # ×20 would show 20° > 15°
    Q[:, 1] /= 4                                                 # 0.25°: ×50 shows 12.5°, ×100 25°
    assert magnification(Q, None) == 50
    Q[:, 1] = np.radians([0, 2.0, 4.0, 3.0, 3.5])                # 4° ≥ 3°: true size
    assert magnification(Q, None) == 1
    assert magnification(np.zeros((3, 2)), None) == 1            # no motion at all
    assert magnification(Q, 100) == 100                          # the student's choice wins


def test_arm_view_with_fake_client_traces_and_ghosts_a_real_run():
    le = load_lessons()["geared-joint"]
    client = _Client()
    times = []
    ctx = ViewContext(client, le, contextlib.nullcontext, lambda title: contextlib.nullcontext(),
                      show_time=lambda t, send=True: times.append((t, send)))
    view = ArmView(ctx)
    try:
        a = joint_step.analyse(joint_step.from_lesson(le, le.initial_values()))
        s = joint_step.simulate_analysis(a)
        view.new_run()
        assert times == [(0.0, False)]
        view.simulated(a, s)
        robot = load_robot(le.robot)
        idx = scene.thinned(len(s.q))
        # the shoulder turns about a degree: auto shows it magnified — arm, ghost and path alike
        excursion = np.max(np.abs(s.q - s.q[0]))
        assert np.degrees(excursion) < 3
        k = magnification(s.q, None)
        assert k > 1 and 6 <= np.degrees(k * excursion) <= 15   # factors ≤ 2.5 apart
        shown = s.q[0] + k * (s.q - s.q[0])
        np.testing.assert_allclose(view.trace.points, [robot.ee_position(shown[i]) for i in idx], atol=1e-12)
        np.testing.assert_allclose(view.replay._track.Q, shown, atol=1e-12)
        assert view.replay._track.label(len(s.t) - 1).endswith(f"\nmotion shown ×{k} (the label's values are true)")
        assert view.controls.slider.max == pytest.approx(s.t[-1])
        assert client.gui.named("Motion").kind == "add_folder"
        # the student asks for the true size: the same run, the clock kept
        view.controls.magnify.value = "×1 (true)"
        view.controls.magnify.callbacks[0](Event(client=object()))
        np.testing.assert_allclose(view.trace.points, [robot.ee_position(s.q[i]) for i in idx], atol=1e-12)
        np.testing.assert_allclose(view.replay._track.Q, s.q, atol=0)
        assert "shown ×" not in view.replay._track.label(1)
    finally:
        view.close()

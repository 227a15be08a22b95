"""The timeline in headless Chromium: scrubbing the time slider (keyboard on the focused slider,
as a student does) poses the arm and its ghost at that time on the server, moves the step
response's time cursor to that x in the page, leaves the 3D camera alone, and then the page is
quiet. The screenshot shows the ghost, the trace and the "Motion" controls."""
from __future__ import annotations

import time

import numpy as np
import pytest

from app.headless import browser as B
from app.lessons import load_lessons
from app.ui import scene
from app.ui.timeline import PAUSE_LABEL, PLAY_LABEL, TIME_LABEL, TIME_STEP_S
from app.ui.views.base import CURSOR_NAME

from .conftest import wait_ready
from .test_lessons_e2e import QUIET_S

LESSON = "geared-joint"          # the arm and a step response with two time axes

CURSOR_JS = """(name) => {
  const gd = Array.from(document.querySelectorAll(".js-plotly-plot")).find((g) =>
    ((g._fullLayout || {}).title || {}).text && g._fullLayout.title.text.startsWith("Step response"));
  if (!gd || !gd.layout) return null;
  return (gd.layout.shapes || []).filter((s) => s.name === name).map((s) => [s.xref, s.x0, s.x1]);
}"""
CAMERA_JS = ("() => { const c = window.__viserMutable.cameraControl; const p = c.getPosition(); "
             "const t = c.getTarget(); return [p.x, p.y, p.z, t.x, t.y, t.z]; }")


def _session(lab, before):
    for _ in range(500):
        new = [s for cid, s in list(lab.sessions.items()) if cid not in before]
        if new and new[-1].views:
            return new[-1]
        time.sleep(0.02)
    raise AssertionError("no session for the page")


def _wait(pred, timeout=15.0, what=""):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        out = pred()
        if out:
            return out
        time.sleep(0.02)
    raise AssertionError(f"waited {timeout:g} s for {what}")


def _press(page, key: str, times: int = 1) -> None:
    for _ in range(times):
        page.keyboard.press(key)


def test_scrubbing_moves_arm_ghost_and_cursor(open_page, lab, screenshot_dir):
    lessons = load_lessons()
    lesson = lessons[LESSON]
    before = set(lab.sessions)
    lab.default_lesson = lesson.id
    page = open_page()
    run = wait_ready(page)
    session = _session(lab, before)
    arm_view = next(v for v in session.views if hasattr(v, "replay"))
    replay, robot = arm_view.replay, arm_view.arm.robot
    assert page.get_by_text("Motion").count() >= 1
    assert page.get_by_role("button", name=PAUSE_LABEL).count() == 1

    # the biggest step (the forearm swings ~0.4 rad in ~0.3 s), then the time slider, by keyboard
    step = B.slider(page, lesson.slider("step").label)
    step.focus()
    page.keyboard.press("End")
    run = wait_ready(page, run=run + 1)
    page.wait_for_timeout(800)
    thumb = B.slider(page, TIME_LABEL)
    cam0 = page.evaluate(CAMERA_JS)
    thumb.focus()
    seen = []
    for key, n in (("Home", 0), ("ArrowRight", 5), ("ArrowRight", 15)):
        if key == "Home":
            # the first key pauses the replay; a slider value the playing replay had in flight
            # may still land after it, so Home again once paused
            page.keyboard.press("Home")
            _wait(lambda: replay.mode == "idle", what="the replay paused by the slider")
            page.wait_for_timeout(300)
            page.keyboard.press("Home")
            continue
        _press(page, key, n)
        want = round(float(thumb.get_attribute("aria-valuenow")), 6)
        _wait(lambda: replay.mode == "idle" and replay.shown is not None
              and abs(replay.shown[0] - want) < 1e-9, what=f"the arm at t = {want}")
        pos, i = replay.shown
        t_i = float(replay._track.t[i])
        # the cursor in the page, on both time axes, at the time the arm shows
        page.wait_for_function("(a) => { const c = (" + CURSOR_JS + ")(a[0]); return c && c.length === 2 "
                               "&& c.every((s) => Math.abs(s[1] - a[1]) < 1e-9); }", arg=[CURSOR_NAME, t_i],
                               timeout=10000)
        cursor = page.evaluate(CURSOR_JS, CURSOR_NAME)
        links = {link: arm_view.arm.frame_position(link) for link, _ in robot.fk(robot.q_home())}
        ghost = {link: arm_view.ghost.frame_position(link) for link in links}
        seen.append((want, t_i, i, cursor, links, ghost))
    (v1, t1, i1, c1, arm1, ghost1), (v2, t2, i2, c2, arm2, ghost2) = seen
    assert v1 == pytest.approx(5 * TIME_STEP_S) and v2 == pytest.approx(20 * TIME_STEP_S)
    # (a) the arm moved on the server, to fk(q[i]); the ghost sits at fk(q*[i])
    assert max(np.abs(arm1[k] - arm2[k]).max() for k in arm1) > 0.05, "the arm did not move between the scrubs"
    q, q_ref = replay._track.Q, replay._track.Q_ref
    for i, arm, ghost in ((i1, arm1, ghost1), (i2, arm2, ghost2)):
        for link, T in robot.fk(q[i]):
            assert np.abs(arm[link] - T[:3, 3]).max() <= 6 * scene._TURNED + scene._MOVED, link
        for link, T in robot.fk(q_ref[i]):
            assert np.abs(ghost[link] - T[:3, 3]).max() <= 6 * scene._TURNED + scene._MOVED, link
    # (b) the cursor moved with it, on x and x2
    assert sorted(s[0] for s in c1) == ["x", "x2"]
    assert all(s[1] == s[2] == pytest.approx(t1) for s in c1) and all(s[1] == pytest.approx(t2) for s in c2)
    assert t2 - t1 == pytest.approx(0.15, abs=2e-3)
    # the arrow keys moved the time slider only, never the 3D camera (SLIDER_KEYS_GUARD)
    assert page.evaluate(CAMERA_JS) == pytest.approx(cam0, abs=1e-9), "an arrow key on the time slider moved the camera"
    assert page.get_by_role("button", name=PLAY_LABEL).count() == 1

    # paused: the page stays quiet (no pose, no chart redraw)
    calls0, frames0 = page.evaluate("() => window.__armlab.calls"), replay.frames
    time.sleep(QUIET_S)
    assert page.evaluate("() => window.__armlab.calls") == calls0, "a chart was redrawn on a paused page"
    assert replay.frames == frames0
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / f"{lesson.id}-timeline.png"))

    # what a cursor re-send costs the page: the same figure with the line moved, through Plotly.react
    ms = page.evaluate("""(name) => {
      const gd = Array.from(document.querySelectorAll(".js-plotly-plot")).find((g) =>
        g._fullLayout.title.text.startsWith("Step response"));
      const runs = [];
      let p = Promise.resolve();
      for (let k = 0; k < 8; k++) p = p.then(() => {
        const layout = JSON.parse(JSON.stringify(gd.layout));
        for (const s of layout.shapes) if (s.name === name) { s.x0 = s.x1 = 0.05 * (k + 1); }
        const t0 = performance.now();
        return Plotly.react(gd, gd.data, layout).then(() => runs.push(performance.now() - t0));
      });
      return p.then(() => runs.sort((a, b) => a - b));
    }""", CURSOR_NAME)
    print(f"\nPlotly.react of the step response with the cursor moved: median {ms[len(ms) // 2]:.1f} ms, "
          f"max {ms[-1]:.1f} ms (SwiftShader)")

    # Play resumes from the scrubbed time
    page.get_by_role("button", name=PLAY_LABEL).click()
    _wait(lambda: replay.mode == "auto" and replay.shown[0] > t2 + 0.05, what="play from the scrubbed time")
    assert session.errors == 0 and B.status_run(page) == run
    replay.pause()

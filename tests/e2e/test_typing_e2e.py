"""A typed number is the number used (issue 11): numbers typed into sliders' boxes in headless
Chromium at a human pace (100–250 ms a key), on sliders whose minimum is above 0, so that the
first key is below it — accuracy's v_max (and its integer step, typed with a point) and K_p,
actuated-joint's L, effective-inertia's r. For each number: the box shows every key as typed
(nothing is written back while typing), the session computes once, with the number typed (and
the page's chart says so where it can), and a "Value clamped" note comes only for a number
outside the range, then once."""
from __future__ import annotations

import random
import time

import pytest

from app.headless import browser as B
from app.headless.shoot import session_of
from app.lessons import load_lessons
from app.ui.entry import PAUSE_S, ZERO_S

from .conftest import wait_ready

LESSONS = load_lessons()

# Every notification the page shows, collected as it appears (they close by themselves).
NOTES_JS = """() => { if (window.__armlabNotes) return; const N = window.__armlabNotes = [];
  setInterval(() => document.querySelectorAll('.mantine-Notification-root:not([data-seen])').forEach((n) => {
    n.setAttribute('data-seen', '1'); N.push(n.innerText.replace(/\\s+/g, ' ').trim()); }), 30); }"""


def clamp_notes(page) -> list[str]:
    return [n for n in page.evaluate("() => window.__armlabNotes") if n.startswith("Value clamped")]


def record_posts(session) -> list[dict]:
    """Every set of values the session posts to its worker from now on (each is a computation)."""
    posts, post = [], session.inbox.post_values
    session.inbox.post_values = lambda lesson_id, values: (posts.append(dict(values)), post(lesson_id, values))
    return posts


def open_lesson(open_page, lab, lesson_id: str):
    lab.default_lesson = lesson_id
    before = set(lab.sessions)
    page = open_page()
    run = wait_ready(page)
    session = session_of(lab, before)
    assert session.lesson.id == lesson_id
    page.evaluate(NOTES_JS)
    B.dismiss_notifications(page)
    return page, session, run


def type_slowly(page, label: str, text: str, rng: random.Random, then: str | None = None):
    """Select the box's number and type `text`, one key every 100–250 ms; the box must show each
    key as typed until the next one (a server that clamps or rounds a partial number would have
    written into it by then). `then`: a key pressed at the end (e.g. Tab, to leave the box)."""
    box = B.slider_box(page, label)
    box.click()
    box.press("Control+a")
    t = time.monotonic()
    for i, key in enumerate(text, 1):
        page.keyboard.type(key)
        t += rng.uniform(0.10, 0.25)                      # the next key's time, whatever this one cost
        time.sleep(max(0.0, t - 0.03 - time.monotonic()))
        assert box.input_value() == text[:i], f"{label}: typed {text[:i]!r}, the box shows {box.input_value()!r}"
        time.sleep(max(0.0, t - time.monotonic()))
    if then:
        page.keyboard.press(then)
    return box


def taken(page, posts: list, run: int) -> int:
    """Wait for the computation of the typed number, then a pause more: one computation only."""
    run = wait_ready(page, run=run + 1)
    page.wait_for_timeout(1000 * (PAUSE_S + ZERO_S + 0.5))
    assert len(posts) == 1, f"{len(posts)} computations for one typed number: {posts}"
    assert B.status_run(page) == run
    return run


def points_at(page, title: str, trace: str) -> list[float]:
    plot = next(p for p in B.plots(page) if p["title"].startswith(title))
    return next(t["x"] for t in plot["traces"] if t["name"] == trace)


ANNOTATIONS_JS = """(prefix) => { const gd = Array.from(document.querySelectorAll('.js-plotly-plot'))
  .find((g) => ((g._fullLayout || {}).title || {}).text && g._fullLayout.title.text.startsWith(prefix));
  return gd ? (gd.layout.annotations || []).map((a) => a.text) : null; }"""


def annotations(page, title: str) -> list[str] | None:
    """The annotation texts of the chart titled `title…`, None while it is not drawn."""
    return page.evaluate(ANNOTATIONS_JS, title)


def test_numbers_typed_on_accuracy_are_the_numbers_used(open_page, lab, screenshot_dir):
    lesson = LESSONS["accuracy"]
    v_max, kp = lesson.slider("v_max"), lesson.slider("Kp")
    assert v_max.min > 0 and v_max.step == int(v_max.step) and kp.min < 4 < kp.max
    page, session, run = open_lesson(open_page, lab, lesson.id)
    rng = random.Random(11)
    session.slider("v_max").value = 200.0                  # as a drag: the slider's own callback runs
    run = wait_ready(page, run=run + 1)

    # v_max 40: "4" is below the minimum 20 (it was clamped to 20, and "40" became 200)
    posts = record_posts(session)
    box = type_slowly(page, v_max.label, "40", rng)
    run = taken(page, posts, run)
    assert box.input_value() == "40" and session.values["v_max"] == 40.0 == posts[0]["v_max"]
    assert clamp_notes(page) == []

    # K_p 45: its "4" is inside the range: it was computed, a stray point at K_p = 4 on the chart
    pts = points_at(page, "Steady errors against K_p", "ε_pos, simulated")
    assert pts == [kp.initial], pts
    posts = record_posts(session)
    box = type_slowly(page, kp.label, "45", rng)
    run = taken(page, posts, run)
    assert box.input_value() == "45" and session.values["Kp"] == 45.0 == posts[0]["Kp"]
    pts = points_at(page, "Steady errors against K_p", "ε_pos, simulated")
    assert 45.0 in pts and 4.0 not in pts, pts
    assert clamp_notes(page) == []

    # v_max 400.4: a point typed beside an integer step (it became 4004, clamped to 1000)
    posts = record_posts(session)
    box = type_slowly(page, v_max.label, "400.4", rng)
    run = taken(page, posts, run)
    assert box.input_value() == "400.4" and session.values["v_max"] == pytest.approx(400.4) == posts[0]["v_max"]
    assert clamp_notes(page) == []
    B.dismiss_notifications(page)
    box.scroll_into_view_if_needed()
    page.screenshot(path=str(screenshot_dir / "accuracy-typed-v_max-400.4.png"))

    # v_max 5, then Tab: below the range, taken as the box is left: clamped once, said once
    posts = record_posts(session)
    box = type_slowly(page, v_max.label, "5", rng, then="Tab")
    run = taken(page, posts, run)
    assert box.input_value() == "20" and session.values["v_max"] == 20.0 == posts[0]["v_max"]
    assert clamp_notes(page) == ["Value clamped v_max = 5 is outside 20 … 1000 V: set to 20."]
    page.screenshot(path=str(screenshot_dir / "accuracy-typed-v_max-5-clamped.png"))

    # v_max 3000, then nothing: above the range, taken after the pause: clamped once, said once
    posts = record_posts(session)
    box = type_slowly(page, v_max.label, "3000", rng)
    run = taken(page, posts, run)
    assert box.input_value() == "1000" and session.values["v_max"] == 1000.0 == posts[0]["v_max"]
    assert clamp_notes(page)[1:] == ["Value clamped v_max = 3000 is outside 20 … 1000 V: set to 1000."]


def type_on(open_page, lab, lesson_id: str, name: str, text: str, seed: int):
    """A fresh page on the lesson, `text` typed at a human pace into the box of slider `name`,
    and the pause waited for: (page, session, box, the computations posted)."""
    lesson = LESSONS[lesson_id]
    page, session, run = open_lesson(open_page, lab, lesson.id)
    posts = record_posts(session)
    box = type_slowly(page, lesson.slider(name).label, text, random.Random(seed))
    taken(page, posts, run)
    return page, session, box, posts


def test_inductance_typed_on_actuated_joint(open_page, lab):
    """L in mH, 0.01 … 50: the first key "0" is below the minimum (it was clamped to 0.01 and
    written into the box while 0.85 mH ran)."""
    page, session, box, posts = type_on(open_page, lab, "actuated-joint", "L", "0.85", seed=12)
    assert box.input_value() == "0.85"
    assert session.values["L"] == pytest.approx(0.85e-3, rel=1e-12) == posts[0]["L"]
    page.get_by_role("tab", name="Motor diagram").click()
    page.wait_for_function(f"() => ({ANNOTATIONS_JS})('The motor as a block diagram') !== null", timeout=20000)
    notes = annotations(page, "The motor as a block diagram")
    assert any("L = 0.85 mH" in n for n in notes), notes
    assert clamp_notes(page) == []


def test_gear_ratio_typed_on_effective_inertia(open_page, lab, screenshot_dir):
    """r, 0.005 … 0.1: "0" is below the minimum, and the minimum itself is typed: "0.005" is one
    key away from "0", so it is typing, not the box's own clamping as it is left."""
    page, session, box, posts = type_on(open_page, lab, "effective-inertia", "r", "0.005", seed=13)
    assert box.input_value() == "0.005"
    assert session.values["r"] == 0.005 == posts[0]["r"]
    page.get_by_role("tab", name="Gear ratio sweep").click()
    page.wait_for_function(f"() => ({ANNOTATIONS_JS})('Gear ratio against coupling') !== null", timeout=20000)
    assert points_at(page, "Gear ratio against coupling", "this r") == [0.005, 0.005]
    notes = annotations(page, "Gear ratio against coupling")
    assert any(n.startswith("r = 1/200:") for n in notes), notes
    assert clamp_notes(page) == []
    B.dismiss_notifications(page)
    box.scroll_into_view_if_needed()
    page.screenshot(path=str(screenshot_dir / "effective-inertia-typed-r.png"))

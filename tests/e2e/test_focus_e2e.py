"""The verdict in sight (issue: the exercise status sat 800–1276 px down a 713 px panel): on every
lesson, for each exercise in turn (those before it done), the block above the sliders names it
with its live state, and it is inside the viewport while the exercise's first slider is."""
from __future__ import annotations

import time

from app.headless import browser as B
from app.lessons import load_lessons

from .conftest import open_default, wait_ready

LESSONS = load_lessons()


def inside(box, view) -> bool:
    return (box is not None and box["y"] >= 0 and box["y"] + box["height"] <= view["height"]
            and box["x"] >= 0 and box["x"] + box["width"] <= view["width"])


def first_slider(lesson, ex):
    """The exercise's first slider: the first of the lesson's sliders it gives a value to, else
    the lesson's first slider."""
    given = dict(ex.given)
    return next((s for s in lesson.sliders if s.name in given), lesson.sliders[0])


def test_each_exercise_and_its_state_stay_in_view_beside_its_first_slider(open_page, lab, screenshot_dir):
    page, run, session = None, 0, None
    for lesson in LESSONS.values():
        if not lesson.exercises:
            continue
        if page is not None:
            page.close()
        page, run, session = open_default(open_page, lab, lesson.id)
        view = page.viewport_size
        n = len(lesson.exercises)
        for k, ex in enumerate(lesson.exercises):
            session.kept.done = set(range(k))            # as if the student had done those before
            sliders = {name: v for name, v in ex.given if not isinstance(v, str)}
            choices = {c.name: c for c in lesson.choices}
            for name, v in ex.given:
                if isinstance(v, str):                   # a choice, as its dropdown sets it (by label)
                    session.slider(name).value = choices[name].label_of(v)
            if sliders:
                session.set_values(lesson.id, sliders)
            else:
                session.inbox.post_values(lesson.id, session.values)
            run = wait_ready(page, run=run + 1)
            head = f"Exercise {k + 1} of {n}"
            page.wait_for_function("(t) => document.body.innerText.includes(t)", arg=head, timeout=20000)
            sl = first_slider(lesson, ex)
            thumb = B.slider(page, sl.label)
            thumb.scroll_into_view_if_needed()
            focus = page.get_by_text(head).first
            assert inside(thumb.bounding_box(), view), (lesson.id, k + 1, sl.name, thumb.bounding_box())
            assert inside(focus.bounding_box(), view), (lesson.id, k + 1, sl.name, focus.bounding_box(), view)
        if lesson.id == "pid":
            B.dismiss_notifications(page)
            page.screenshot(path=str(screenshot_dir / "pid-exercise-in-view.png"))


SCROLL_TOP_JS = """(el) => { let p = el.parentElement;
  while (p && !(p.scrollHeight > p.clientHeight && getComputedStyle(p).overflowY !== 'visible')) p = p.parentElement;
  return p ? p.scrollTop : null; }"""


def test_page_keys_move_a_focused_slider_and_do_not_scroll_the_panel(open_page, lab):
    """PageDown / PageUp on a focused thumb: ten steps of the slider (K_p, step 0.5 V/rad on
    geared-joint), as ARIA sliders do; the panel stays where it was."""
    lesson = LESSONS["geared-joint"]
    kp = lesson.slider("Kp")
    page, _, session = open_default(open_page, lab, lesson.id)
    thumb = B.slider(page, kp.label)
    thumb.scroll_into_view_if_needed()
    thumb.focus()
    top = thumb.evaluate(SCROLL_TOP_JS)
    assert top is not None                       # the controls panel scrolls: it could scroll away
    for key, want in (("PageDown", 15.0), ("PageUp", 20.0)):
        page.keyboard.press(key)
        # ten arrow keys may reach the server in one message or several, each a computation:
        # wait until the last one is the run on screen
        t_end = time.monotonic() + 20
        while (session.values["Kp"], session.shown_values.get("Kp")) != (want, want) and time.monotonic() < t_end:
            time.sleep(0.05)
        wait_ready(page)
        assert B.slider_box(page, kp.label).input_value() == f"{want:g}" and session.values["Kp"] == want, key
        assert session.shown_values["Kp"] == want, key
        assert thumb.evaluate(SCROLL_TOP_JS) == top, key

"""Progress kept, as a student meets it (pid-friction, exercise 1): the exercise done, Next and back,
a reload — the slider values and the ✓ are still there; a move that breaks the condition keeps
"done earlier" apart from the live check; "Reset this lesson" brings back the lesson's start."""
from __future__ import annotations

from app.headless import browser as B
from app.headless.shoot import session_of
from app.lessons import load_lessons

from .conftest import open_default, wait_ready

LESSON = load_lessons()["pid-friction"]
KP = LESSON.slider("Kp")
DONE = "✓ Done:"                    # a single-condition exercise met by the run on screen
KEPT = "✓ Done earlier"


def kp_box(page) -> str:
    return B.slider_box(page, KP.label).input_value()


def exercise_1(page) -> str:
    text = page.inner_text("body")
    start = text.index("Exercise 1.")
    return text[start:text.index("Exercise 2.")]


def test_progress_survives_next_back_and_reload_and_reset_forgets_it(open_page, lab, screenshot_dir):
    page, run, session = open_default(open_page, lab, LESSON.id)
    assert kp_box(page) == "20" and DONE not in exercise_1(page)
    session.slider("Kp").value = 61.5                 # the band's wider side: 0.0495 rad
    run = wait_ready(page, run=run + 1)
    page.wait_for_function("(t) => document.body.innerText.includes(t)", arg=DONE, timeout=20000)

    page.get_by_role("button", name="Next ▶").click()
    run = wait_ready(page, run=run + 1)
    assert LESSON.title not in page.inner_text("body")
    page.get_by_role("button", name="◀ Previous").click()
    run = wait_ready(page, run=run + 1)
    assert kp_box(page) == "61.5" and DONE in exercise_1(page)

    before = set(lab.sessions)
    page.reload()
    run = wait_ready(page)
    session = session_of(lab, before)
    assert page.get_by_role("combobox", name="Lesson").input_value() == LESSON.label
    assert kp_box(page) == "61.5" and DONE in exercise_1(page)

    session.slider("Kp").value = 30.0                 # the condition no longer holds: done stays done
    run = wait_ready(page, run=run + 1)
    text = exercise_1(page)
    assert KEPT in text and "○ Not yet" in text, text
    B.dismiss_notifications(page)
    page.get_by_text("Exercise 1.").scroll_into_view_if_needed()
    page.screenshot(path=str(screenshot_dir / "pid-friction-progress-kept.png"))

    page.get_by_role("button", name="Reset this lesson").click()
    run = wait_ready(page, run=run + 1)
    assert kp_box(page) == "20"
    text = exercise_1(page)
    assert KEPT not in text and DONE not in text, text

"""An exercise's answer box in the browser: the student types a number, the page checks it at
once against the run on screen (accuracy, exercise 3: the voltage K_p θ* the linear design assumes,
with v_max set so that the simulated settling condition holds)."""
from __future__ import annotations

from app.headless import browser as B
from app.lessons import load_lessons

from .conftest import open_default, wait_ready

LESSON = load_lessons()["accuracy"]


def test_typed_answer_is_checked_in_the_page(open_page, lab, screenshot_dir):
    page, run, session = open_default(open_page, lab, LESSON.id)
    for name, value in (("Kp", 40.0), ("Kd", 0.256), ("step", 60.0), ("v_max", 170.0)):
        session.slider(name).value = value              # as a drag: the slider's own callback runs
        run = wait_ready(page, run=run + 1)
    box = page.get_by_label("v at the step [V]")
    box.scroll_into_view_if_needed()
    # in the exercise, and in the block above the sliders (the exercise being worked on: this one)
    assert page.get_by_text("Type your answer in the box v at the step [V]").count() == 2
    assert page.get_by_text("Exercise 3 of 3").count() == 1
    box.fill("40")                                      # v_max: not what the design assumed
    box.press("Enter")
    page.get_by_text("Not yet right: your answer v at the step [V] = 40").first.wait_for(timeout=10_000)
    box.fill("2400")
    box.press("Enter")
    page.get_by_text("Right: your answer v at the step [V] = 2400").first.wait_for(timeout=10_000)
    assert page.get_by_text("✓ Done.").count() >= 1      # the exercise (and the block above, for this run)
    B.dismiss_notifications(page)
    page.get_by_text("Exercise 3.").scroll_into_view_if_needed()
    page.screenshot(path=str(screenshot_dir / "accuracy-answer-typed.png"))

"""The two panes on the right, as a student may upset them: dragging a pane's handle onto the
other merges their tabs into one pane (viser's "Reset Panel Layout" does not split them again);
"Restore the layout" builds the lesson's page anew, with the values kept."""
from __future__ import annotations

import time

from app.headless import browser as B
from app.lessons import load_lessons

from .conftest import open_default, wait_ready

LESSON = load_lessons()["geared-joint"]
KP = LESSON.slider("Kp")

PANES_JS = """() => [...document.querySelectorAll('[role=tablist]')]
  .filter((e) => { const r = e.getBoundingClientRect(); return r.width > 0 && r.x > window.innerWidth / 2; })
  .map((e) => [...e.querySelectorAll('[role=tab]')].map((t) => t.innerText.trim()))"""
# a pane's drag handle: the small bar at the top of each pane of the right column
HANDLES_JS = """() => [...document.querySelectorAll('div')].filter((e) => {
  const r = e.getBoundingClientRect();
  return r.x > window.innerWidth / 2 && r.width > 25 && r.width < 60 && r.height > 1 && r.height < 6; })
  .map((e) => { const r = e.getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; })"""


def test_a_merged_pane_is_split_again_by_restore_the_layout_with_the_values_kept(open_page, lab, screenshot_dir):
    page, run, session = open_default(open_page, lab, LESSON.id)
    session.slider("Kp").value = 30.0                       # as a drag does
    run = wait_ready(page, run=run + 1)
    before = page.evaluate(PANES_JS)
    assert len(before) == 2 and before[0] == ["Step response"], before
    x, y = max(page.evaluate(HANDLES_JS), key=lambda h: h[1])   # the lower pane's handle
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(1, 21):                                  # onto the upper pane, as a hand drags
        page.mouse.move(x, y - k * 10)
        time.sleep(0.03)
    page.mouse.up()
    page.wait_for_function(f"() => ({PANES_JS})().length === 1", timeout=10000)
    merged = page.evaluate(PANES_JS)
    assert sorted(merged[0]) == sorted(before[0] + before[1]), merged
    page.get_by_role("button", name="Restore the layout").click()
    run = wait_ready(page, run=run + 1)
    page.wait_for_function(f"() => ({PANES_JS})().length === 2", timeout=10000)
    assert page.evaluate(PANES_JS) == before
    assert session.values["Kp"] == 30.0
    assert B.slider_box(page, KP.label).input_value() == "30"
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / "layout-restored.png"))

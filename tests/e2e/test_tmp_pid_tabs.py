import pytest
from pathlib import Path
from app.lessons import load_lessons
from .test_lessons_e2e import open_lesson, plot_tabs
from .conftest import wait_ready
from app.ui import browser as B

@pytest.mark.parametrize("lid", ["pid", "state-space"])
def test_tabs(open_page, lid):
    out = Path("/tmp/shots"); out.mkdir(exist_ok=True)
    le = load_lessons()[lid]
    page, run = open_lesson(open_page, le)
    B.dismiss_notifications(page)
    for i, tab in enumerate(plot_tabs(page)):
        tab.click()
        page.wait_for_timeout(600)
        page.screenshot(path=str(out / f"{lid}-{i}.png"))
    if lid == "pid":
        page.get_by_role("button", name="Set K_p, K_i by the symmetric optimum").click()
        wait_ready(page, run=run + 1)
        page.wait_for_timeout(1500)
        page.screenshot(path=str(out / f"{lid}-so.png"))

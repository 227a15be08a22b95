"""A class behind a join code, in headless Chromium: the student first sees only the page that
asks for the code; a wrong code says so; the right one, typed into that page, opens the lab (the
cookie carries it to the websocket); a student who got the URL with the code goes straight in.
Screenshots of the page that asks and of the lab behind it."""
from __future__ import annotations

import pytest

from app.headless import browser as B
from app.ui.server import LabServer

CODE = "CLASS7"


@pytest.fixture(scope="module")
def gated(chromium):
    running = LabServer(sim_processes=0).start("geared-joint", host="127.0.0.1", port=B.free_port(), warm_up=False,
                                               join_code=CODE)
    yield running
    running.stop()


def test_the_code_typed_into_the_page_opens_the_lab(chromium, gated, screenshot_dir):
    page = B.new_page(chromium)
    try:
        page.goto(gated.url)
        page.get_by_text("This class needs its join code").wait_for(state="visible", timeout=10000)
        assert not gated.sessions
        page.screenshot(path=str(screenshot_dir / "join-code.png"))
        page.get_by_label("Join code").fill("WRONG1")
        page.get_by_role("button", name="Join").click()
        page.get_by_text("not this class's code").wait_for(state="visible", timeout=10000)
        page.get_by_label("Join code").fill(CODE.lower())
        page.get_by_role("button", name="Join").click()
        B.wait_ready(page)
        assert len(gated.sessions) == 1
        page.screenshot(path=str(screenshot_dir / "join-code-lab.png"))
    finally:
        page.context.close()


def test_the_url_with_the_code_goes_straight_in(chromium, gated):
    page = B.new_page(chromium)
    try:
        page.goto(gated.join_url)
        B.wait_ready(page)
        assert page.url.rstrip("/").endswith(str(gated.port))      # the code left the address bar
    finally:
        page.context.close()

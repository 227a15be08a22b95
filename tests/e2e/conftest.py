"""Fixtures for the browser tests: one lab server per test session (in this process, on a free
port, so that tests can also read the sessions on the server), one headless Chromium, and pages
that fail their test on any page error or any error a session reported.

Screenshots go to $ARMLAB_SCREENSHOTS, else tests/e2e/screenshots/ (printed at the end).
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from app.headless import browser as B

SCREENSHOTS = Path(os.environ.get("ARMLAB_SCREENSHOTS", Path(__file__).parent / "screenshots"))
_HERE = Path(__file__).parent


def pytest_configure(config):
    # as in app/ui/session.py: the last frames of a student who just left go nowhere
    config.addinivalue_line("filterwarnings", r"ignore:Queued a \w+ on a closed connection:UserWarning")


def pytest_collection_modifyitems(config, items):
    for item in items:
        if _HERE in Path(str(item.fspath)).parents:
            item.add_marker(pytest.mark.e2e)


@pytest.fixture(scope="session")
def chromium():
    if B.chromium_executable() is None:
        pytest.skip(f"no chromium at {B.CHROMIUM}: `bash scripts/test` installs Debian's chromium")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = B.launch(pw)
        yield browser
        browser.close()


@pytest.fixture(scope="session")
def lab(chromium):
    from app.ui.server import LabServer

    running = LabServer().start(host="127.0.0.1", port=B.free_port())
    yield running
    running.stop()


@pytest.fixture(scope="session")
def screenshot_dir():
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    return SCREENSHOTS


@pytest.fixture
def open_page(chromium, lab):
    """open_page() → a page of the lab in a fresh browser context (a new student). The test
    fails on page errors, console errors (the software-WebGL notice excepted) and on errors
    the sessions reported (red notifications)."""
    pages = []
    before = set(lab.sessions)

    def _open(path: str = "/"):
        page = B.new_page(chromium)
        pages.append(page)
        page.goto(lab.url + path)
        return page

    yield _open
    errors = [e for p in pages for e in p.armlab_errors.errors]
    errors += [f"session {cid}: {s.errors} error(s) reported" for cid, s in list(lab.sessions.items())
               if cid not in before and s.errors]
    for p in pages:
        p.context.close()
    if errors:
        pytest.fail("errors in the page:\n" + "\n".join(errors))


def wait_ready(page, run: int | None = None, timeout: float = B.READY_TIMEOUT_S) -> int:
    """Connected, "Status: up to date · run N" with N ≥ run, charts drawn; returns N."""
    return B.wait_ready(page, run=run, timeout=timeout)


def open_default(open_page, lab, lesson_id: str):
    """A new page on `lesson_id`, made the server's default lesson: (page, run, its session), so
    that a test can move sliders as a drag does (session.slider(name).value = v)."""
    from app.headless.shoot import session_of

    lab.default_lesson = lesson_id
    before = set(lab.sessions)
    page = open_page()
    run = wait_ready(page)
    return page, run, session_of(lab, before)


def pytest_terminal_summary(terminalreporter):
    if SCREENSHOTS.is_dir() and any(SCREENSHOTS.glob("*.png")):
        terminalreporter.write_line(f"e2e screenshots: {SCREENSHOTS}")

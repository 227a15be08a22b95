"""Fixtures for the browser tests: one `armlab serve` per test session (a subprocess on a free
port), one headless Chromium, and pages that fail their test on any page error.

Screenshots go to $ARMLAB_SCREENSHOTS or tests/e2e/screenshots/ (printed at the end).
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from app.ui import browser as B

ROOT = Path(__file__).resolve().parents[2]
SCREENSHOTS = Path(os.environ.get("ARMLAB_SCREENSHOTS", Path(__file__).parent / "screenshots"))


def pytest_collection_modifyitems(config, items):
    here = Path(__file__).parent
    for item in items:
        if here in Path(str(item.fspath)).parents:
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
def server(chromium):
    srv = B.ServeProcess(cwd=str(ROOT))
    yield srv
    srv.stop()


@pytest.fixture(scope="session")
def screenshot_dir():
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    return SCREENSHOTS


@pytest.fixture
def open_page(chromium, server):
    """open_page(path="/") → a ready-to-wait page in a fresh context (a new student). Each page
    fails the test on page errors or console errors (the software-WebGL notice excepted)."""
    pages = []

    def _open(path: str = "/"):
        page = B.new_page(chromium)
        pages.append(page)
        page.goto(server.url + path)
        return page

    yield _open
    errors = [e for p in pages for e in p.armlab_errors.errors]
    for p in pages:
        p.context.close()
    if errors:
        pytest.fail("errors in the page:\n" + "\n".join(errors) + f"\n--- server log ---\n{server.log()}")


def wait_ready(page, run: int | None = None, timeout: float = B.READY_TIMEOUT_S) -> int:
    """Connected, "Status: up to date · run N" with N ≥ run, charts drawn; returns N."""
    return B.wait_ready(page, run=run, timeout=timeout)


def pytest_terminal_summary(terminalreporter):
    if SCREENSHOTS.is_dir() and any(SCREENSHOTS.glob("*.png")):
        terminalreporter.write_line(f"e2e screenshots: {SCREENSHOTS}")

"""`armlab shoot`: screenshots of lessons as a student sees them, for slides and for checking a
lesson by eye.

Starts the lab in this process on a free port, opens each lesson in headless Chromium at
1280×800 (a fresh browser context per lesson, so nothing carries over), applies the --set values
to that page's own session (one slider at a time, each followed by its computation), waits until
the charts are drawn and the arm rests at the end of its replay, and writes <out>/<lesson-id>.png.
"""
from __future__ import annotations

import time
from pathlib import Path

from app.params import ParamError, ParamSpec, parse_assignments
from app.headless import browser as B


def _specs(lesson) -> dict[str, ParamSpec]:
    """The lesson's sliders as ranged parameters, in SI (as `armlab run --set`)."""
    from app.experiments.registry import get

    params = get(lesson.scenario.experiment).params
    return {s.name: ParamSpec(s.name, s.min, s.max, params[s.name].unit, s.symbol) for s in lesson.sliders}


def plan(lessons: dict, lesson_id: str | None, all_lessons: bool, sets: list[str]) -> list[tuple[str, dict[str, float]]]:
    """[(lesson id, {slider name: SI value})] to shoot; ParamError for an unknown lesson, slider
    name or an out-of-range value (before any browser starts)."""
    if all_lessons:
        ids = list(lessons)
    elif lesson_id is not None:
        if lesson_id not in lessons:
            raise ParamError(f"unknown lesson {lesson_id!r}; lessons: {', '.join(lessons)}")
        ids = [lesson_id]
    else:
        ids = [next(iter(lessons))]
    out = []
    for lid in ids:
        try:
            out.append((lid, parse_assignments(sets, _specs(lessons[lid]))))
        except ParamError as e:
            raise ParamError(f"lesson {lid}: {e}") from None
    return out


def session_of(lab, before: set, timeout: float = 10.0):
    """The session that connected after `before` was taken (one page is open at a time)."""
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        new = [s for cid, s in list(lab.sessions.items()) if cid not in before]
        if new:
            return new[-1]
        time.sleep(0.02)
    raise RuntimeError("the page's session did not appear on the server")


def _wait_arm_at_rest(session, timeout: float = 30.0) -> None:
    """Wait until the arm's replay holds its end pose (no pose sent for longer than the hold at
    the start), so the picture shows where the motion ends."""
    from app.ui.timeline import HOLD_START_S

    replays = [v.replay for v in session.views if hasattr(v, "replay")]
    if not replays:
        return
    quiet_for = HOLD_START_S + 0.15
    t_end = time.monotonic() + timeout
    last, since = None, time.monotonic()
    while time.monotonic() < t_end:
        frames = sum(r.frames for r in replays)
        if frames != last:
            last, since = frames, time.monotonic()
        elif frames > 0 and time.monotonic() - since >= quiet_for:
            return
        time.sleep(0.02)


def shoot(lesson_id: str | None = None, all_lessons: bool = False, out_dir: str | Path = "shots",
          sets: list[str] | None = None, viewport: dict | None = None) -> list[Path]:
    """Write one PNG per lesson; returns the paths. Raises ParamError for a bad --set or lesson."""
    from playwright.sync_api import sync_playwright

    from app.ui.server import LabServer

    server = LabServer()
    todo = plan(server.lessons, lesson_id, all_lessons, list(sets or []))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lab = server.start(lesson_id=todo[0][0], host="127.0.0.1", port=B.free_port())
    paths = []
    try:
        with sync_playwright() as pw:
            browser = B.launch(pw)
            try:
                for lid, values in todo:
                    paths.append(_shoot_one(lab, browser, lid, values, out / f"{lid}.png", viewport))
            finally:
                browser.close()
    finally:
        lab.stop()
    return paths


def _shoot_one(lab, browser, lesson_id: str, values: dict[str, float], path: Path, viewport) -> Path:
    lab.default_lesson = lesson_id                     # a new browser opens the server's default
    before = set(lab.sessions)
    page = B.new_page(browser, viewport)
    try:
        page.goto(lab.url)
        run = B.wait_ready(page)
        session = session_of(lab, before)
        if session.lesson is None or session.lesson.id != lesson_id:
            raise RuntimeError(f"the page opened lesson {getattr(session.lesson, 'id', None)!r}, not {lesson_id!r}")
        for name, value in values.items():
            spec = session.lesson.slider(name)
            handle = session.slider(name)
            shown = round(value / spec.scale, 12)
            if handle.value != shown:
                handle.value = shown                   # the slider's own callback runs, as for a drag
                run = B.wait_ready(page, run=run + 1)
        notices = B.dismiss_notifications(page)
        _wait_arm_at_rest(session)
        B.wait_ready(page, run=run)
        page.screenshot(path=str(path))
        errors = page.armlab_errors.errors + [n for n in notices if n.startswith("Error")]
        if session.errors or errors:
            raise RuntimeError(f"errors in the page of {lesson_id} ({session.errors} reported by its session): "
                               + "; ".join(errors))
    finally:
        page.context.close()
    return path

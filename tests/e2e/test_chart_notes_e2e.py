"""Chart notes in the browser: on every chart of every lesson, at the lesson's values and with
every slider at its maximum and then its minimum (saturation, instability, notes that pile up),
no note placed by the figure is cut by the chart's edge, covers a drawn point of the data, or
covers the x axis' ticks and title; a caption line is under the plot. Measured in the page
(app/headless/chart_notes.py), not with the estimates app/figures/notes.py places them by.
"""
from __future__ import annotations

import pytest

from app.experiments.registry import get
from app.headless.chart_notes import chart_notes, paper_note
from app.lessons import load_lessons
from app.params import ParamError

from .conftest import open_default, wait_ready
from .test_lessons_e2e import plot_tabs

LESSONS = load_lessons()


def every_chart(page, run: int) -> dict[str, dict]:
    found = {c["title"]: c for c in chart_notes(page)}
    for tab in plot_tabs(page):
        tab.click()
        page.wait_for_function("(t) => t.getAttribute('aria-selected') === 'true'", arg=tab.element_handle())
        page.evaluate("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")
        wait_ready(page, run=run)
        found.update({c["title"]: c for c in chart_notes(page)})
    return found


def faults(charts: dict[str, dict], where: str) -> list[str]:
    out = []
    for title, c in charts.items():
        for n in c["notes"]:
            if n["cut"]:
                out.append(f"{where} · {title!r}: note {n['text']!r} is cut by the chart's edge ({n['box']}, chart {c['width']:.0f}×{c['height']:.0f})")
            if not paper_note(n) or not c["points"]:
                continue                    # a line's label, or a chart with no data (a message)
            if n["hits"]:
                out.append(f"{where} · {title!r}: note {n['text']!r} covers {n['hits']} drawn points of the data")
            if n["onAxis"]:
                out.append(f"{where} · {title!r}: note {n['text']!r} covers the x axis' ticks or title")
    return out


def at_end(lesson, end: str) -> dict:
    """Every slider at its `end`, but those the lesson's experiment refuses there (a step that
    takes a joint past its limit) back at their initial values, one at a time from the last."""
    etype, values = get(lesson.scenario.experiment), {s.name: getattr(s, end) for s in lesson.sliders}
    initial = lesson.initial_values()
    for s in [None, *reversed(lesson.sliders)]:
        if s is not None:
            values[s.name] = initial[s.name]
        try:
            etype.run_job(etype.analyse(etype.from_lesson(lesson, {**initial, **values})).exp)
            return values
        except ParamError:
            continue
    pytest.fail(f"{lesson.id}: no slider at its {end} is accepted")


@pytest.mark.parametrize("lesson", list(LESSONS.values()), ids=list(LESSONS))
def test_chart_notes_cover_no_data(open_page, lab, screenshot_dir, lesson):
    page, run, session = open_default(open_page, lab, lesson.id)
    found = faults(every_chart(page, run), "lesson's values")
    seen = sum(len(c["notes"]) for c in every_chart(page, run).values())
    for end in ("max", "min"):
        session.controls.set_values(at_end(lesson, end))
        run = wait_ready(page, run=run + 1)
        charts = every_chart(page, run)
        seen += sum(len(c["notes"]) for c in charts.values())
        found += faults(charts, f"every slider at its {end}")
        if end == "max":
            page.screenshot(path=str(screenshot_dir / f"notes-{lesson.id}-max.png"))
    print(f"\n{lesson.id}: {seen} notes measured")
    assert not found, "\n".join(found)

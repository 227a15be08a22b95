"""The stability verdicts in headless Chromium, as a student meets them on geared-joint: K_p
dragged to its end (100 V/rad, past the simulated shoulder's limit near 90) — the readout calls
the run a limit cycle and gives no step metrics, the Routh panel gives the three models' ranges,
the K_p root locus says the sampled loop with L is unstable. Screenshots of the page and the locus."""
from __future__ import annotations

from app.headless import browser as B
from app.lessons import load_lessons

from .conftest import wait_ready
from .test_lessons_e2e import pick

LESSON = load_lessons()["geared-joint"]

NOTES_JS = """(prefix) => {
  const gd = Array.from(document.querySelectorAll(".js-plotly-plot")).find((g) =>
    ((g._fullLayout || {}).title || {}).text && g._fullLayout.title.text.startsWith(prefix));
  return gd ? (gd.layout.annotations || []).map((a) => a.text) : null;
}"""


def test_kp_past_the_limit_on_the_geared_joint(open_page, lab, screenshot_dir):
    page = open_page("/")
    run = wait_ready(page)
    if page.get_by_role("combobox", name="Lesson").input_value() != LESSON.label:
        run = pick(page, run, LESSON.label)
    body = page.inner_text("body")
    assert "Routh conditions: without and with L" in body
    assert "sampled every 1 ms (as simulated)" in body and "reduced (L = 0)" in body

    thumb = B.slider(page, LESSON.slider("Kp").label)
    thumb.focus()
    page.keyboard.press("End")
    wait_ready(page, run=run + 1)
    page.wait_for_function("() => document.body.innerText.includes('limit cycle through the voltage limit')",
                           timeout=20000)
    body = page.inner_text("body")
    assert "Simulated robot: unstable: limit cycle through the voltage limit" in body
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / "geared-joint-kp-100.png"))

    page.get_by_role("tab", name="Root locus · K_p").click()
    page.wait_for_function(f"() => ({NOTES_JS})('Root locus against K_p') !== null", timeout=20000)
    notes = page.evaluate(NOTES_JS, "Root locus against K_p")
    full = [n for n in notes if n.startswith("with L")]
    assert full and full[0].endswith("here UNSTABLE"), notes
    names = {t["name"] for p in B.plots(page) if p["title"].startswith("Root locus against K_p") for t in p["traces"]}
    assert {"with L (as simulated)", "jω crossing with L"} <= names
    page.screenshot(path=str(screenshot_dir / "geared-joint-locus-kp-100.png"))


def open_tab(open_page, lesson_id: str, tab: str, title: str):
    """The lesson picked in a new page, its tab `tab` clicked and the chart titled `title…` drawn:
    (page, the chart's annotation texts)."""
    page = open_page("/")
    run = wait_ready(page)
    label = load_lessons()[lesson_id].label
    if page.get_by_role("combobox", name="Lesson").input_value() != label:    # another test may have made it the default
        pick(page, run, label)
    page.get_by_role("tab", name=tab).click()
    page.wait_for_function(f"() => ({NOTES_JS})({title!r}) !== null", timeout=20000)
    return page, page.evaluate(NOTES_JS, title)


def test_the_ramp_under_three_laws_on_accuracy(open_page, lab, screenshot_dir):
    """accuracy's "Ramp · three laws" tab: three simulated errors, each with its formula."""
    title = "Ramp θ* = θ̇₁ t"
    page, _ = open_tab(open_page, "accuracy", "Ramp · three laws", title)
    plot = next(p for p in B.plots(page) if p["title"].startswith(title))
    names = [t["name"] for t in plot["traces"]]
    assert sum(" at the end (formula " in n for n in names) == 3, names
    page.screenshot(path=str(screenshot_dir / "accuracy-ramp-laws.png"))


def test_the_pd_in_frequency_on_pd_tacho(open_page, lab, screenshot_dir):
    """pd-tacho's "PD in frequency" tab: the loop with K_p alone and with the PD, both margins."""
    page, notes = open_tab(open_page, "pd-tacho", "PD in frequency", "PD in frequency")
    assert any(n.startswith("phase margin: K_p alone 26.3°") for n in notes), notes
    page.screenshot(path=str(screenshot_dir / "pd-tacho-pd-lead.png"))

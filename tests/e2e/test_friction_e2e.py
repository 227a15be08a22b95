"""Dry friction in headless Chromium (lesson pid-friction, the PUMA waist): at the page's start the
Dry friction chart draws the dead band of K_p and the break-away voltages with the numbers of the
formulas; with the integral on and stiction the run hunts, the chart says so with its period and
the readout gives no step metric. Screenshots of both."""
from __future__ import annotations

from app.experiments import joint_step
from app.experiments.joint_step import friction
from app.headless import browser as B
from app.lessons import load_lessons

from .conftest import open_default, wait_ready
from .test_stability_e2e import NOTES_JS

LESSON = load_lessons()["pid-friction"]
TITLE = "Dry friction"


def notes(page) -> list[str]:
    page.wait_for_function(f"() => ({NOTES_JS})({TITLE!r}) !== null", timeout=20000)
    return page.evaluate(NOTES_JS, TITLE)


def test_dead_band_then_hunting_on_the_waist(open_page, lab, screenshot_dir):
    page, run, session = open_default(open_page, lab, LESSON.id)
    a = joint_step.analyse(joint_step.from_lesson(LESSON, LESSON.initial_values()))
    lo, hi = friction.dead_band(a)
    shown = notes(page)
    minus = f"{lo:.3g}".replace("-", "−")                # the page writes a true minus sign
    assert f"dead band of K_p: ε ≤ {hi:.3g} rad" in shown and f"ε ≥ {minus} rad" in shown, shown
    assert any(n.startswith("break-away = slide (T_s = T_c)") for n in shown), shown
    page.wait_for_function("(t) => document.body.innerText.includes(t)", arg="settled", timeout=20000)
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / "pid-friction-band.png"))

    for name, value in (("Ki", 300.0), ("stiction", 2.0)):
        session.slider(name).value = value              # as a drag: the slider's own callback runs
        run = wait_ready(page, run=run + 1)
    page.wait_for_function(f"() => (({NOTES_JS})({TITLE!r}) || []).some((n) => n.startsWith('hunting (stick–slip) · period'))",
                           timeout=30000)
    shown = notes(page)
    period = next(n for n in shown if n.startswith("hunting"))
    assert period.endswith(" s") and 0.7 < float(period.split("period ")[1][:-2]) < 0.9, period
    assert any(n.startswith("break-away (static) 5.54 V") for n in shown), shown
    body = page.inner_text("body")
    assert "hunting: a stick–slip cycle (integral action against static friction)" in body
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / "pid-friction-hunting.png"))

"""Every lesson in headless Chromium: the page gets ready, the arm is in view and drawn, every
chart has data, the math is MathML (no raw LaTeX), no page errors; a slider moves the chart; two
students do not see each other's sliders; the lesson picker and "Next ▶" switch lessons;
`armlab serve --lesson` serves in a subprocess.

Lessons are discovered through the loader, so a new lessons/*.md is tested without a line here.
"""
from __future__ import annotations

import math
import re
import time

import pytest

from app.lessons import load_lessons
from app.physics.robot import load_robot
from app.headless import browser as B
from app.ui.timeline import HOLD_END_S, HOLD_START_S
from app.ui.views import PLOTS

from .conftest import wait_ready

LESSONS = load_lessons()
MESH_TYPES = re.compile(r"(Box|Cylinder|Icosphere|Mesh|Glb)\w*Message")
RAW_TEX = re.compile(r"\$|\\(?:frac|tfrac|sqrt|theta|zeta|omega|mathrm|mathbf|left|right|dot|ddot|qquad|varepsilon)\b")

# the arm must fill a real part of the 3D view, and its box must be drawn (not background)
ARM_MIN_AREA = 0.01          # projected box ≥ 1 % of the 3D view
ARM_MIN_IN_VIEW = 0.98       # ≥ 98 % of that box inside the view, at every moment of the replay
ARM_MIN_INKED = 0.12         # ≥ 12 % of the box's pixels differ from the background colour
QUIET_S = 1.5                # how long an untouched page must stay unchanged
REPLAY_WATCH_MAX_S = 6.0     # longest stretch of the arm's replay watched


def in_view(where: dict) -> float:
    """Share of the arm's projected box inside the 3D view."""
    box, vis = where["box"], where["visible"]
    area = box["width"] * box["height"] if box else 0.0
    return vis["width"] * vis["height"] / area if vis and area > 0 else 0.0


def lesson_with(name: str):
    for le in LESSONS.values():
        if any(s.name == name for s in le.sliders) and "step_response" in le.views:
            return le
    pytest.skip(f"no lesson has a {name} slider and a step response")


def open_lesson(open_page, lab, lesson):
    """A new student's page showing `lesson` (made the server's default for new browsers);
    returns (page, run)."""
    lab.default_lesson = lesson.id
    page = open_page()
    run = wait_ready(page)
    assert page.get_by_role("combobox", name="Lesson").input_value() == lesson.label
    return page, run


def pick(page, run: int, label: str) -> int:
    """Choose a lesson in the Lesson dropdown, as a student does; returns the new run."""
    page.get_by_role("combobox", name="Lesson").click()
    page.get_by_role("option", name=label, exact=True).click()
    return wait_ready(page, run=run + 1)


def plot_tabs(page) -> list:
    return [t for t in page.get_by_role("tab").all() if t.inner_text().strip() != "Lesson"]


def all_plots(page, run: int) -> dict[str, dict]:
    """Click through the tabs; every chart that is drawn, by title."""
    found = {p["title"]: p for p in B.plots(page)}
    for tab in plot_tabs(page):
        tab.click()
        page.wait_for_function("(t) => t.getAttribute('aria-selected') === 'true'", arg=tab.element_handle())
        page.evaluate("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")
        wait_ready(page, run=run)
        found.update({p["title"]: p for p in B.plots(page)})
    return found


def ys(plot: dict) -> list[list[float]]:
    return [t["y"] or [] for t in plot["traces"]]


def step_plot(page) -> dict:
    plots = [p for p in B.plots(page) if p["title"].startswith("Step response")]
    assert len(plots) == 1, f"one step-response chart expected, got {[p['title'] for p in B.plots(page)]}"
    return plots[0]


def max_change(a: dict, b: dict) -> float:
    """Largest |Δy| between two snapshots of a chart (inf if the traces' shapes differ)."""
    ya, yb = ys(a), ys(b)
    if [len(y) for y in ya] != [len(y) for y in yb]:
        return math.inf
    d = [abs(u - v) for y1, y2 in zip(ya, yb) for u, v in zip(y1, y2) if math.isfinite(u) and math.isfinite(v)]
    return max(d, default=0.0)


@pytest.mark.parametrize("lesson", list(LESSONS.values()), ids=list(LESSONS))
def test_lesson_page(open_page, lab, screenshot_dir, lesson):
    page, run = open_lesson(open_page, lab, lesson)
    notices = B.dismiss_notifications(page)
    assert not [n for n in notices if n.startswith("Error")], f"error notifications: {notices}"
    page.screenshot(path=str(screenshot_dir / f"{lesson.id}.png"))

    # --- the arm: in the scene tree, in view, and drawn
    if "arm" in lesson.views:
        tree = B.scene_node_types(page)
        meshes = [n for n, t in tree.items() if MESH_TYPES.fullmatch(t)]
        nq = load_robot(lesson.robot).nq
        assert len(meshes) >= nq, f"{len(meshes)} shapes in the scene for a {nq}-joint arm: {sorted(tree)}"
        where = B.meshes_on_screen(page, "/")
        view, box, vis = where["canvas"], where["box"], where["visible"]
        assert box is not None, f"the arm is behind the camera: {where}"
        assert in_view(where) >= ARM_MIN_IN_VIEW, f"the arm is out of the 3D view (camera?): box {box}, view {view}"
        area = box["width"] * box["height"]
        assert area >= ARM_MIN_AREA * view["width"] * view["height"], f"the arm is a speck: box {box}, view {view}"
        whole = B.screenshot_array(page, clip=view)
        bg = B.background(whole)
        x0, y0 = int(vis["x"] - view["x"]), int(vis["y"] - view["y"])
        inked = B.drawn_fraction(whole[y0:y0 + int(vis["height"]), x0:x0 + int(vis["width"])], bg)
        assert inked >= ARM_MIN_INKED, f"the arm's box is {inked:.1%} drawn (background {bg.tolist()}): box {vis}"
        B.watch_meshes(page, "/")              # the replay goes on while the math and charts are checked

    # --- the math: MathML elements with a size, no raw LaTeX anywhere on the page
    text = page.inner_text("body")
    assert not RAW_TEX.findall(text), f"raw LaTeX on the page: {sorted(set(RAW_TEX.findall(text)))}"
    expected = lesson.body.count("<math")
    sizes = page.evaluate("() => Array.from(document.querySelectorAll('math'), (m) => "
                          "{ const r = m.getBoundingClientRect(); return [r.width, r.height]; })")
    assert len(sizes) >= expected, f"{len(sizes)} <math> elements on the page, the lesson text has {expected}"
    if expected:
        assert sum(w > 0 and h > 0 for w, h in sizes) >= expected, "MathML elements are not laid out"

    # --- every chart the lesson asks for, drawn with data
    plots = all_plots(page, run)
    want = [v for v in lesson.views if v in PLOTS]
    assert len(plots) == len(want), f"charts drawn: {sorted(plots)}; the lesson asks for {want}"
    for title, plot in plots.items():
        if not plot["traces"]:                  # a diagram: drawn shapes with their labels
            assert plot["shapes"] >= 2 and plot["annotations"] >= 2, f"chart {title!r} is empty: {plot}"
            continue
        good = [t for t in plot["traces"] if t["x"] and t["y"] and len(t["x"]) == len(t["y"]) >= 2
                and sum(math.isfinite(v) for v in t["y"]) >= 0.9 * len(t["y"])]
        assert good, f"chart {title!r} has no trace with data: {[(t['name'], len(t['x'] or []), len(t['y'] or [])) for t in plot['traces']]}"

    # --- the arm stayed in view while it replayed its motion (start pose, motion, end pose)
    if "arm" in lesson.views:
        cycle = min(HOLD_START_S + lesson.scenario.duration + HOLD_END_S, REPLAY_WATCH_MAX_S)
        page.wait_for_function("(s) => (performance.now() - window.__armlabWatch.t0) / 1000 >= s", arg=cycle,
                               timeout=(cycle + 30) * 1000)
        w = B.watched_meshes(page)
        assert w["samples"] >= 5 and w["worst"] is not None, f"the arm was hardly sampled: {w}"
        assert w["share"] >= ARM_MIN_IN_VIEW, (
            f"the arm leaves the 3D view during its replay ({w['share']:.0%} of it in view at worst, "
            f"{w['samples']} samples over {w['seconds']:.1f} s): box {w['worst']['box']}, view {w['worst']['canvas']}")


def test_slider_moves_the_step_response(open_page, lab, screenshot_dir):
    lesson = lesson_with("Kp")
    spec = lesson.slider("Kp")
    page, run = open_lesson(open_page, lab, lesson)
    before = step_plot(page)
    thumb = B.slider(page, spec.label)
    v0 = float(thumb.get_attribute("aria-valuenow"))
    assert v0 == pytest.approx(spec.initial / spec.scale)
    camera = "() => { const c = window.__viserMutable.cameraControl; const p = c.getPosition(); const t = c.getTarget();"\
             " return [p.x, p.y, p.z, t.x, t.y, t.z]; }"
    cam0 = page.evaluate(camera)
    thumb.focus()
    page.keyboard.press("ArrowRight")
    run1 = wait_ready(page, run=run + 1)
    assert run1 == run + 1, "one key press, one computation"
    assert float(thumb.get_attribute("aria-valuenow")) == pytest.approx(v0 + spec.step / spec.scale, abs=1e-9)
    after = step_plot(page)
    assert max_change(before, after) > 1e-6, "the step response did not change when K_p moved"
    # the arrow key moved the slider only: viser's camera keys must not turn the 3D view as well
    page.wait_for_timeout(300)
    assert page.evaluate(camera) == pytest.approx(cam0, abs=1e-9), "an arrow key on a slider moved the 3D camera"
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / f"{lesson.id}-Kp-moved.png"))


def test_two_students_are_independent(open_page, lab):
    lesson = lesson_with("Kp")
    spec = lesson.slider("Kp")
    before = set(lab.sessions)                            # sessions of earlier tests may linger
    lab.default_lesson = lesson.id
    a, b = open_page(), open_page()                       # both load at once
    run_a, run_b = wait_ready(a), wait_ready(b)
    ours = [s for cid, s in list(lab.sessions.items()) if cid not in before]
    assert len(ours) == 2, f"{len(ours)} new sessions on the server for two pages"
    a0, b0 = step_plot(a), step_plot(b)
    assert max_change(a0, b0) == 0.0, "two fresh pages of one lesson should show the same chart"

    thumb = B.slider(a, spec.label)
    thumb.focus()
    a.keyboard.press("ArrowRight")
    assert wait_ready(a, run=run_a + 1) == run_a + 1
    assert max_change(a0, step_plot(a)) > 1e-6, "A's chart did not change"

    time.sleep(QUIET_S)                                   # give a wrongly shared update time to arrive
    assert B.status_run(b) == run_b, "B's page recomputed when A moved a slider"
    assert max_change(b0, step_plot(b)) == 0.0, "B's chart changed when A moved a slider"
    assert float(B.slider(b, spec.label).get_attribute("aria-valuenow")) == pytest.approx(spec.initial / spec.scale)
    kp = sorted(s.values.get("Kp") for s in ours)
    assert kp == pytest.approx([spec.initial, spec.initial + spec.step]), f"server-side K_p of the sessions: {kp}"


def test_lesson_picker_and_next_button(open_page, lab):
    """The dropdown opens a lesson; "Next ▶" opens the one after it in the course's order."""
    if len(LESSONS) < 2:
        pytest.skip("one lesson: nothing to pick")
    first, second, *rest = LESSONS.values()
    page, run = open_lesson(open_page, lab, first)
    picker = page.get_by_role("combobox", name="Lesson")
    run = pick(page, run, second.label)
    assert picker.input_value() == second.label
    if rest:
        page.get_by_role("button", name="Next ▶").click()
        wait_ready(page, run=run + 1)
        assert picker.input_value() == rest[0].label


def test_armlab_serve_subprocess_serves_the_asked_lesson(chromium):
    lesson = list(LESSONS.values())[-1]
    with B.ServeProcess([*B.serve_argv(), "--lesson", lesson.id]) as srv:
        page = B.new_page(chromium)
        try:
            page.goto(srv.url)
            B.wait_ready(page)
            assert page.get_by_role("combobox", name="Lesson").input_value() == lesson.label
            assert not page.armlab_errors.errors, page.armlab_errors.errors
        finally:
            page.context.close()

"""The chapter II.2.2 page and the contact preview in headless Chromium: switching the scheme in
its dropdown changes what the page runs (the readout and the comparison's bold run), and the
impedance page draws its wall in the 3D view where the simulation has it, with the contact chart.
Screenshots of each."""
from __future__ import annotations

import numpy as np

from app.headless import browser as B
from app.ui.task_scene import WALL_SIZE

from .conftest import open_default, wait_ready


def _readout(session) -> str:
    view = next(v for v in session.views if type(v).__name__ == "CartesianReadoutView")
    return view.md.content


def test_scheme_dropdown_switches_the_run(open_page, lab, screenshot_dir):
    page, run, session = open_default(open_page, lab, "task-feedback")
    assert _readout(session).startswith("Transpose Jacobian")
    choice = next(c for c in session.lesson.choices if c.name == "scheme")
    session.slider("scheme").value = choice.label_of("inverse-jacobian")     # as the dropdown sets it
    run = wait_ready(page, run=run + 1)
    text = _readout(session)
    assert text.startswith("Inverse Jacobian") and "Simulated" in text
    plot = next(p for p in B.plots(page) if p["title"].startswith("Schemes on one path"))
    bold = [t["name"] for t in plot["traces"] if "this page" in (t["name"] or "")]
    assert bold and bold[0].startswith("inverse Jacobian"), [t["name"] for t in plot["traces"]]
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / "task-feedback-inverse.png"))


def test_impedance_page_draws_the_wall_and_the_contact(open_page, lab, screenshot_dir):
    page, run, session = open_default(open_page, lab, "impedance-wall")
    tree = B.scene_node_types(page)
    assert "/armlab/wall" in tree, sorted(tree)
    view = next(v for v in session.views if hasattr(v, "wall"))
    h = view.wall.handle
    assert h.visible
    wall = _analysis_wall(session)
    # the slab's face passes through the wall's point, its z axis along the normal
    import pinocchio as pin

    R = pin.Quaternion(*h.wxyz).toRotationMatrix()   # (w, x, y, z)
    assert np.allclose(R[:, 2], wall.normal, atol=1e-9)
    assert np.allclose(np.asarray(h.position) + wall.normal * WALL_SIZE[2] / 2, wall.point, atol=1e-9)
    plot = next(p for p in B.plots(page) if p["title"].startswith("Pushing on the wall"))
    force = next(t for t in plot["traces"] if t["name"] == "contact force")
    assert max(force["y"]) > 0 and force["y"][0] == 0
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / "impedance-wall-contact.png"))


def _analysis_wall(session):
    from app.experiments.registry import get

    T = get("task-track")
    return T.analyse(T.from_lesson(session.lesson, session.values)).design.wall

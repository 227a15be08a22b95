"""The task-track lesson in headless Chromium: the arm replays the run, the velocity ellipsoid at
the tip changes its scale as the arm moves, the singularity banner appears while the replayed
time is inside the run's warning and leaves after it. Screenshots inside and outside the warning."""
from __future__ import annotations

import time

import numpy as np

from app.headless import browser as B

from .conftest import open_default
from .test_timeline_e2e import _wait

LESSON = "task-elementary"
BANNER = "Near the stretched singularity"


def test_arm_moves_ellipsoid_scales_banner_enters_and_leaves(open_page, lab, screenshot_dir):
    page, run, session = open_default(open_page, lab, LESSON)
    view = next(v for v in session.views if hasattr(v, "ellipsoid"))
    replay, arm, e = view.replay, view.arm, view.ellipsoid
    # while it plays: the tip moves and the ellipsoid's scale changes with it
    tips, scales = [], []
    end = time.monotonic() + 15.0              # a loaded machine may start the replay late
    while time.monotonic() < end:
        tips.append(arm.frame_position("link2").copy())
        scales.append(e.sent["scale"].copy())
        if len(tips) > 10 and np.ptp(np.array(tips), axis=0).max() > 0.05 \
                and np.ptp(np.array(scales)[:, 1]) > 0.01:
            break
        time.sleep(0.05)
    tips, scales = np.array(tips), np.array(scales)
    assert np.ptp(tips, axis=0).max() > 0.05, f"the arm did not move (replay {replay.mode}, {replay.frames} frames)"
    assert np.ptp(scales[:, 1], axis=0) > 0.01, "the ellipsoid kept its scale"
    (w,) = view.spans                          # (t, t_end, text) of the run's one warning
    t_in = 0.5 * (w[0] + w[1])
    # inside the warning: the banner is on the page, with the kind and σ_min
    replay.scrub(t_in)
    _wait(lambda: replay.shown is not None and abs(replay.shown[0] - t_in) < 1e-9, what="the arm at the warning")
    page.get_by_text(BANNER).first.wait_for(state="visible", timeout=10000)
    assert "σ_min" in page.get_by_text(BANNER).first.inner_text()
    flat = e.sent["scale"][1]
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / f"{LESSON}-warning.png"))
    # after it: gone, and the ellipse wider again
    replay.scrub(w[1] + 0.3)
    _wait(lambda: replay.shown is not None and abs(replay.shown[0] - (w[1] + 0.3)) < 1e-9, what="the arm after")
    page.get_by_text(BANNER).first.wait_for(state="hidden", timeout=10000)
    assert e.sent["scale"][1] > 1.5 * flat
    page.screenshot(path=str(screenshot_dir / f"{LESSON}-after.png"))


def test_workspace_ghosts_and_a_dropped_target(open_page, lab, screenshot_dir):
    """The boundary circles, the IGM's two ghost arms at B with their aspect labels, the target's
    handle; B dropped elsewhere (the handle's drag-end, as viser reports it) moves the sliders and
    the ghosts; B dropped out of reach is refused with the reason on the page."""
    page, run, session = open_default(open_page, lab, LESSON)
    view = next(v for v in session.views if getattr(v, "gizmo", None) is not None)
    tree = B.scene_node_types(page)
    for node in ("/armlab/workspace/outer", "/armlab/workspace/inner", "/armlab/igm/0", "/armlab/igm/1",
                 "/armlab/target"):
        assert node in tree, f"{node} is not in the scene: {sorted(n for n in tree if n.startswith('/armlab/'))}"
    assert sorted(view.ghosts.labels) == ["elbow down", "elbow up · the IGM's branch"]
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / f"{LESSON}-target.png"))

    g = view.gizmo
    g.handle.position = (0.0, 0.25, 1.2)
    g.drop(g.handle.position)                      # what the drag's end calls
    run = B.wait_ready(page, run=run + 1)
    assert session.controls.values["target_y"] == 0.25 and session.controls.values["target_z"] == 1.2
    assert view.ghosts.shown[0] == (0.0, 0.25, 1.2)
    label = next(s.label for s in lab.lessons[LESSON].sliders if s.name == "target_y")
    assert float(B.slider_box(page, label).input_value()) == 0.25

    g.drop((0.0, 0.9, 1.6))                        # out of reach
    page.get_by_text("out of the arm's reach").first.wait_for(state="visible", timeout=20000)
    assert "outside the outer boundary" in page.inner_text("body")
    assert session.errors == 1                     # the refusal, told to this browser only (expected here)
    session.errors = 0

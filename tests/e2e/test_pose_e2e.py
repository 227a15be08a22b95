"""The II.1 page (arm-pose, workspace-planar) in headless Chromium: the arm at its joints with the
workspace's circles, the IGM's ghost arms at B and the target's handle; the banner when the arm
is stretched (and gone when it is not); B dropped into the hole, refused by the readout with the
reason. Screenshots of the page, stretched and with B in the hole."""
from __future__ import annotations


from app.headless import browser as B

from .conftest import open_default

LESSON = "workspace-planar"
BANNER = "Near the stretched singularity"


def test_pose_page_banner_ghosts_and_the_hole(open_page, lab, screenshot_dir):
    page, run, session = open_default(open_page, lab, LESSON)
    view = next(v for v in session.views if getattr(v, "gizmo", None) is not None)
    tree = B.scene_node_types(page)
    for node in ("/armlab/workspace/outer", "/armlab/workspace/inner", "/armlab/igm/0", "/armlab/igm/1",
                 "/armlab/target", "/armlab/ellipsoid", "/armlab/arm"):
        assert node in tree, f"{node} is not in the scene"
    assert sorted(view.ghosts.labels) == ["elbow down", "elbow up · the IGM's branch"]
    assert page.get_by_text(BANNER).count() == 0 or not page.get_by_text(BANNER).first.is_visible()
    B.dismiss_notifications(page)
    page.screenshot(path=str(screenshot_dir / f"{LESSON}.png"))

    session.controls.set_values({"q2": 0.1})                       # nearly stretched: σ_min ≈ 0.02 m/rad
    run = B.wait_ready(page, run=run + 1)
    page.get_by_text(BANNER).first.wait_for(state="visible", timeout=10000)
    assert "σ_min = 0.0" in page.get_by_text(BANNER).first.inner_text()
    scale = view.ellipsoid.sent["scale"]
    assert scale[1] < 0.2 * scale[0]                               # the ellipse collapsed to a line
    page.screenshot(path=str(screenshot_dir / f"{LESSON}-stretched.png"))

    session.controls.set_values({"q2": -1.0})
    run = B.wait_ready(page, run=run + 1)
    page.get_by_text(BANNER).first.wait_for(state="hidden", timeout=10000)

    view.gizmo.drop((0.0, 0.1, 0.75))                              # what the drag's end calls
    run = B.wait_ready(page, run=run + 1)
    page.get_by_text("out of reach, inside the hole").first.wait_for(state="visible", timeout=10000)
    assert session.controls.values["target_y"] == 0.1 and session.controls.values["target_z"] == 0.75
    # 0.11 m from the shoulder: folded past joint 2's ±160° the arm would get there
    assert sorted(view.ghosts.labels) == ["elbow down · beyond a joint limit",
                                          "elbow up · the IGM's branch · beyond a joint limit"]
    page.screenshot(path=str(screenshot_dir / f"{LESSON}-hole.png"))


_SCREEN_OF_JS = r"""
(points) => {
  const m = window.__viserMutable, cam = m.camera, rect = m.canvas.getBoundingClientRect();
  cam.updateMatrixWorld();
  const V = cam.position.constructor;
  // the server's world is viser's root node (three.js is y-up: the root turns it z-up)
  const root = m.nodeRefFromName[""] || m.nodeRefFromName["/"];
  root.updateWorldMatrix(true, false);
  return points.map(([x, y, z]) => { const v = new V(x, y, z).applyMatrix4(root.matrixWorld).project(cam);
    return [rect.left + (v.x + 1) / 2 * rect.width, rect.top + (1 - v.y) / 2 * rect.height]; });
}
"""


def test_dragging_the_targets_arrow_moves_b(open_page, lab):
    """A real drag in the browser: the mouse takes the handle's z arrow (viser's transform
    controls) and pulls it up; when it lets go, B's z slider and the IGM's ghosts follow."""
    page, run, session = open_default(open_page, lab, LESSON)
    B.dismiss_notifications(page)
    view = next(v for v in session.views if getattr(v, "gizmo", None) is not None)
    b = [float(v) for v in view.gizmo.handle.position]
    z0 = session.controls.values["target_z"]
    ((ax, ay),) = page.evaluate(_SCREEN_OF_JS, [[b[0], b[1], b[2] + 0.85 * 0.18]])    # the arrow's head
    page.mouse.move(ax, ay)
    page.mouse.down()
    for k in range(1, 11):
        page.mouse.move(ax, ay - 4 * k)
        page.wait_for_timeout(30)
    page.mouse.up()
    run = B.wait_ready(page, run=run + 1)
    z1 = session.controls.values["target_z"]
    assert z1 > z0 + 0.01, f"B's z did not follow the drag: {z0} → {z1} (arrow at {ax:.0f}, {ay:.0f} px)"
    assert abs(session.controls.values["target_y"] - b[1]) < 0.01     # along z only
    assert view.ghosts.shown[0][2] == z1

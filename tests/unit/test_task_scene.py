"""The still parts of the chapter II 3D view (app/ui/task_scene.py) on a fake scene: the
workspace's boundary at the annulus' radii in the arm's plane, the IGM's solutions for B as
ghost arms whose tips are at B, and the draggable target held to the plane."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from app.analysis.kinematics import annulus, geometry_of, inverse
from app.experiments.task_track.plan import matches
from app.physics.robot import load_robot
from app.ui import task_scene as ts
from test_timeline import Recorder

PLANAR, PUMA = load_robot("planar2r"), load_robot("puma560")


def test_the_planar_boundary_is_the_annulus_in_the_arms_plane():
    geom = geometry_of(PLANAR)
    ring = annulus(geom)
    assert ring.outer == pytest.approx(0.9) and ring.inner == pytest.approx(0.1847, abs=1e-4)
    circles = dict(ts.boundary_circles(PLANAR))
    for what, radius in (("outer", ring.outer), ("inner", ring.inner)):
        P = circles[what].reshape(-1, 3)
        assert np.allclose(np.linalg.norm(P - geom.shoulder, axis=1), radius, atol=1e-12)
        assert np.allclose((P - geom.shoulder) @ geom.axis, 0.0, atol=1e-12)      # in the plane
    sc = Recorder()
    b = ts.WorkspaceBoundary(sc, PLANAR)
    assert [h.kind for h in sc.added] == ["add_line_segments"] * 2
    b.remove()
    assert all(h.removed for h in sc.added)


def test_the_puma_reach_is_drawn_about_the_shoulder():
    (_, horizontal), (_, vertical) = ts.boundary_circles(PUMA)
    r = np.linalg.norm(horizontal.reshape(-1, 3) - geometry_of(PUMA).shoulder, axis=1)
    assert np.ptp(r) < 1e-12 and 0.8 < r[0] < 1.0        # the PUMA's reach, ~0.86 m from the shoulder
    assert np.ptp(vertical.reshape(-1, 3)[:, 1]) < 1e-12   # the vertical circle: a plane y = const


def test_igm_ghosts_put_each_solutions_tip_at_B_and_label_the_branch():
    sc = Recorder()
    g = ts.IgmGhosts(sc, PLANAR)
    B = np.array([0.0, 0.15, 1.448])
    g.show(B, "elbow up", matches=matches)
    poses = ts.igm_poses(PLANAR, B)
    assert sorted(a for a, _, _ in poses) == ["elbow down", "elbow up"]
    for _, q, usable in poses:
        assert usable and np.allclose(PLANAR.ee_position(q), B, atol=1e-9)
    assert sorted(g.labels) == ["elbow down", "elbow up · the IGM's branch"]
    n = len(sc.added)
    g.show(B, "elbow up", matches=matches)                 # the same B: nothing re-made
    assert len(sc.added) == n
    g.show(B, "elbow down", matches=matches)
    assert sorted(g.labels) == ["elbow down · the IGM's branch", "elbow up"]
    assert len(inverse(geometry_of(PLANAR), B).solutions) == 2


def test_the_target_is_held_to_the_plane_and_reports_where_it_was_dropped():
    sc, moved = Recorder(), []
    B = np.array([0.0, 0.15, 1.448])
    t = ts.TargetGizmo(sc, PLANAR, B, moved.append)
    h = sc.added[0]
    assert h.kind == "add_transform_controls" and h.kw["active_axes"] == (False, True, True)
    assert h.kw["disable_rotations"] is True
    (moves,) = h.callbacks                                 # on_update: the drag's phases
    moves(SimpleNamespace(phase="start"))
    t.place(np.array([0.0, 0.3, 1.2]))                     # a slider moved during the drag: the handle stays
    assert np.allclose(h.position, B)
    h.position = (0.02, 0.4, 1.3)                          # the browser dragged it (a little off the plane)
    moves(SimpleNamespace(phase="update"))
    assert moved == []                                     # nothing taken while it moves
    moves(SimpleNamespace(phase="end"))
    assert np.allclose(moved[-1], [geometry_of(PLANAR).base[0], 0.4, 1.3])
    t.place(np.array([0.0, 0.35, 1.25]))
    assert np.allclose(h.position, [0.0, 0.35, 1.25])

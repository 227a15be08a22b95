"""What the 3D view of a chapter II page adds to the arm: the reachable workspace's boundary, the
inverse geometric model's solutions for the target B as ghost arms (one per aspect, labelled),
and B itself as a draggable target (viser's transform controls, held to the arm's plane for the
planar arm) that moves the lesson's target sliders.
"""
from __future__ import annotations

import functools
import threading
from typing import Callable

import numpy as np

from app.analysis.kinematics import Planar2RGeometry, annulus, geometry_of, inverse, sample_workspace
from app.ui import scene

BOUNDARY_RGB = (120, 130, 150)     # the workspace's boundary: thin grey circles
BOUNDARY_PX = 1.5
CIRCLE_POINTS = 120
TARGET_RGB = (214, 51, 108)        # B: the target's marker
TARGET_SLIDERS = ("target_x", "target_y", "target_z")   # a lesson's sliders that the draggable B moves


def target_values(point, names) -> dict[str, float]:
    """The sliders among `names` that a dropped B at `point` (world, m) sets."""
    return {name: float(point["xyz".index(name[-1])]) for name in names if name in TARGET_SLIDERS}


def circle(centre, e1, e2, radius: float, n: int = CIRCLE_POINTS) -> np.ndarray:
    """(n, 2, 3) segments of the circle of `radius` about `centre` in the plane of unit e1, e2."""
    a = np.linspace(0.0, 2 * np.pi, n + 1)
    P = np.asarray(centre, float) + radius * (np.outer(np.cos(a), e1) + np.outer(np.sin(a), e2))
    return np.stack([P[:-1], P[1:]], axis=1)


@functools.lru_cache(maxsize=8)
def _reach(robot) -> tuple[float, float]:
    w = sample_workspace(robot)
    return w.r_min, w.r_max


def boundary_circles(robot) -> list[tuple[str, np.ndarray]]:
    """(what, segments) of the workspace's boundary: the planar arm's annulus (its radii under
    joint 2's limits) in its plane about the shoulder; for the PUMA, the sampled reach r_max about
    the shoulder, drawn in the horizontal plane and in the vertical plane of the arm's x axis."""
    geom = geometry_of(robot)
    if isinstance(geom, Planar2RGeometry):
        ring = annulus(geom)
        out = [("outer", circle(geom.shoulder, geom.e1, geom.e2, ring.outer))]
        if ring.inner > 1e-6:
            out.append(("inner", circle(geom.shoulder, geom.e1, geom.e2, ring.inner)))
        return out
    _, r_max = _reach(robot)
    c = geom.shoulder
    return [("reach, horizontal", circle(c, (1.0, 0, 0), (0, 1.0, 0), r_max)),
            ("reach, vertical", circle(c, (1.0, 0, 0), (0, 0, 1.0), r_max))]


class WorkspaceBoundary:
    def __init__(self, sc, robot, root: str = "/armlab/workspace"):
        self._handles = [sc.add_line_segments(f"{root}/{what.replace(', ', '-')}", seg.astype(np.float32),
                                              BOUNDARY_RGB, thickness=BOUNDARY_PX, thickness_units="screen")
                         for what, seg in boundary_circles(robot)]

    def remove(self) -> None:
        scene.remove_all(self._handles)


def igm_poses(robot, B, rotation=None) -> list[tuple[str, np.ndarray, bool]]:
    """(aspect, q, within the joint limits) of every IGM solution for the tip at B."""
    res = inverse(geometry_of(robot), B, rotation)
    return [(s.aspect, np.asarray(s.q, float), bool(s.usable)) for s in res.solutions]


class IgmGhosts:
    """The arm at each IGM solution for B within the joint limits (at every solution, each said to
    be beyond a limit, when none is within), translucent, labelled at its elbow with its aspect
    (the one the controller's IGM runs on marked; a wrist flip and its twin share the elbow and
    the label). Re-made only when B or the aspect changed."""

    def __init__(self, sc, robot, root: str = "/armlab/igm"):
        self._scene, self.robot, self.root = sc, robot, root
        self._arms: list[scene.ArmScene] = []
        self._labels: list = []
        self.shown: tuple | None = None          # (B, aspect) shown
        self.labels: list[str] = []

    def show(self, B, aspect: str, rotation=None, matches: Callable[[str, str], bool] = str.__eq__) -> None:
        key = (tuple(np.round(np.asarray(B, float), 9)), aspect)
        if key == self.shown:
            return
        self.clear()
        self.shown = key
        at: dict[tuple, list[str]] = {}              # solutions that differ only at the wrist share a label
        poses = igm_poses(self.robot, B, rotation)
        if any(usable for _, _, usable in poses):    # those within the limits; else all, labelled so
            poses = [p for p in poses if p[2]]
        for k, (name, q, usable) in enumerate(poses):
            arm = scene.ArmScene(self._scene, self.robot, None, root=f"{self.root}/{k}", ghost=True)
            scene.apply(arm.changes(q))
            self._arms.append(arm)
            text = name + (" · the IGM's branch" if matches(name, aspect) else "") + \
                ("" if usable else " · beyond a joint limit")
            links = self.robot.fk(q)                  # at the elbow: link 2's origin (planar), link 3's (PUMA)
            where = links[min(3, len(links) - 1)][1][:3, 3]
            self.labels.append(text)
            at.setdefault(tuple(np.round(where, 4)), []).append(text)
        for k, (where, texts) in enumerate(at.items()):
            self._labels.append(self._scene.add_label(f"{self.root}/label-{k}", "\n".join(texts), position=where,
                                                      font_screen_scale=0.9, anchor="bottom-center"))

    def clear(self) -> None:
        scene.remove_all(self._labels)
        scene.remove_all(self._arms)
        self.labels = []
        self.shown = None

    remove = clear


class TargetGizmo:
    """B as a handle the student drags: viser's transform controls without rotations, their free
    axes those of the arm's plane for the planar arm (world y, z for planar2r). When a drag ends
    (viser's on_update with event.phase "end"),
    `on_moved(B)` gets the new point (world, m); `place(B)` moves the handle when B changed
    otherwise (a slider), unless a drag is under way."""

    def __init__(self, sc, robot, B, on_moved: Callable[[np.ndarray], None], root: str = "/armlab/target"):
        geom = geometry_of(robot)
        planar = isinstance(geom, Planar2RGeometry)
        self.plane = (np.asarray(geom.axis, float), np.asarray(geom.base, float)) if planar else None
        active = tuple(abs(float(a)) < 0.5 for a in geom.axis) if planar else (True,) * 3
        self._lock = threading.Lock()
        self.dragging = False
        self.handle = sc.add_transform_controls(root, scale=0.18, position=tuple(np.asarray(B, float)),
                                                active_axes=active, disable_rotations=True, disable_sliders=False,
                                                depth_test=False)
        self.marker = sc.add_icosphere(f"{root}/marker", radius=0.018, color=TARGET_RGB, cast_shadow=False,
                                       receive_shadow=False)
        self._on_moved = on_moved

        @self.handle.on_update
        def _(event) -> None:                       # phases "start", "update" (each move), "end"
            phase = getattr(event, "phase", "update")
            if phase == "start":
                with self._lock:
                    self.dragging = True
            elif phase == "end":
                self.drop(self.handle.position)

    @classmethod
    def for_lesson(cls, sc, robot, lesson, set_values: Callable[[dict], None]) -> TargetGizmo | None:
        """The lesson's B as a handle when it has the sliders target_y and target_z (and target_x
        for an arm in space), at the scenario's target_pose; a drop moves those sliders. None
        without them."""
        names = [s.name for s in lesson.sliders if s.name in TARGET_SLIDERS]
        if not {"target_y", "target_z"} <= set(names):
            return None
        target = getattr(lesson.scenario, "target_pose", None)
        B = robot.ee_position(robot.poses[target]) if isinstance(target, str) else np.asarray(target, float)
        return cls(sc, robot, B, lambda p: set_values(target_values(p, names)))

    def drop(self, position) -> None:
        """What the end of a drag does: B taken at `position` (onto the plane), on_moved called."""
        with self._lock:
            self.dragging = False
        self._on_moved(self.point(position))

    def point(self, position) -> np.ndarray:
        """The handle's position, onto the arm's plane for the planar arm."""
        p = np.asarray(position, float)
        if self.plane is not None:
            n, base = self.plane
            p = p - float((p - base) @ n) * n
        return p

    def place(self, B) -> None:
        with self._lock:
            if self.dragging:
                return
            if not np.allclose(self.handle.position, B, atol=1e-6):
                self.handle.position = tuple(float(v) for v in B)

    def remove(self) -> None:
        scene.remove_all([self.marker, self.handle])


WALL_RGB = (134, 142, 150)         # the contact preview's wall: a translucent grey slab
WALL_SIZE = (0.5, 0.5, 0.01)       # m: its face, and its thickness (drawn behind the face)


def wall_pose(point, normal) -> tuple[np.ndarray, np.ndarray]:
    """(wxyz, centre) of the slab whose face passes through `point` with the unit `normal` out of
    it: the box's z axis along the normal, its centre half a thickness inside the wall."""
    import pinocchio as pin

    n = np.asarray(normal, float)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, n)
    s, c = np.linalg.norm(axis), float(z @ n)
    R = np.eye(3) if s < 1e-12 else pin.exp3(axis / s * np.arctan2(s, c))
    if s < 1e-12 and c < 0:
        R = np.diag([1.0, -1.0, -1.0])
    q = pin.Quaternion(R)
    return np.array([q.w, q.x, q.y, q.z]), np.asarray(point, float) - n * WALL_SIZE[2] / 2


class WallSlab:
    """The wall of an impedance run, drawn where the simulation has it (hidden when there is none)."""

    def __init__(self, sc, root: str = "/armlab/wall"):
        self.handle = sc.add_box(root, color=WALL_RGB, dimensions=WALL_SIZE, opacity=0.45, visible=False)

    def show(self, wall) -> None:
        if wall is None:
            self.handle.visible = False
            return
        wxyz, centre = wall_pose(wall.point, wall.normal)
        self.handle.wxyz, self.handle.position, self.handle.visible = wxyz, centre, True

    def remove(self) -> None:
        self.handle.remove()

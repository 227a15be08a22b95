"""The 3D arm of one browser: primitive shapes under one frame per link, posed from pinocchio's
forward kinematics (a few µs); a translucent ghost of the same arm (the reference pose q*(t));
the end effector's path. The replay clock that poses them is in app.ui.timeline.

The link frames nest as the links do (/armlab/arm/base_link/link1/link2/…): each carries its
pose relative to its parent link, so a joint that turns changes one orientation — the links
beyond it follow in the browser. Posing sends only the local positions/orientations that
changed: one small message per frame for a one-joint step (it was two per link that moved, ten
for the PUMA shoulder, each 30–80 µs of the server's one event loop).

What the browser pays: every scene message makes viser's client render the 3D view continuously
for the next 250 ms, and in software GL (SwiftShader, no GPU) one frame of the PUMA costs
~30 ms of the page's main thread, the time plotly needs to redraw a chart. So a link is re-sent
only when it moved by more than a fraction of a pixel, the first pose of a replay leaves in a
message batch of its own (after the figures of the same computation, which then draw at once
instead of waiting for a 3D frame), and the default lights cast no shadows (the shadow maps
were ~40 % of a PUMA frame). No environment map: a hemisphere light fills instead.
"""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from app.physics.robot import Robot

GHOST_RGB = (90, 145, 240)   # the reference pose's ghost: one light colour …
GHOST_OPACITY = 0.3          # … translucent, casting and receiving no shadow
TRACE_POINTS = 300           # the end effector's path is thinned to about this many points
TRACE_RGB = (232, 89, 12)    # the simulated path (solid) …
TRACE_REF_RGB = (150, 185, 240)  # … and the reference's (lighter, dashed: every other segment)
TRACE_PX = 3.0               # line thickness, screen pixels
_MOVED = 5e-4              # a link's local position is re-sent when it changed by more (m) …
_STILL = 1e-6              # rad: joints that moved less since the last check are not posed again
                           # (most of a step response: the forward kinematics is most of a frame's cost)
_TURNED = 1e-4             # … its local orientation when an entry of its rotation did: the errors
                           # add up along the chain, ≤ 0.1 mm a metre of arm a link, well under a
                           # pixel at the zoom that frames an arm


def _wxyz(R: np.ndarray) -> np.ndarray:
    return pin.Quaternion(R).coeffs()[[3, 0, 1, 2]]   # pinocchio stores x, y, z, w


def _rgb(rgba) -> tuple[int, int, int]:
    return tuple(int(round(255 * c)) for c in rgba[:3])


_AXIS_OF = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


def _z_to(axis: np.ndarray) -> np.ndarray:
    """wxyz of a rotation taking +z to `axis` (unit)."""
    z = np.array([0.0, 0.0, 1.0])
    c = float(np.dot(z, axis))
    if c > 1 - 1e-12:
        return np.array([1.0, 0, 0, 0])
    if c < -1 + 1e-12:
        return np.array([0.0, 1.0, 0, 0])
    v = np.cross(z, axis)
    q = np.array([1.0 + c, *v])
    return q / np.linalg.norm(q)


class ArmScene:
    """The robot's primitive visuals under `root`, in one scene (a client's scene: per student).

    ghost=True: the same shapes in one translucent colour (GHOST_RGB, GHOST_OPACITY), without
    shadows, lights, joint ring or label: the arm at its reference pose, beside the real one."""

    def __init__(self, scene, robot: Robot, joint: int | None, root: str = "/armlab/arm",
                 visits: tuple[np.ndarray, ...] = (), ghost: bool = False, facing=None):
        """joint: the 0-based joint that gets the orange ring (None: no ring). visits: other
        poses the motion reaches (e.g. a lesson's target pose): the camera frames them too, so
        that the arm stays in view all along. facing: the direction the camera looks from (world,
        towards the arm; None: frame_camera's front-right view)."""
        self.robot, self.joint, self.root, self.ghost = robot, joint, root, ghost
        self.facing = None if facing is None else np.asarray(facing, float)
        self._visits = visits
        self._scene = scene
        self._handles = []
        if not ghost:
            # lights only: viser's default environment map (an HDR image) cost SwiftShader ~3.5 s
            # of the page's main thread after the first connect, and shading with it every frame;
            # a hemisphere light gives the same soft fill (compared on screenshots)
            scene.configure_default_lights(enabled=True, cast_shadow=False)
            scene.configure_environment_map(hdri=None)
            self._handles.append(scene.add_light_hemisphere(f"{root}-fill", sky_color=(255, 255, 255),
                                                            ground_color=(120, 120, 130), intensity=1.6))
        self._frames: dict[str, object] = {}
        self._last: dict[str, np.ndarray] = {}          # world pose of each link, as last posed
        self._sent: dict[str, tuple[np.ndarray, np.ndarray]] = {}   # local (position, rotation) sent
        self._q_checked: np.ndarray | None = None       # the joints at the last full check
        q = robot.q_home()
        poses = robot.fk(q)
        self.parent = link_parents(robot, [link for link, _ in poses])
        self._path: dict[str, str] = {}
        world = dict(poses)
        for link, T in poses:                          # URDF order: a parent before its children
            up = self.parent[link]
            self._path[link] = f"{self._path[up] if up else root}/{link}"
            local = T if up is None else np.linalg.inv(world[up]) @ T
            self._frames[link] = scene.add_frame(self._path[link], show_axes=False, position=local[:3, 3],
                                                 wxyz=_wxyz(local[:3, :3]))
            self._sent[link] = (local[:3, 3].copy(), local[:3, :3].copy())
            self._last[link] = T.copy()
        for i, v in enumerate(robot.visuals):
            name = f"{self._path[v.link]}/shape{i}"
            pos, wxyz = v.origin[:3, 3], _wxyz(v.origin[:3, :3])
            if ghost:
                kw = dict(position=pos, wxyz=wxyz, color=GHOST_RGB, opacity=GHOST_OPACITY,
                          cast_shadow=False, receive_shadow=False)
            else:
                kw = dict(position=pos, wxyz=wxyz, color=_rgb(v.rgba),
                          opacity=None if v.rgba[3] >= 1 else float(v.rgba[3]))
            if v.shape == "box":
                h = scene.add_box(name, dimensions=tuple(v.size), **kw)
            elif v.shape == "cylinder":
                h = scene.add_cylinder(name, radius=v.size[0], height=v.size[1], **kw)
            else:
                h = scene.add_icosphere(name, radius=v.size[0], **kw)
            self._handles.append(h)
        self.label = None
        if ghost:
            return
        self._ring(scene, poses)
        pts = self._corners()
        self._label_at = np.array([*(pts.min(axis=0) + pts.max(axis=0))[:2] / 2, pts[:, 2].max() + 0.06])
        self.label = scene.add_label(f"{root}/readout", "", position=self._label_at,
                                     font_screen_scale=1.25, anchor="bottom-center")
        self._handles.append(self.label)

    def _ring(self, scene, poses) -> None:
        """A translucent orange ring on the stepped joint's axis (in its child link's frame)."""
        if self.joint is None:
            return
        model = self.robot.model
        j = self.joint + 1
        axis = _AXIS_OF.get(model.joints[j].shortname())
        child = next((f for f in model.frames if f.parentJoint == j and f.type == pin.BODY
                      and f.name in self._frames), None)
        if axis is None or child is None:
            return
        joint_in_link = child.placement.inverse()
        a = joint_in_link.rotation @ np.asarray(axis)
        radii = [v.size[0] for v in self.robot.visuals if v.link == child.name and v.shape != "box"]
        radius = 1.35 * max(radii, default=0.08)
        h = scene.add_cylinder(f"{self._path[child.name]}/joint_ring", radius=radius, height=0.5 * radius,
                               color=(232, 89, 12), opacity=0.55, position=joint_in_link.translation,
                               wxyz=_z_to(a / np.linalg.norm(a)), cast_shadow=False, receive_shadow=False)
        self._handles.append(h)

    def path(self, link: str) -> str:
        """The scene name of a link's frame."""
        return self._path[link]

    def changes(self, q: np.ndarray) -> list[tuple[object, str, np.ndarray]]:
        """What posing the links for q sends: (frame, "position" | "wxyz", value) for each local
        position or orientation that changed by more than _MOVED, _TURNED (taken as sent)."""
        q = np.asarray(q, dtype=float)
        if self._q_checked is not None and np.max(np.abs(q - self._q_checked)) < _STILL:
            return []                                  # the joints have not moved since the last check
        self._q_checked = q.copy()
        out = []
        world = dict(self.robot.fk(q))
        for link, T in world.items():
            up = self.parent[link]
            local = T if up is None else np.linalg.inv(world[up]) @ T
            p, R = self._sent[link]
            frame = self._frames[link]
            if np.max(np.abs(local[:3, 3] - p)) > _MOVED:
                p = local[:3, 3].copy()
                out.append((frame, "position", p))
            if np.max(np.abs(local[:3, :3] - R)) > _TURNED:
                R = local[:3, :3].copy()
                out.append((frame, "wxyz", _wxyz(R)))
            self._sent[link] = (p, R)
            self._last[link] = T
        return out

    def sent_pose(self, link: str) -> np.ndarray:
        """The world pose (4×4) of a link as the browser composes it from the local poses sent
        (for tests: what the student sees)."""
        p, R = self._sent[link]
        local = np.eye(4)
        local[:3, :3], local[:3, 3] = R, p
        up = self.parent[link]
        return local if up is None else self.sent_pose(up) @ local

    def frame_position(self, link: str) -> np.ndarray:
        """The world position of a link's frame as last sent (for tests)."""
        return self.sent_pose(link)[:3, 3].copy()

    def extent(self) -> tuple[np.ndarray, float]:
        """(centre, radius) of a sphere around every shape at the current pose, for the camera
        (the clock label, just above the highest shape, falls inside it)."""
        pts = np.concatenate([self._corners()] + [self._corners(dict(self.robot.fk(q))) for q in self._visits])
        centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
        return centre, float(np.max(np.linalg.norm(pts - centre, axis=1)))

    def _corners(self, link_poses: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """The corners of each shape's bounding box at the current pose (or at the given link
        poses), world coordinates."""
        link_poses = self._last if link_poses is None else link_poses
        corners = []
        for v in self.robot.visuals:
            half = (np.array(v.size) / 2 if v.shape == "box" else
                    np.array([v.size[0], v.size[0], v.size[1] / 2]) if v.shape == "cylinder" else
                    np.full(3, v.size[0]))
            box = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
            T = link_poses[v.link] @ v.origin
            corners.append(box @ T[:3, :3].T + T[:3, 3])
        return np.concatenate(corners) if corners else np.zeros((1, 3))

    def remove(self) -> None:
        for h in self._handles + list(reversed(self._frames.values())):   # a link before its parent
            try:
                h.remove()
            except Exception:  # the client may already be gone
                pass
        self._handles.clear()
        self._frames.clear()


def remove_all(handles: list) -> None:
    """Remove scene elements (or ArmScenes) in order, those of a client already gone too; empties the list."""
    for h in handles:
        try:
            h.remove()
        except Exception:  # the client may already be gone
            pass
    handles.clear()


def apply(changes: list[tuple[object, str, object]]) -> None:
    """Send (handle, property, value) changes, in order."""
    for handle, prop, value in changes:
        setattr(handle, prop, value)


def link_parents(robot: Robot, links: list[str]) -> dict[str, str | None]:
    """Each link's nearest ancestor among `links` in the kinematic tree (None: under the world)."""
    model = robot.model
    parents: dict[str, str | None] = {}
    for link in links:
        fid, up = model.getFrameId(link, pin.BODY), None
        while fid != 0 and up is None:                 # frame 0 is the universe
            fid = model.frames[fid].parentFrame
            f = model.frames[fid]
            up = f.name if f.type == pin.BODY and f.name in links else None
        parents[link] = up
    return parents


def frame_camera(camera, centre: np.ndarray, radius: float, fov: float, aspect: float, direction=None) -> None:
    """Point a client's camera at the arm from the front-right (or from `direction`), far enough
    for a sphere of `radius` to fit the viewport's narrower side (fov: vertical, rad; aspect:
    width/height)."""
    half = min(fov / 2, math.atan(math.tan(fov / 2) * aspect))  # a portrait viewport is narrower
    dist = 0.95 * radius / math.sin(half)
    direction = np.array([0.95, -1.25, 0.55]) if direction is None else np.array(direction, float)
    direction /= np.linalg.norm(direction)
    camera.position = tuple(centre + dist * direction)   # position first: it drags look_at along
    camera.look_at = tuple(centre)


def thinned(n: int, at_most: int = TRACE_POINTS) -> np.ndarray:
    """At most `at_most` indices of 0 … n−1, evenly spread, the first and the last included."""
    if n <= at_most:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, at_most).round().astype(int))


def _finite(P: np.ndarray) -> np.ndarray:
    return P[np.all(np.isfinite(P), axis=1)]


class Trace:
    """The end effector's path over the simulated run (a solid polyline, TRACE_RGB) and the
    reference's path (lighter, dashed: every other segment drawn), thinned to TRACE_POINTS.
    show() replaces both with each new simulation."""

    def __init__(self, scene, robot: Robot, root: str = "/armlab/trace"):
        self._scene, self.robot, self.root = scene, robot, root
        self._handles: list = []
        self.points = np.zeros((0, 3))        # the simulated path as sent (thinned)
        self.ref_points = np.zeros((0, 3))    # the reference's
        self.indices = np.zeros(0, dtype=int)

    def path(self, Q: np.ndarray, indices: np.ndarray) -> np.ndarray:
        """End-effector positions at the rows `indices` of Q; rows that are not finite (an
        unstable run) are left out."""
        pts = [self.robot.ee_position(Q[i]) for i in indices if np.all(np.isfinite(Q[i]))]
        pts = np.array(pts, dtype=float).reshape(-1, 3)
        return pts[np.all(np.isfinite(pts), axis=1)]

    def show(self, Q: np.ndarray, Q_ref: np.ndarray | None = None) -> None:
        self.indices = thinned(len(Q))
        self._draw(self.path(Q, self.indices),
                   self.path(Q_ref, self.indices) if Q_ref is not None else np.zeros((0, 3)))

    def show_points(self, X: np.ndarray, X_ref: np.ndarray | None = None) -> None:
        """The same from the paths themselves (N, 3), e.g. the simulated tip and x*(t) of a
        Cartesian motion (which FK of q* misses when the controller's model is wrong)."""
        self.indices = thinned(len(X))
        self._draw(_finite(np.asarray(X, float)[self.indices]),
                   np.zeros((0, 3)) if X_ref is None else _finite(np.asarray(X_ref, float)[self.indices]))

    def _draw(self, points: np.ndarray, ref_points: np.ndarray) -> None:
        self.clear()
        self.points, self.ref_points = points, ref_points
        if len(self.points) >= 2:
            seg = np.stack([self.points[:-1], self.points[1:]], axis=1)
            self._handles.append(self._scene.add_line_segments(
                f"{self.root}/sim", seg.astype(np.float32), TRACE_RGB, thickness=TRACE_PX,
                thickness_units="screen"))
        if len(self.ref_points) >= 2:
            seg = np.stack([self.ref_points[:-1], self.ref_points[1:]], axis=1)[::2]   # dashes
            seg = seg[np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1) > 1e-6]   # a reference at rest: none
            if len(seg):
                self._handles.append(self._scene.add_line_segments(
                    f"{self.root}/ref", seg.astype(np.float32), TRACE_REF_RGB, thickness=TRACE_PX,
                    thickness_units="screen"))

    def clear(self) -> None:
        remove_all(self._handles)

    def remove(self) -> None:
        self.clear()

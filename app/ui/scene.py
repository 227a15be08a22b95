"""The 3D arm of one browser: primitive shapes under one frame per link, posed from pinocchio's
forward kinematics (a few µs), and a replay thread that plays a simulated q(t) in real time.

Posing sets each link frame's position/orientation directly (two small messages per link that
moved), instead of re-running a URDF loader's kinematics per frame.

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
import threading
import time
from typing import Callable, ContextManager

import numpy as np
import pinocchio as pin

from app.physics.robot import Robot

REPLAY_FPS = 40.0          # pose updates per second during a replay (≥ 30 asked)
HOLD_START_S = 0.6         # the arm rests at the start pose before each replay …
HOLD_END_S = 1.2           # … and at the end pose after it
LABEL_EVERY = 4            # the clock label changes at REPLAY_FPS / 4 (text costs the browser more)
REPLAYS = 8                # then it stays at the end pose (an idle tab costs nothing)
FIRST_FRAME_DELAY_S = 0.05 # the first pose of a replay waits this long (> viser's 1/60 s batch)
_MOVED = 5e-4              # a link is re-sent when an entry of its pose (m, or rotation) changed
                           # by more: 0.5 mm, well under a pixel at the zoom that frames an arm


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
    """The robot's primitive visuals under `root`, in one scene (a client's scene: per student)."""

    def __init__(self, scene, robot: Robot, joint: int, root: str = "/armlab/arm",
                 visits: tuple[np.ndarray, ...] = ()):
        """visits: other poses the motion reaches (e.g. a lesson's target pose): the camera
        frames them too, so that the arm stays in view all along."""
        self.robot, self.joint, self.root = robot, joint, root
        self._visits = visits
        self._scene = scene
        # lights only: viser's default environment map (an HDR image) cost SwiftShader ~3.5 s of
        # the page's main thread after the first connect, and shading with it every frame; a
        # hemisphere light gives the same soft fill (compared on screenshots)
        scene.configure_default_lights(enabled=True, cast_shadow=False)
        scene.configure_environment_map(hdri=None)
        self._handles = [scene.add_light_hemisphere(f"{root}-fill", sky_color=(255, 255, 255),
                                                    ground_color=(120, 120, 130), intensity=1.6)]
        self._frames: dict[str, object] = {}
        self._last: dict[str, np.ndarray] = {}
        q = robot.q_home()
        poses = robot.fk(q)
        for link, T in poses:
            self._frames[link] = scene.add_frame(f"{root}/{link}", show_axes=False, position=T[:3, 3],
                                                 wxyz=_wxyz(T[:3, :3]))
            self._last[link] = T.copy()
        for i, v in enumerate(robot.visuals):
            name = f"{root}/{v.link}/shape{i}"
            pos, wxyz = v.origin[:3, 3], _wxyz(v.origin[:3, :3])
            kw = dict(position=pos, wxyz=wxyz, color=_rgb(v.rgba),
                      opacity=None if v.rgba[3] >= 1 else float(v.rgba[3]))
            if v.shape == "box":
                h = scene.add_box(name, dimensions=tuple(v.size), **kw)
            elif v.shape == "cylinder":
                h = scene.add_cylinder(name, radius=v.size[0], height=v.size[1], **kw)
            else:
                h = scene.add_icosphere(name, radius=v.size[0], **kw)
            self._handles.append(h)
        self._ring(scene, poses)
        pts = self._corners()
        self._label_at = np.array([*(pts.min(axis=0) + pts.max(axis=0))[:2] / 2, pts[:, 2].max() + 0.06])
        self.label = scene.add_label(f"{root}/readout", "", position=self._label_at,
                                     font_screen_scale=1.25, anchor="bottom-center")
        self._handles.append(self.label)

    def _ring(self, scene, poses) -> None:
        """A translucent orange ring on the stepped joint's axis (in its child link's frame)."""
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
        h = scene.add_cylinder(f"{self.root}/{child.name}/joint_ring", radius=radius, height=0.5 * radius,
                               color=(232, 89, 12), opacity=0.55, position=joint_in_link.translation,
                               wxyz=_z_to(a / np.linalg.norm(a)), cast_shadow=False, receive_shadow=False)
        self._handles.append(h)

    def show(self, q: np.ndarray) -> int:
        """Pose the links for q; returns how many link frames were sent (those that moved)."""
        sent = 0
        for link, T in self.robot.fk(q):
            last = self._last[link]
            if np.max(np.abs(T - last)) <= _MOVED:
                continue
            frame = self._frames[link]
            frame.position = T[:3, 3]
            frame.wxyz = _wxyz(T[:3, :3])
            self._last[link] = T.copy()
            sent += 1
        return sent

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
        for h in self._handles + list(self._frames.values()):
            try:
                h.remove()
            except Exception:  # the client may already be gone
                pass
        self._handles.clear()
        self._frames.clear()


def frame_camera(camera, centre: np.ndarray, radius: float, fov: float, aspect: float) -> None:
    """Point a client's camera at the arm from the front-right, far enough for a sphere of
    `radius` to fit the viewport's narrower side (fov: vertical, rad; aspect: width/height)."""
    half = min(fov / 2, math.atan(math.tan(fov / 2) * aspect))  # a portrait viewport is narrower
    dist = 0.95 * radius / math.sin(half)
    direction = np.array([0.95, -1.25, 0.55])
    direction /= np.linalg.norm(direction)
    camera.position = tuple(centre + dist * direction)   # position first: it drags look_at along
    camera.look_at = tuple(centre)


class Replay:
    """Plays the last simulation's q(t) on an ArmScene at real time, REPLAY_FPS poses a second:
    rest at the start, play, rest at the end, REPLAYS times. play() replaces the motion at once
    (the newest simulation wins); stop() ends the thread."""

    def __init__(self, arm: ArmScene, atomic: Callable[[], ContextManager], name: str = "armlab-replay"):
        self.arm = arm
        self._atomic = atomic
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._track = None
        self._stopped = False
        self.frames = 0                      # pose updates sent (for tests and the benchmark)
        self.thread = threading.Thread(target=self._run, name=name, daemon=True)
        self.thread.start()

    def play(self, t: np.ndarray, Q: np.ndarray, label: Callable[[int], str] | None = None) -> None:
        if len(t) == 0:
            return
        with self._lock:
            self._track = (np.asarray(t), np.asarray(Q), label)
            self._wake.set()

    def stop(self, timeout: float = 2.0) -> None:
        with self._lock:
            self._stopped = True
            self._wake.set()
        if threading.current_thread() is not self.thread:
            self.thread.join(timeout)

    def _run(self) -> None:
        while True:
            self._wake.wait()
            with self._lock:
                if self._stopped:
                    return
                track, self._track = self._track, None
                self._wake.clear()
            if track is not None:
                self._play(*track)

    def _frame(self, Q: np.ndarray, i: int, label, with_label: bool = True) -> None:
        with self._atomic():
            self.arm.show(Q[i])
            if label is not None and with_label:
                self.arm.label.text = label(i)
        self.frames += 1

    def _play(self, t: np.ndarray, Q: np.ndarray, label) -> None:
        """Returns as soon as a new track or stop() arrives."""
        period = 1.0 / REPLAY_FPS
        if self._wake.wait(FIRST_FRAME_DELAY_S):
            return
        for _ in range(REPLAYS):
            self._frame(Q, 0, label)
            if self._wake.wait(HOLD_START_S):
                return
            start = time.monotonic()
            n = 0
            while True:
                elapsed = time.monotonic() - start
                i = min(int(np.searchsorted(t, elapsed)), len(t) - 1)
                last = i == len(t) - 1
                self._frame(Q, i, label, with_label=last or n % LABEL_EVERY == 0)
                if last:
                    break
                n += 1
                if self._wake.wait(max(0.0, start + n * period - time.monotonic())):
                    return
            if self._wake.wait(HOLD_END_S):
                return

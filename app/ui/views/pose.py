"""Views of the arm held at a pose (arm-pose, course II.1): the arm at q with the velocity
ellipsoid at its tip and the singularity banner, the workspace's boundary, the IGM's solutions
for B as ghost arms and B as a draggable target; the chart of σ and w against q2 (planar arm);
the readout. Named in app/ui/views/__init__.py."""
from __future__ import annotations

from typing import Callable

import numpy as np

from app.analysis.kinematics import Planar2RGeometry, geometry_of, manipulability, singular_values
from app.experiments.arm_pose import Analysis, Simulation
from app.experiments.task_track.plan import matches
from app.figures import kinematics as fk
from app.figures.common import message_spec
from app.ui import scene
from app.ui.banner import Banner
from app.ui.ellipsoid import Ellipsoid
from app.ui.task_scene import IgmGhosts, TargetGizmo, WorkspaceBoundary
from app.ui.views.base import PanelView, PlotView, View, ViewContext
from app.ui.views.task import sigma_unit


class PoseArmView(View):
    """The arm at q (no replay: it is posed anew with each analysis), the velocity ellipsoid at
    its tip, the banner while the pose is singular (its kind, σ_min, the direction lost); the
    workspace's boundary, the IGM's solutions for B as ghost arms, B as a handle. The planar arm
    is framed with its whole ring, its plane seen nearly face on."""

    def __init__(self, ctx: ViewContext):
        from app.physics.robot import load_robot

        robot = self.robot = load_robot(ctx.lesson.robot)
        sc = ctx.client.scene
        geom = geometry_of(robot)
        if isinstance(geom, Planar2RGeometry):   # the whole ring in view, the plane seen nearly face on
            visits = tuple(np.array([a, 0.0]) for a in (0.0, np.pi / 2, np.pi, -np.pi / 2))
            facing = np.asarray(geom.axis, float) + 0.25 * np.asarray(geom.e2, float) - 0.3 * np.asarray(geom.e1, float)
        else:
            visits, facing = (), None
        self.arm = scene.ArmScene(sc, robot, None, visits=visits, facing=facing)
        ctx.on_camera(self.arm)
        self.ellipsoid = Ellipsoid(sc, robot)
        with ctx.controls():
            self.banner = Banner(ctx.client.gui)
        self.boundary = WorkspaceBoundary(sc, robot)
        self.ghosts = IgmGhosts(sc, robot)
        self.unit = sigma_unit(robot)
        self.gizmo = TargetGizmo.for_lesson(sc, robot, ctx.lesson, ctx.set_values)
        self.client = ctx.client

    def linear(self, a: Analysis) -> None:
        s = a.singular
        text = None if s is None else fk.pose_banner(s.kind, s.sigma_min, self.unit, s.direction)
        changes = self.arm.changes(a.q) + self.ellipsoid.changes(a.q[None, :], 0) \
            + self.banner.changes([] if text is None else [(0.0, None, text)], 0.0)
        with self.client.atomic():
            scene.apply(changes)
            if self.arm.label is not None:
                self.arm.label.text = f"σ_min = {a.sigma_min:.3g} {self.unit} · {a.aspect}"
        self.ghosts.show(a.B, a.aspect, a.R_B, matches=matches)
        if self.gizmo is not None:
            self.gizmo.place(a.B)

    def remove(self) -> None:
        for part in (self.banner, self.ellipsoid, self.boundary, self.ghosts, self.gizmo, self.arm):
            if part is not None:
                part.remove()


class SigmaView(PlotView):
    title = "σ and w against q₂"

    def linear(self, a: Analysis) -> None:
        robot = a.exp.robot
        if not isinstance(geometry_of(robot), Planar2RGeometry):
            self.show(message_spec(self.title, "drawn for the planar arm"))
            return
        lo, hi = float(robot.q_lower[1]), float(robot.q_upper[1])
        grid = np.linspace(lo, hi, 321)
        q = a.q.copy()
        sig = np.array([singular_values(robot, np.array([q[0], v])) for v in grid])
        w = np.array([manipulability(robot, np.array([q[0], v])) for v in grid])
        self.show(fk.sigma_against_q2_spec(grid, sig, w, float(q[1]), a.sigma, a.manipulability, a.exp.threshold,
                                           (lo, hi)))


class PoseReadoutView(PanelView):
    heading = "Readout: the pose and B"

    def text(self, a: Analysis, s: Simulation | None) -> str:
        sing = None if a.singular is None else f"near the {a.singular.kind} singularity"
        return fk.pose_readout(a.q, a.x, float(np.linalg.norm(a.x - a.shoulder)), a.sigma, a.manipulability,
                               sigma_unit(a.exp.robot), a.aspect, sing, a.B, float(np.linalg.norm(a.B - a.shoulder)),
                               a.ik.reason, a.ik.solutions)


VIEWS: dict[str, Callable[[ViewContext], View]] = {
    "pose_arm": PoseArmView,
    "sigma_q2": SigmaView,
    "pose_readout": PoseReadoutView,
}
PLOTS = ("sigma_q2",)

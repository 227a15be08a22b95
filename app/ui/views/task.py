"""Views of a motion of the end effector (task-track, course II.2.1): the arm replaying q(t) with
the tip's path and x*(t) drawn in 3D, the velocity ellipsoid at the tip and the singularity
banner, both posed in the arm's own frames; the plot of the tip's error from the path and of the
joint speeds against their limits; the readout of the run. Named in app/ui/views/__init__.py."""
from __future__ import annotations

from typing import Callable

import numpy as np

from app.analysis.kinematics import Planar2RGeometry, geometry_of
from app.experiments.task_track import Analysis, Simulation
from app.experiments.task_track.plan import matches
from app.figures import task as ft
from app.figures.common import fmt
from app.ui.banner import Banner, Span
from app.ui.ellipsoid import Ellipsoid
from app.ui.task_scene import IgmGhosts, TargetGizmo, WallSlab, WorkspaceBoundary
from app.ui.views.base import PanelView, PlotView, View, ViewContext
from app.ui.views.core import ArmView


def sigma_unit(robot) -> str:
    return "m/rad" if isinstance(geometry_of(robot), Planar2RGeometry) else "(m/rad, rad/rad)"


def warning_spans(a: Analysis, s: Simulation) -> list[Span]:
    """The run's singularity warnings as banner spans: each with its kind, least σ_min and the
    peak |q̇*| the reference asks of each joint while it lasts."""
    ref, unit, out = a.design.plan, sigma_unit(a.exp.robot), []
    for w in s.metrics["warnings"]:
        end = float(s.t[-1]) if w["t_end"] is None else w["t_end"]
        inside = (ref.t >= w["t"]) & (ref.t <= end)
        asked = np.max(np.abs(ref.qd[inside]), axis=0) if inside.any() else np.zeros(a.limit.size)
        out.append((w["t"], w["t_end"], ft.singularity_banner(w["kind"], w["sigma_min"], unit, asked, a.limit)))
    return out


class TaskArmView(ArmView):
    """ArmView for a Cartesian motion: the trace is the simulated tip and x*(t) itself (the
    dashed path), the ghost the arm at q*(t); the velocity ellipsoid rides on the tip and the
    singularity banner shows while the replayed time is inside a warning of the run — both
    sent in the same frame as the arm's pose (timeline.Replay's `extra`). Still parts: the
    workspace's boundary, the IGM's solutions for B as labelled ghost arms, the wall of an impedance
    run, and — when the lesson
    has the sliders target_y, target_z — B as a handle to drag, which moves them."""

    def __init__(self, ctx: ViewContext):
        super().__init__(ctx)
        robot = self.arm.robot
        self.ellipsoid = Ellipsoid(ctx.client.scene, robot)
        with ctx.controls():
            self.banner = Banner(ctx.client.gui)
        self.spans: list[Span] = []       # the banner's spans of the run shown
        self._a: Analysis | None = None
        self.boundary = WorkspaceBoundary(ctx.client.scene, robot)
        self.ghosts = IgmGhosts(ctx.client.scene, robot)
        self.wall = WallSlab(ctx.client.scene)
        self.gizmo = TargetGizmo.for_lesson(ctx.client.scene, robot, ctx.lesson, ctx.set_values)

    def linear(self, a: Analysis) -> None:
        B = np.asarray(a.exp.x_to, float)
        R = None if a.exp.orientation is None else _rotation(a.exp.orientation)
        self.ghosts.show(B, a.exp.aspect, R, matches=matches)
        self.wall.show(a.design.wall)
        if self.gizmo is not None:
            self.gizmo.place(B)

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self._a = a
        super().simulated(a, s)

    def _pose(self, s: Simulation, replace: bool) -> None:
        Q, t = s.q, s.t
        self.trace.show_points(s.x, s.x_ref)
        spans = self.spans = warning_spans(self._a, s) if self._a is not None else []

        def extra(i: int) -> list:
            return self.ellipsoid.changes(Q, i) + self.banner.changes(spans, float(t[i]))

        label = _label(s)
        if replace:
            self.replay.retrack(Q, s.result.q_ref, label, extra)
        else:
            self.replay.play(t, Q, label, Q_ref=s.result.q_ref, extra=extra)

    def remove(self) -> None:
        self.banner.remove()
        self.ellipsoid.remove()
        self.boundary.remove()
        self.ghosts.remove()
        self.wall.remove()
        if self.gizmo is not None:
            self.gizmo.remove()
        super().remove()


def _rotation(rpy) -> np.ndarray:
    import pinocchio as pin

    return pin.rpy.rpyToMatrix(*map(float, rpy))


def _label(s: Simulation) -> Callable[[int], str]:
    err = 1000.0 * np.linalg.norm(s.x_ref - s.x, axis=1)
    return lambda i: f"t = {s.t[i]:.2f} s · |x* − x| = {err[i]:.1f} mm"


class PathErrorView(PlotView):
    title = "Path error · joint speeds"
    time_axes = ("x", "x2")

    def simulated(self, a: Analysis, s: Simulation) -> None:
        err = np.linalg.norm(s.x_ref - s.x, axis=1)
        self.show(ft.path_error_spec(s.t, err, s.result.qd, a.limit, s.result.saturated, s.metrics["warnings"],
                                     float(s.t[-1]) if len(s.t) else a.exp.duration))


class TaskReadoutView(PanelView):
    """Before simulating (q*(t) on the controller's model) and simulated, side by side."""

    heading = "Readout: the motion of the tip"

    def text(self, a: Analysis, s: Simulation | None) -> str:
        unit = sigma_unit(a.exp.robot)
        asked = ", ".join(f"{fmt(v)} / {fmt(lim)}" for v, lim in zip(a.peak_speed, a.limit))
        lines = [f"Path {fmt(a.design.path.length)} m in T_move = {fmt(a.exp.T_move)} s; "
                 f"aspect: {a.exp.aspect}.",
                 f"q*(t) asks peak |q̇*| / limit per joint: {asked} rad/s (ratio {fmt(a.speed_ratio)}); "
                 f"least σ_min along q*: {fmt(a.sigma.least[0])} {unit}."]
        if s is None:
            return "\n\n".join(lines + ["… simulating"])
        m = s.metrics
        sim = ", ".join(fmt(v) for v in m["peak_joint_speed"]["simulated"])
        lines += [f"Simulated: max |x* − x| = {1000 * m['max_path_error']:.2f} mm, at the end "
                  f"{1000 * m['final_error']:.2f} mm, off the path at most {1000 * m['max_off_path']:.2f} mm; "
                  f"max |q* − q| = {fmt(max(m['max_joint_error']))} rad.",
                  f"Peak |q̇| per joint: {sim} rad/s; drive saturated: "
                  f"{'yes, ' + format(100 * m['saturated_fraction'], '.1f') + ' % of the run' if m['saturated'] else 'no'}; "
                  f"least σ_min {fmt(m['min_sigma'])} {unit} (threshold {fmt(a.exp.threshold)}), "
                  f"{len(m['warnings'])} warning(s)."]
        return "\n\n".join(lines)


VIEWS: dict[str, Callable[[ViewContext], View]] = {
    "task_arm": TaskArmView,
    "path_error": PathErrorView,
    "task_readout": TaskReadoutView,
}
PLOTS = ("path_error",)

"""The views most lessons share: the step response, the root loci, Bode, the 3D arm, the readout
and the exercises."""
from __future__ import annotations

import threading
from typing import Callable

import numpy as np

from app.page import exercises
from app import figures
from app.ui import scene, timeline
from app.ui.progress import Progress
from app.experiments.joint_step import Analysis, Simulation, plots
from app.experiments.registry import get as experiment_type
from app.ui.views.base import PanelView, PlotView, View, ViewContext


class StepResponseView(PlotView):
    """The simulation over the prediction. The prediction is drawn at once (over the previous
    simulation, greyed) only when the new simulation will take a while: otherwise the chart
    waits for it and is drawn once, which halves the browser's work while a slider is dragged."""

    title = "Step response"
    time_axes = ("x", "x2")

    def __init__(self, ctx: ViewContext):
        super().__init__(ctx)
        self._last_sim: Simulation | None = None
        self._slow = ctx.simulation_is_slow

    def linear(self, a: Analysis) -> None:
        if self._last_sim is None or self._slow():
            self.show(figures.step_response_spec(plots.step_plot(a, self._last_sim, stale=True)))

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self._last_sim = s
        self.show(figures.step_response_spec(plots.step_plot(a, s)))


class RootLocusView(PlotView):
    def __init__(self, ctx: ViewContext, gain: str):
        self.gain = gain
        self.title = {"Kp": "Root locus · K_p", "Kd": "Root locus · K_d"}[gain]
        self.hold = ctx.lesson.held(f"root_locus_{gain.lower()}")   # e.g. K_d = 0 (lesson `hold:`)
        super().__init__(ctx)

    def linear(self, a: Analysis) -> None:
        self.show(figures.root_locus_spec(plots.locus_plot(a, self.gain, self.hold)))


class BodeView(PlotView):
    title = "Bode"

    def linear(self, a: Analysis) -> None:
        self.show(figures.bode_spec(a.bode, a.stable))


def arm_label(s, joint: int | None = None) -> Callable[[int], str]:
    """The arm's clock label for row i of a simulation: the time, and θ − θ*(0⁻) of the stepped
    joint when the simulation has one (joint-step: `s.theta`, motor rad), with the same motion at
    the link in degrees (q = r θ_m) when the joint is known: a step of a few motor radians turns
    a geared link by a degree or less, and the label says so."""
    t = s.t
    theta = getattr(s, "theta", None)
    if theta is None:
        return lambda i: f"t = {t[i]:.2f} s"
    if joint is None:
        return lambda i: f"t = {t[i]:.2f} s · θ − θ*(0⁻) = {theta[i]:.3f} rad"
    link_deg = np.degrees(theta * s.result.r[joint])
    return lambda i: f"t = {t[i]:.2f} s · θ − θ*(0⁻) = {theta[i]:.3f} rad motor, {link_deg[i]:.2f}° link"


MAGNIFY_BELOW = np.radians(3.0)    # auto: a motion whose largest joint excursion is smaller …
MAGNIFY_TO = np.radians(15.0)      # … is shown about this large (by one of timeline.MAGNIFY's factors)


def magnification(Q: np.ndarray, choice: int | None) -> int:
    """The factor the 3D view multiplies the joints' motion from the start pose by: the choice,
    or (auto, None) the largest of MAGNIFY's factors that shows a motion of less than
    MAGNIFY_BELOW as at most MAGNIFY_TO (1 for a larger motion, or none)."""
    if choice is not None:
        return int(choice)
    excursion = float(np.max(np.abs(Q - Q[0]))) if len(Q) else 0.0
    if not 1e-9 < excursion < MAGNIFY_BELOW:
        return 1
    fits = [k for k in timeline.MAGNIFY.values() if k is not None and k * excursion <= MAGNIFY_TO]
    return max(fits, default=1)


def magnified(Q: np.ndarray | None, start: np.ndarray, k: int) -> np.ndarray | None:
    return None if Q is None or k == 1 else start + k * (Q - start)


def _ringed_joint(lesson, robot) -> int | None:
    """The 0-based joint the lesson steps (it gets the ring), or None when it names none."""
    j = getattr(lesson.scenario, "joint", None)
    return j - 1 if isinstance(j, int) and 1 <= j <= robot.model.nv else None


def scenario_poses(lesson, robot) -> tuple[np.ndarray, ...]:
    """The poses the lesson's motion starts and ends at (named, or joint values), for the camera
    to frame: the arm stays in view all along."""
    out = []
    for field in ("start_pose", "target_pose"):
        value = getattr(lesson.scenario, field, None)
        if isinstance(value, str) and value in robot.poses:
            out.append(np.asarray(robot.poses[value], float))
        elif value is not None and not isinstance(value, str) and len(value) == robot.nq:
            out.append(np.asarray(value, float))
    return tuple(out)


class ArmView(View):
    """The arm in 3D with the ghost of its reference pose and the end effector's path, replaying
    each new simulation on a timeline (the "Motion" folder: play/pause, speed, time slider)."""

    def __init__(self, ctx: ViewContext):
        from app.physics.robot import load_robot

        robot = load_robot(ctx.lesson.robot)
        self.joint = _ringed_joint(ctx.lesson, robot)
        self.arm = scene.ArmScene(ctx.client.scene, robot, self.joint, visits=scenario_poses(ctx.lesson, robot))
        self.ghost = scene.ArmScene(ctx.client.scene, robot, None, root="/armlab/ghost", ghost=True)
        self.trace = scene.Trace(ctx.client.scene, robot)
        ctx.on_camera(self.arm)
        with ctx.controls():
            self.controls = timeline.Controls(ctx.client.gui, duration=float(getattr(ctx.lesson.scenario, "duration", 1.0)))
        self.replay = timeline.Replay(self.arm, ctx.client.atomic, ghost=self.ghost, controls=self.controls,
                                      on_time=ctx.show_time,
                                      name=f"armlab-replay-{getattr(ctx.client, 'client_id', '?')}")

        self._last: Simulation | None = None
        self._lock = threading.Lock()              # the session's worker and the dropdown's callback
        self.controls.magnify.on_update(self.controls.guarded(lambda: self._show(self._last, replace=True)))

    def new_run(self) -> None:
        self.replay.rewind()

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self._last = s
        self._show(s)

    def _show(self, s: Simulation | None, replace: bool = False) -> None:
        """The run's motion in 3D: the arm, its ghost and the path, all magnified alike."""
        if s is None:
            return
        with self._lock:
            self._pose(s, replace)

    def _pose(self, s: Simulation, replace: bool) -> None:
        Q, Q_ref = s.q, s.result.q_ref
        k = magnification(Q, self.controls.magnification)
        if k != 1:
            Q, Q_ref = magnified(Q, s.q[0], k), magnified(Q_ref, s.q[0], k)
        self.trace.show(Q, Q_ref)
        label = arm_label(s, self.joint)
        if k != 1:
            label = (lambda base: lambda i: f"{base(i)}\nmotion shown ×{k} (the label's values are true)")(label)
        if replace:
            self.replay.retrack(Q, Q_ref, label)
        else:
            self.replay.play(s.t, Q, label, Q_ref=Q_ref)

    def close(self) -> None:
        self.replay.stop()

    def remove(self) -> None:
        self.trace.remove()
        self.ghost.remove()
        self.arm.remove()
        self.controls.remove()


class ReadoutView(PanelView):
    """ζ, ω_n, overshoot, settling time and ε_pos: predicted (linear model) vs simulated."""

    heading = "Readout: predicted vs simulated"

    def text(self, a: Analysis, s: Simulation | None) -> str:
        return figures.readout(plots.readout(a, s))


class ExerciseView(View):
    """The lesson's exercises, each checked against every new result; an exercise that asks for a
    number gets an answer box under its text (what is typed is checked at once, against the last run)."""

    def __init__(self, ctx: ViewContext):
        self.lesson = ctx.lesson
        self.values_of = experiment_type(ctx.lesson.scenario.experiment).values_of
        # kept by the browser (app.ui.progress): exercise index → the number typed, and the
        # exercises once passed — done stays done whatever the sliders do next
        self.kept = ctx.progress if ctx.progress is not None else Progress()
        self.save = ctx.save_progress
        self.focus = ctx.show_focus
        self.answers: dict[int, float] = self.kept.answers
        self.boxes = {}
        self._last: tuple | None = None
        with ctx.controls():
            self.folder = ctx.client.gui.add_folder("Exercises")
            with self.folder:
                self.mds = []
                for i, ex in enumerate(ctx.lesson.exercises):
                    self.mds.append(ctx.client.gui.add_markdown("…"))
                    if ex.answer is not None:
                        self.boxes[i] = self._box(ctx, i, ex.answer)
        self.passed: list[bool] = [False] * len(self.mds)

    def _box(self, ctx: ViewContext, i: int, answer):
        box = ctx.client.gui.add_number(answer.label, self.answers.get(i, 0.0), step=answer.step, hint="Your answer")

        @box.on_update
        def _(_event) -> None:
            self.answers[i] = float(box.value)
            self.save()
            if self._last is not None:
                self._show(*self._last)
        return box

    def _show(self, a: Analysis, s: Simulation | None) -> None:
        self._last = (a, s)
        states = exercises.evaluate(self.lesson, a, s, self.values_of(a), dict(self.answers))
        results = figures.exercises(self.lesson, states, done=self.kept.done)
        for md, (text, _) in zip(self.mds, results):
            if md.content != text:
                md.content = text
        self.passed = [ok for _, ok in results]
        self.focus(figures.exercise_focus(self.lesson, states, self.kept.done))
        newly = {i for i, ok in enumerate(self.passed) if ok} - self.kept.done
        if newly:
            self.kept.done |= newly
            self.save()

    def linear(self, a: Analysis) -> None:
        self._show(a, None)

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self._show(a, s)

    def remove(self) -> None:
        self.folder.remove()


VIEWS: dict[str, Callable[[ViewContext], View]] = {
    "arm": ArmView,
    "step_response": StepResponseView,
    "root_locus_kp": lambda ctx: RootLocusView(ctx, "Kp"),
    "root_locus_kd": lambda ctx: RootLocusView(ctx, "Kd"),
    "bode": BodeView,
    "readout": ReadoutView,
    "exercise": ExerciseView,
}
PLOTS = ("step_response", "root_locus_kp", "root_locus_kd", "bode")   # views that go in the plot area

"""The views a lesson can ask for (its `views:` list), by name: each builds its GUI or scene
elements for one browser and redraws them from the page's data. No lesson-specific code here.

A view is asked once per computation for the `variants(a)` it will draw (extra simulations),
then told twice: `linear(a)` when the linear analysis is ready (at once), `simulated(a, s)`
when the simulations are (a moment later). Plots are re-sent only when their
JSON changed (plotly figures travel whole).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, ContextManager

from app.lessons import Lesson
from app.ui import figures, scene
from app.ui.model import Analysis, Simulation, values_of

PLOT_ASPECT = 0.66          # height / width of a chart (viser: height = width × aspect)


@dataclass
class ViewContext:
    """What a view may use: the browser (client), the lesson, the main panel's container for
    controls (`controls()` enters it), a tab in the plot area (`plot_tab(title)`), the session's
    camera framing (`on_camera(arm)`) and whether simulations take a while at the moment."""

    client: object
    lesson: Lesson
    controls: Callable[[], ContextManager]
    plot_tab: Callable[[str], ContextManager]
    on_camera: Callable[[scene.ArmScene], None] = lambda arm: None
    simulation_is_slow: Callable[[], bool] = lambda: True
    set_values: Callable[[dict], None] = lambda values: None   # move sliders (SI), recompute


class View:
    def variants(self, a: Analysis) -> list:
        """The other experiments this view will draw beside the page's own, as jobs of
        app.ui.variants (variants.variant(a, field=value), or a resolved (exp, loops)): they are
        simulated with the page's own run, in the simulation pool when there is one, and found
        in simulated() through variants.simulation_of. Asked once per computation, at once."""
        return []

    def linear(self, a: Analysis) -> None:
        """The linear analysis of new slider values is ready."""

    def simulated(self, a: Analysis, s: Simulation) -> None:
        """The simulation of the same values is ready."""

    def close(self) -> None:
        """Stop what runs (threads); the client is gone or the lesson changes."""

    def remove(self) -> None:
        """Remove the elements from the page (lesson change)."""


class PlotView(View):
    title = ""
    CONFIG = {"displaylogo": False, "responsive": False}

    def __init__(self, ctx: ViewContext):
        self.client = ctx.client
        with ctx.plot_tab(self.title):
            self.handle = ctx.client.gui.add_plotly(figures.placeholder(self.title), aspect=PLOT_ASPECT,
                                                    config=self.CONFIG)
        self._json = None
        self.sends = 0                       # figures actually sent (for tests / the benchmark)

    def show(self, spec: dict) -> bool:
        """Send the figure `spec` (figures.*_spec) unless the page already shows it. The JSON
        is written here, once (viser's figure setter would re-encode a plotly Figure twice)."""
        text = figures.to_json({**spec, "config": self.CONFIG})
        if text == self._json:
            return False
        self._json = text
        self.handle._plotly_json_str = text  # what GuiPlotlyHandle.figure sets, minus re-encoding
        self.sends += 1
        return True

    def remove(self) -> None:
        self.handle.remove()


class StepResponseView(PlotView):
    """The simulation over the prediction. The prediction is drawn at once (over the previous
    simulation, greyed) only when the new simulation will take a while: otherwise the chart
    waits for it and is drawn once, which halves the browser's work while a slider is dragged."""

    title = "Step response"

    def __init__(self, ctx: ViewContext):
        super().__init__(ctx)
        self._last_sim: Simulation | None = None
        self._slow = ctx.simulation_is_slow

    def linear(self, a: Analysis) -> None:
        if self._last_sim is None or self._slow():
            self.show(figures.step_response_spec(a, self._last_sim, stale=True))

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self._last_sim = s
        self.show(figures.step_response_spec(a, s))


class RootLocusView(PlotView):
    def __init__(self, ctx: ViewContext, gain: str):
        self.gain = gain
        self.title = {"Kp": "Root locus · K_p", "Kd": "Root locus · K_d"}[gain]
        self.hold = ctx.lesson.held(f"root_locus_{gain.lower()}")   # e.g. K_d = 0 (lesson `hold:`)
        super().__init__(ctx)

    def linear(self, a: Analysis) -> None:
        from app.ui.figures_pd import held_root_locus_spec
        self.show(held_root_locus_spec(a, self.gain, self.hold) if self.hold else figures.root_locus_spec(a, self.gain))


class BodeView(PlotView):
    title = "Bode"

    def linear(self, a: Analysis) -> None:
        self.show(figures.bode_spec(a))


class ArmView(View):
    """The arm in 3D, replaying each new simulation in real time."""

    def __init__(self, ctx: ViewContext):
        from app.physics.robot import load_robot

        robot = load_robot(ctx.lesson.robot)
        self.joint = ctx.lesson.scenario.joint - 1
        target = getattr(ctx.lesson.scenario, "target_pose", None)
        visits = (robot.poses[target],) if target in robot.poses else ()
        self.arm = scene.ArmScene(ctx.client.scene, robot, self.joint, visits=visits)
        ctx.on_camera(self.arm)
        self.replay = scene.Replay(self.arm, ctx.client.atomic,
                                   name=f"armlab-replay-{getattr(ctx.client, 'client_id', '?')}")

    def simulated(self, a: Analysis, s: Simulation) -> None:
        t, theta = s.t, s.theta
        label = lambda i: f"t = {t[i]:.2f} s · θ − θ*(0⁻) = {theta[i]:.3f} rad"  # noqa: E731
        self.replay.play(t, s.q, label)

    def close(self) -> None:
        self.replay.stop()

    def remove(self) -> None:
        self.arm.remove()


class ReadoutView(View):
    """ζ, ω_n, overshoot, settling time and ε_pos: predicted (linear model) vs simulated."""

    def __init__(self, ctx: ViewContext):
        with ctx.controls():
            self.folder = ctx.client.gui.add_folder("Readout: predicted vs simulated")
            with self.folder:
                self.md = ctx.client.gui.add_markdown("…")

    def _set(self, text: str) -> None:
        if self.md.content != text:
            self.md.content = text

    def linear(self, a: Analysis) -> None:
        self._set(figures.readout(a, None))

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self._set(figures.readout(a, s))

    def remove(self) -> None:
        self.folder.remove()


class ExerciseView(View):
    """The lesson's exercises, each checked against every new result."""

    def __init__(self, ctx: ViewContext):
        self.lesson = ctx.lesson
        with ctx.controls():
            self.folder = ctx.client.gui.add_folder("Exercises")
            with self.folder:
                self.mds = [ctx.client.gui.add_markdown("…") for _ in ctx.lesson.exercises]
        self.passed: list[bool] = [False] * len(self.mds)

    def _show(self, a: Analysis, s: Simulation | None) -> None:
        results = figures.exercises(self.lesson, a, s, values_of(a))
        for md, (text, _) in zip(self.mds, results):
            if md.content != text:
                md.content = text
        self.passed = [ok for _, ok in results]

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
from app.ui import views_pid  # noqa: E402  (its views use View/PlotView above)
VIEWS.update(views_pid.VIEWS); PLOTS += views_pid.PLOTS  # noqa: E702
from app.ui import views_pd  # noqa: E402
VIEWS.update(views_pd.VIEWS_PD); PLOTS += views_pd.PLOTS_PD  # noqa: E702
from app.ui import views_joint  # noqa: E402  (motor models, J_eff and coupling; uses View/PlotView above)
VIEWS.update(views_joint.VIEWS); PLOTS += views_joint.PLOTS  # noqa: E702
from app.ui import views_diagram  # noqa: E402  (the loop's block diagram; uses PlotView above)
VIEWS.update(views_diagram.VIEWS); PLOTS += views_diagram.PLOTS  # noqa: E702

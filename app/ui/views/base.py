"""What every view is: View (told of each new analysis and simulation) and PlotView (one plotly
chart in the plot area). The views themselves are in the modules beside this one; the package
names them (app.ui.views.VIEWS).

A view is asked once per computation for the `variants(a)` it will draw (extra simulations),
then told twice: `linear(a)` when the linear analysis is ready (at once), `simulated(a, s)`
when the simulations are (a moment later). Plots are re-sent only when their
JSON changed (plotly figures travel whole).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, ContextManager

from app.lessons import Lesson
from app import figures
from app.ui import scene
from app.experiments.joint_step import Analysis, Simulation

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
        app.page.variants (variants.variant(a, field=value), or a resolved (exp, loops)): they are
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



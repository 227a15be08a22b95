"""What every view is: View (told of each new analysis and simulation) and PlotView (one plotly
chart in the plot area). The views themselves are in the modules beside this one; the package
names them (app.ui.views.VIEWS).

A view is asked once per computation for the `variants(a)` it will draw (extra simulations),
then told twice: `linear(a)` when the linear analysis is ready (at once), `simulated(a, s)`
when the simulations are (a moment later). Plots are re-sent only when their
JSON changed (plotly figures travel whole).

A plot whose x axes include time (`time_axes`, e.g. ("x", "x2")) shows a vertical cursor at
the time the 3D arm shows: `cursor(t)` re-sends its last figure with one line per time axis
(the replay throttles the calls; app/ui/timeline.py).
"""
from __future__ import annotations

import threading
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
    # the time the arm shows [s] → the plots' time cursors; send=False: only remember it (the
    # figures drawn next carry it)
    show_time: Callable[[float | None, bool], None] = lambda t, send=True: None
    # this browser's progress in the lesson (app.ui.progress.Progress: exercises done, answers
    # typed), and how to keep it after a change
    progress: object = None
    save_progress: Callable[[], None] = lambda: None
    # the short block above the sliders: the exercise being worked on and its live state
    show_focus: Callable[[str], None] = lambda text: None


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

    def new_run(self) -> None:
        """A new simulation is about to be drawn (before any view's simulated()): a view that
        keeps a clock (the arm's replay) rewinds it here."""

    def close(self) -> None:
        """Stop what runs (threads); the client is gone or the lesson changes."""

    def remove(self) -> None:
        """Remove the elements from the page (lesson change)."""


class PanelView(View):
    """A folder of the controls with one Markdown text, redrawn from each result: subclasses give
    the folder's `heading` and `text(a, s)` (s None: the simulation is not ready; a panel of the
    linear model alone ignores s). The text is sent only when it changed."""

    heading = ""
    expanded = True          # the folder open when the lesson starts

    def __init__(self, ctx: ViewContext):
        with ctx.controls():
            self.folder = ctx.client.gui.add_folder(self.heading, expand_by_default=self.expanded)
            with self.folder:
                self.md = ctx.client.gui.add_markdown("…")

    def text(self, a: Analysis, s: Simulation | None) -> str:
        raise NotImplementedError

    def _set(self, text: str) -> None:
        if self.md.content != text:
            self.md.content = text

    def linear(self, a: Analysis) -> None:
        self._set(self.text(a, None))

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self._set(self.text(a, s))

    def remove(self) -> None:
        self.folder.remove()


CURSOR_NAME = "armlab-time-cursor"
CURSOR_LINE = {"color": "rgba(232, 89, 12, 0.85)", "width": 1.5}


def with_cursor(spec: dict, t: float | None, axes: tuple[str, ...]) -> dict:
    """`spec` with a vertical line at x = t on each of `axes` that its layout has (full height
    of the axis' subplot), after its own shapes; unchanged when t is None."""
    layout = spec.get("layout") or {}
    if t is None or not axes:
        return spec
    lines = []
    for ax in axes:
        key = "xaxis" + ax[1:]
        if key not in layout:
            continue
        y = layout[key].get("anchor") or "y" + ax[1:]
        lines.append({"type": "line", "name": CURSOR_NAME, "xref": ax, "yref": f"{y} domain",
                      "x0": float(t), "x1": float(t), "y0": 0, "y1": 1, "layer": "above",
                      "line": CURSOR_LINE})
    if not lines:
        return spec
    return {**spec, "layout": {**layout, "shapes": [*(layout.get("shapes") or []), *lines]}}


class PlotView(View):
    title = ""
    CONFIG = {"displaylogo": False, "responsive": False}
    time_axes: tuple[str, ...] = ()      # the x axes that are time [s] (they get the cursor)

    def __init__(self, ctx: ViewContext):
        self.client = ctx.client
        with ctx.plot_tab(self.title):
            self.handle = ctx.client.gui.add_plotly(figures.placeholder(self.title), aspect=PLOT_ASPECT,
                                                    config=self.CONFIG)
        self._json = None
        self._plot_spec: dict | None = None       # the last figure shown, without the cursor
        self._plot_cursor_t: float | None = None
        self._plot_lock = threading.Lock()   # the worker draws, the replay thread moves the cursor
        self._plot_removed = False
        self.sends = 0                       # figures actually sent (for tests / the benchmark)
        self.cursor_sends = 0                # of which: re-sent for the cursor alone

    def show(self, spec: dict) -> bool:
        """Send the figure `spec` (figures.*_spec) unless the page already shows it. The JSON
        is written here, once (viser's figure setter would re-encode a plotly Figure twice)."""
        with self._plot_lock:
            self._plot_spec = spec
            return self._plot_send()

    def cursor(self, t: float | None, send: bool = True) -> bool:
        """Move the time cursor to t [s] (None: remove it) and re-send the last figure (send=False:
        only remember t for the next figure). No-op for a view without time axes."""
        if not self.time_axes:
            return False
        with self._plot_lock:
            self._plot_cursor_t = None if t is None else float(t)
            if not send or self._plot_spec is None or self._plot_removed:
                return False
            if self._plot_send():
                self.cursor_sends += 1
                return True
            return False

    @property
    def cursor_time(self) -> float | None:
        return self._plot_cursor_t

    def _plot_send(self) -> bool:
        spec = with_cursor(self._plot_spec, self._plot_cursor_t, self.time_axes)
        text = figures.to_json({**spec, "config": self.CONFIG})
        if text == self._json:
            return False
        self._json = text
        self.handle._plotly_json_str = text  # what GuiPlotlyHandle.figure sets, minus re-encoding
        self.sends += 1
        return True

    def remove(self) -> None:
        with self._plot_lock:
            self._plot_removed = True
        self.handle.remove()



"""The block diagram of the lesson's loop (view "block_diagram"), drawn from its experiment by
app/figures/diagram.py. It depends on the loop's structure alone, so it is sent once and again
only when the structure changes (e.g. the anti-windup choice), never when a gain moves.
Named in app/ui/views/__init__.py (VIEWS, PLOTS)."""
from __future__ import annotations

from typing import Callable

from app.figures import diagram as fd
from app.experiments.joint_step import Analysis, plots
from app.ui.views.base import PlotView, View, ViewContext


class BlockDiagramView(PlotView):
    title = "Block diagram"

    def __init__(self, ctx: ViewContext):
        super().__init__(ctx)
        self.handle.aspect = fd.ASPECT          # wider than high, unlike the other charts
        lesson = ctx.lesson
        # what the student can change: an optional part behind a slider is drawn even at 0
        self.adjustable = frozenset(s.name for s in lesson.sliders) | frozenset(c.name for c in lesson.choices)
        self.structure: fd.Structure | None = None

    def linear(self, a: Analysis) -> None:
        st = plots.structure(a, self.adjustable)
        if st != self.structure:
            self.show(fd.block_diagram_spec(st))
            self.structure = st


VIEWS: dict[str, Callable[[ViewContext], View]] = {"block_diagram": BlockDiagramView}
PLOTS = ("block_diagram",)

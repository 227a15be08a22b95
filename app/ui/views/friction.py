"""Views of dry friction at a joint (the course's "mind potential nonlinear effects"):

    friction    the run's error against the dead band of K_p, its voltage against the break-away
                voltages, the spells the joint sticks, and the verdict (hunting, with its period)
"""
from __future__ import annotations

from typing import Callable

from app import figures
from app.experiments.joint_step import Analysis, Simulation, plots
from app.ui.views.base import PlotView, View, ViewContext


class FrictionView(PlotView):
    title = "Dry friction"
    time_axes = ("x", "x2")

    def linear(self, a: Analysis) -> None:
        self.show(figures.friction_spec(plots.friction_plot(a, None), a.exp.duration))

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self.show(figures.friction_spec(plots.friction_plot(a, s), a.exp.duration))


VIEWS: dict[str, Callable[[ViewContext], View]] = {"friction": FrictionView}
PLOTS: tuple[str, ...] = ("friction",)

"""Views of empirical tuning (course I.2.3):

    ziegler_nichols    the ultimate-gain experiment: the run's verdict and the period of its
                       oscillation, and the Ziegler–Nichols gains with the current K_p as K_u
"""
from __future__ import annotations

from typing import Callable

from app import figures
from app.experiments.joint_step import Analysis, Simulation, tuning
from app.ui.views.base import View, ViewContext


class ZieglerNicholsView(View):
    def __init__(self, ctx: ViewContext):
        with ctx.controls():
            self.folder = ctx.client.gui.add_folder("Ziegler–Nichols: the ultimate-gain experiment")
            with self.folder:
                self.md = ctx.client.gui.add_markdown("…")

    def _show(self, a: Analysis, s: Simulation | None) -> None:
        lp = a.loop
        panel = figures.ZieglerNicholsPanel(lp.Kp, lp.Ki, lp.Kd, None if s is None else s.metrics.get("verdict_text"),
                                            None if s is None else tuning.measured_period(s))
        text = figures.ziegler_nichols_markdown(panel)
        if self.md.content != text:
            self.md.content = text

    def linear(self, a: Analysis) -> None:
        self._show(a, None)

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self._show(a, s)

    def remove(self) -> None:
        self.folder.remove()


VIEWS: dict[str, Callable[[ViewContext], View]] = {"ziegler_nichols": ZieglerNicholsView}
PLOTS: tuple[str, ...] = ()

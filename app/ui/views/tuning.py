"""Views of empirical tuning (course I.2.3):

    ziegler_nichols    the ultimate-gain experiment: the run's verdict and the period of its
                       oscillation, and the Ziegler–Nichols gains with the current K_p as K_u
"""
from __future__ import annotations

from typing import Callable

from app import figures
from app.experiments.joint_step import Analysis, Simulation, tuning
from app.ui.views.base import PanelView, View, ViewContext


class ZieglerNicholsView(PanelView):
    heading = "Ziegler–Nichols: the ultimate-gain experiment"

    def text(self, a: Analysis, s: Simulation | None) -> str:
        lp = a.loop
        return figures.ziegler_nichols_markdown(figures.ZieglerNicholsPanel(
            lp.Kp, lp.Ki, lp.Kd, None if s is None else s.metrics.get("verdict_text"),
            None if s is None else tuning.measured_period(s)))

VIEWS: dict[str, Callable[[ViewContext], View]] = {"ziegler_nichols": ZieglerNicholsView}
PLOTS: tuple[str, ...] = ()

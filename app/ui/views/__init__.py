"""The views a lesson can ask for (its `views:` list), by name: each builds its GUI or scene
elements for one browser and redraws them from the page's data. No lesson-specific code here.

VIEWS: name → factory(ViewContext) → View; PLOTS: the names that go in the plot area.
"""
from __future__ import annotations

from typing import Callable

from app.ui.views import (adaptive, cartesian, core, diagram, friction, joint, pd, pid, pose, robust, task, track, tuning,
                          whole_arm)
from app.ui.views.base import PlotView, View, ViewContext

MODULES = (core, pid, pd, joint, diagram, track, tuning, friction, task, pose, whole_arm, robust, adaptive, cartesian)
VIEWS: dict[str, Callable[[ViewContext], View]] = {name: f for m in MODULES for name, f in m.VIEWS.items()}
PLOTS: tuple[str, ...] = tuple(name for m in MODULES for name in m.PLOTS)

__all__ = ["VIEWS", "PLOTS", "View", "PlotView", "ViewContext"]

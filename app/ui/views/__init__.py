"""The views a lesson can ask for (its `views:` list), by name: each builds its GUI or scene
elements for one browser and redraws them from the page's data. No lesson-specific code here.

VIEWS: name → factory(ViewContext) → View; PLOTS: the names that go in the plot area.
"""
from __future__ import annotations

from typing import Callable

from app.ui.views import core, diagram, friction, joint, pd, pid, pose, task, track, tuning
from app.ui.views import whole_arm
from app.ui.views import adaptive
from app.ui.views import robust
from app.ui.views.base import PlotView, View, ViewContext

VIEWS: dict[str, Callable[[ViewContext], View]] = {**core.VIEWS, **pid.VIEWS, **pd.VIEWS, **joint.VIEWS, **diagram.VIEWS,
                                                      **track.VIEWS, **tuning.VIEWS, **friction.VIEWS,
                                                      **task.VIEWS, **pose.VIEWS}
VIEWS.update(whole_arm.VIEWS)
VIEWS.update(adaptive.VIEWS)
VIEWS.update(robust.VIEWS)
PLOTS: tuple[str, ...] = (core.PLOTS + pid.PLOTS + pd.PLOTS + joint.PLOTS + diagram.PLOTS + track.PLOTS + tuning.PLOTS
                          + friction.PLOTS + task.PLOTS + pose.PLOTS)
PLOTS += whole_arm.PLOTS
PLOTS += adaptive.PLOTS
PLOTS += robust.PLOTS

__all__ = ["VIEWS", "PLOTS", "View", "PlotView", "ViewContext"]

"""Views of the actuated joint (course I.1): the motor models, their validity, J_eff along a
motion, the parts of d_k and the gear-ratio sweep. Generic: they draw whatever joint, robot and
motor the lesson's experiment has. Named in app/ui/views/__init__.py (VIEWS, PLOTS)."""
from __future__ import annotations

from typing import Callable

from app import figures
from app.experiments.joint_step import Analysis, Simulation, plots
from app.ui.views.base import PanelView, PlotView, View, ViewContext


class _LinearPlot(PlotView):
    """A plot of the linear analysis alone (drawn at once)."""

    build: Callable[[Analysis], dict]

    def linear(self, a: Analysis) -> None:
        self.show(type(self).build(a))



class MotorSpeedStepView(_LinearPlot):
    title = "Motor: full vs reduced"
    build = staticmethod(lambda a: figures.motor_speed_step_spec(*plots.motor_speed_step(a)))


class MotorBodeView(_LinearPlot):
    title = "Motor Bode"
    build = staticmethod(lambda a: figures.motor_bode_spec(*plots.motor_bode(a)))


class GearSweepView(_LinearPlot):
    title = "Gear ratio sweep"
    build = staticmethod(lambda a: figures.gear_sweep_spec(*plots.gear_sweep(a)))


class MotorDiagramView(_LinearPlot):
    title = "Motor diagram"
    build = staticmethod(lambda a: figures.motor_diagram_spec(a.actuator, a.exp.J_eff))


class _MotionPlot(PlotView):
    """A plot of the simulated motion (drawn when the simulation is ready)."""

    build: Callable[[Analysis, Simulation], dict]

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self.show(type(self).build(a, s))


class JEffMotionView(_MotionPlot):
    title = "J_eff along the motion"
    time_axes = ("x", "x2")
    build = staticmethod(lambda a, s: figures.j_eff_motion_spec(*plots.j_eff_motion(a, s)))


class DisturbancePartsView(_MotionPlot):
    title = "Parts of d_k"
    time_axes = ("x",)
    build = staticmethod(lambda a, s: figures.disturbance_parts_spec(plots.joint_motion(a, s)))


class MotorReadoutView(PanelView):
    """B_eff, the time constants, the poles and whether the reduced motor model holds."""

    heading = "Motor model: does the reduction hold?"

    def text(self, a: Analysis, s: Simulation | None) -> str:
        return figures.motor_readout(plots.motor_readout(a))


class JointDataView(PanelView):
    """The constants of the stepped joint, with units: what the exercises compute with."""

    heading = "Joint data"
    expanded = False         # one line until the student needs a constant

    def text(self, a: Analysis, s: Simulation | None) -> str:
        return figures.joint_data_markdown(plots.joint_data(a))


VIEWS: dict[str, Callable[[ViewContext], View]] = {
    "joint_data": JointDataView,
    "motor_speed_step": MotorSpeedStepView,
    "motor_bode": MotorBodeView,
    "motor_readout": MotorReadoutView,
    "motor_diagram": MotorDiagramView,
    "j_eff_motion": JEffMotionView,
    "disturbance_parts": DisturbancePartsView,
    "gear_sweep": GearSweepView,
}
PLOTS = ("motor_speed_step", "motor_bode", "motor_diagram", "j_eff_motion", "disturbance_parts", "gear_sweep")

"""Views of the PD law and of accuracy (course I.2.2), generic like app/ui/views/core.py:

    structure_compare  the lesson's loop and the same gains with the derivative moved
                       (error PD ↔ velocity feedback), simulated and predicted
    pole_zero          poles and zeros of Θ/Θ* for both structures, −1/T_d marked
    voltage            v(t) with ±v_max and the saturated intervals shaded
    voltage_filter     v(t) with the derivative filter τ as set over the same run with τ = 0
    routh              the Routh conditions of the characteristic polynomial, live
    actions            buttons that set sliders by a named rule (app.lessons.ACTIONS)
    error_vs_gain      ε_pos(K_p), ε_vel(K_p) of the course with simulated points
    ramp_error         ε(t) on the ramp θ* = θ̇₁ t (param rate) with the course's ε_vel

Extra simulations (the other structure, the run without the filter, the ramp) are named in
variants() and simulated with the page's own run (app.page.variants; the ramp is simulated once
for error_vs_gain and ramp_error).
"""
from __future__ import annotations

import math

from app.analysis import linear
from app import figures
from app.page import variants
from app.experiments import joint_step
from app.experiments.joint_step import Analysis, Simulation, plots, values_of
from app.experiments.joint_step.loops import ERROR_STRUCTURES, counterpart_controller
from app.ui.views.base import PanelView, PlotView, View, ViewContext


# --- extra simulations ---------------------------------------------------------------------
def extra_simulation(a: Analysis, **changes) -> Simulation:
    """The analysed experiment with some fields changed (controller, tau, reference, …),
    simulated: by the page's batch when the view named it in variants(), else here."""
    return variants.simulation_of(a, *variants.variant(a, **changes))


# --- the two structures ----------------------------------------------------------------------
class StructureCompareView(PlotView):
    title = "PD vs velocity feedback"
    time_axes = ("x", "x2")

    def __init__(self, ctx: ViewContext):
        super().__init__(ctx)
        self._last: tuple[Simulation, Simulation] | None = None

    def linear(self, a: Analysis) -> None:
        if self._last is None:
            self.show(figures.structure_compare_spec(plots.structure_compare(a, None, None)))

    def variants(self, a: Analysis) -> list:
        return [variants.variant(a, controller=counterpart_controller(a.exp.controller))]

    def simulated(self, a: Analysis, s: Simulation) -> None:
        other = counterpart_controller(a.exp.controller)
        s_other = extra_simulation(a, controller=other)
        self._last = (s, s_other)
        self.show(figures.structure_compare_spec(plots.structure_compare(a, s, s_other)))


class PoleZeroView(PlotView):
    title = "Poles & zeros"

    def linear(self, a: Analysis) -> None:
        self.show(figures.pole_zero_spec(*plots.pole_zero(a)))


# --- voltage ---------------------------------------------------------------------------------
class VoltageView(PlotView):
    title = "Voltage"
    time_axes = ("x",)

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self.show(figures.voltage_spec(plots.frame(a), a.exp.tau, plots.run(a, s)))


class FilterView(PlotView):
    """The run as set (noise, τ) over the same run with τ = 0: what the filter saves."""

    title = "Voltage · derivative filter"
    time_axes = ("x",)

    def variants(self, a: Analysis) -> list:
        return [variants.variant(a, tau=0.0)] if a.loop.structure in ERROR_STRUCTURES and a.exp.tau > 0 else []

    def simulated(self, a: Analysis, s: Simulation) -> None:
        if a.loop.structure in ERROR_STRUCTURES and a.exp.tau > 0:
            plain = extra_simulation(a, tau=0.0)
            self.show(figures.voltage_spec(plots.frame(a), a.exp.tau, plots.run(a, s), plots.run(a, plain),
                                           "without filter (τ = 0)"))
        else:
            self.show(figures.voltage_spec(plots.frame(a), a.exp.tau, plots.run(a, s)))


# --- Routh readout -------------------------------------------------------------------------
class RouthView(PanelView):
    heading = "Routh conditions: without and with L"

    def text(self, a: Analysis, s: Simulation | None) -> str:
        return figures.stability_panel(plots.stability(a))


# --- actions: buttons that set sliders -----------------------------------------------------
def _kd_for_critical_damping(a: Analysis) -> tuple[dict[str, float], str]:
    loop = a.loop
    if loop.Kp <= 0:
        return {}, "ζ = 1 needs K_p > 0."
    cd = linear.kd_for_critical_damping(a.actuator, loop.J_eff, loop.Kp)
    if cd.clamped:
        return {"Kd": 0.0}, "B_eff alone already overdamps the loop at this K_p: K_d = 0 (ζ > 1)."
    return {"Kd": cd.value}, f"K_d = {cd.value:.4g} V·s/rad gives ζ = 1 at K_p = {loop.Kp:g} V/rad."


# name → (button label, rule: analysis → (slider values, message)); app.lessons.ACTIONS names them
ACTION_RULES = {
    "kd_for_critical_damping": ("Set K_d for ζ = 1 (at this K_p)", _kd_for_critical_damping),
}


class ActionsView(View):
    def __init__(self, ctx: ViewContext):
        self._a: Analysis | None = None
        self._set = ctx.set_values          # the session's slider path: the sliders move visibly
        self.client = ctx.client
        with ctx.controls():
            self.folder = ctx.client.gui.add_folder("Actions")
            with self.folder:
                self.buttons = []
                for name in ctx.lesson.actions:
                    label, rule = ACTION_RULES[name]
                    button = ctx.client.gui.add_button(label)
                    button.on_click(self._handler(rule))
                    self.buttons.append(button)

    def _handler(self, rule):
        def on_click(event) -> None:
            if self._a is None:
                return
            values, message = rule(self._a)
            if values:
                self._set(values)
            self.client.add_notification(title="Tuned", body=message, auto_close_seconds=5.0)
        return on_click

    def linear(self, a: Analysis) -> None:
        self._a = a

    def remove(self) -> None:
        self.folder.remove()


# --- accuracy ----------------------------------------------------------------------------------
def _kp_range(ctx: ViewContext) -> tuple[float, float] | None:
    s = next((s for s in ctx.lesson.sliders if s.name == "Kp"), None)
    return None if s is None else (max(s.min, 1e-3), s.max)


class ErrorVsGainView(PlotView):
    """The course's ε_pos(K_p) (and ε_vel(K_p) on the ramp θ̇₁ = rate) at the other values as
    set; every simulated run at this setting adds its final error as a point (no extra cost
    when K_p moves: the runs are the page's own), the current one marked."""

    title = "ε against K_p"
    MAX_POINTS = 60

    def __init__(self, ctx: ViewContext, ramp: bool = True):
        super().__init__(ctx)
        self._range = _kp_range(ctx)
        self.ramp = ramp
        self._slow = ctx.simulation_is_slow
        self._drawn = False
        self._setting: tuple | None = None
        self.points_pos: dict[float, float] = {}
        self.points_vel: dict[float, float] = {}

    def _spec(self, a: Analysis, current=(None, None)) -> dict:
        kp = a.loop.Kp
        rng = self._range or (0.1 * kp, 10 * kp)
        d0r = joint_step.ramp_load(a, a.exp.rate) if self.ramp else None
        return figures.error_vs_gain_spec(plots.error_vs_gain(a, rng, d0r, sorted(self.points_pos.items()),
                                                              sorted(self.points_vel.items()), current))

    def _track(self, a: Analysis) -> None:
        setting = tuple(sorted((k, v) for k, v in values_of(a).items() if k != "Kp"))
        if setting != self._setting:
            self._setting, self.points_pos, self.points_vel = setting, {}, {}

    def linear(self, a: Analysis) -> None:
        """The curves at once only when the simulated points will take a while (or nothing is
        drawn yet): otherwise the chart is drawn once, with them (as StepResponseView does)."""
        self._track(a)
        if not self._drawn or self._slow():
            self.show(self._spec(a))
            self._drawn = True

    def variants(self, a: Analysis) -> list:
        return [variants.variant(a, reference="ramp")] if self.ramp else []

    def simulated(self, a: Analysis, s: Simulation) -> None:
        self._track(a)
        kp = a.loop.Kp
        e_pos = _final_error(s) if a.exp.reference == "step" else None
        e_vel = _final_error(extra_simulation(a, reference="ramp")) if self.ramp else None
        for pts, e in ((self.points_pos, e_pos), (self.points_vel, e_vel)):
            if e is not None and len(pts) < self.MAX_POINTS:
                pts[kp] = e
        self.show(self._spec(a, (e_pos, e_vel)))


def _final_error(s: Simulation) -> float | None:
    e = s.metrics.get("final_error") if s.metrics.get("stable", True) else None
    return e if e is not None and math.isfinite(e) else None


class RampErrorView(PlotView):
    title = "Ramp error"
    time_axes = ("x",)

    def variants(self, a: Analysis) -> list:
        return [variants.variant(a, reference="ramp")]

    def simulated(self, a: Analysis, s: Simulation) -> None:
        ramp = extra_simulation(a, reference="ramp")
        eps = joint_step.eps_vel(a)
        self.show(figures.tracking_error_spec(
            a.exp.duration, plots.run(a, ramp), eps, f"Tracking error on the ramp θ* = θ̇₁ t, θ̇₁ = {a.exp.rate:g} rad/s (motor side)"))


# the laws the ramp is run with: (name, colour, experiment changes); the PID's K_i by the default rule
RAMP_LAWS = (("velocity feedback", figures.BLUE, dict(controller="tacho")),
             ("PD on the error", figures.ORANGE, dict(controller="pd", tau=0.0)),
             ("PID (velocity feedback)", figures.GREEN, dict(controller="pid", Ki=None)))


class RampLawsView(PlotView):
    """The ramp θ* = θ̇₁ t under three laws with the same K_p, K_d: velocity feedback, the PD on
    the error (its K_d θ̇* is a feedforward) and the PID (zero ε_vel), each with its ε_vel."""

    title = "Ramp · three laws"
    time_axes = ("x",)

    def variants(self, a: Analysis) -> list:
        return [variants.variant(a, reference="ramp", **c) for _, _, c in RAMP_LAWS]

    def simulated(self, a: Analysis, s: Simulation) -> None:
        curves = []
        for name, colour, changes in RAMP_LAWS:
            run = extra_simulation(a, reference="ramp", **changes)
            curves.append((name, plots.run(a, run), joint_step.eps_vel(joint_step.analyse(run_request(a, changes))),
                           colour))
        self.show(figures.tracking_errors_spec(
            a.exp.duration, tuple(curves), f"Ramp θ* = θ̇₁ t, θ̇₁ = {a.exp.rate:g} rad/s: K_p = {a.loop.Kp:g}, "
                                           f"K_d = {a.loop.Kd:g} under three laws"))


def run_request(a: Analysis, changes: dict):
    """The experiment of a ramp law (for its analysis: the steady error of the course)."""
    return variants.variant(a, reference="ramp", **changes)[0]


class PDLeadView(PlotView):
    """The open loop with K_p alone and with the PD, and D_PD's phase lead (course I.2.2)."""

    title = "PD in frequency"

    def linear(self, a: Analysis) -> None:
        p = plots.pd_lead(a)
        self.show(figures.pd_lead_spec(p) if p is not None else figures.message_spec(
            "PD in frequency", "set K_p > 0 and K_d > 0 to see the derivative's phase lead"))


VIEWS = {
    "pd_lead": PDLeadView,
    "ramp_laws": RampLawsView,
    "structure_compare": StructureCompareView,
    "pole_zero": PoleZeroView,
    "voltage": VoltageView,
    "voltage_filter": FilterView,
    "routh": RouthView,
    "actions": ActionsView,
    "error_vs_gain": ErrorVsGainView,
    "ramp_error": RampErrorView,
}
PLOTS = ("structure_compare", "pole_zero", "voltage", "voltage_filter", "error_vs_gain", "ramp_error", "ramp_laws", "pd_lead")

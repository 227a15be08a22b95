"""Views of the PID and state-space lessons (course I.2.3–I.2.4), generic: each works on any
lesson whose experiment has the controller it needs, configured by the lesson's sliders.

    pid_forms            the loop's PID in the standard, parallel and series forms + their Bode
    antiwindup_compare   the lesson's PID simulated with each anti-windup (none, clamp, backcalc)
    symmetric_optimum    a button that tunes K_p, K_i (K_d = 0) by the symmetric optimum
    state_space_compare  the simulated step under pole placement, observer-based feedback and LQR
    pole_map             the closed-loop poles of those three designs and the observer's
    observer_factors     the observer-based step at several observer factors beside the
                         measured-state feedback (same K), for the experiment's observer model

The extra simulations run in simulated(), in the session's worker thread; they are a few
milliseconds each on short runs (the lesson keeps `duration` small).
"""
from __future__ import annotations

import functools
from dataclasses import replace

from app.experiments.joint_step import ANTIWINDUP, STATE_SPACE
from app.page import variants
from app import figures
from app.experiments.joint_step import Analysis, Simulation, plots
from app.experiments.joint_step.designs import (OBSERVER_FACTORS, designs, gap_pct, loop_models, observer_jobs, pid_forms,
                                                symmetric_optimum_of)
from app.ui.views.base import PlotView, View, ViewContext


def _needs(controllers: tuple[str, ...], view: str):
    """A view factory that refuses a lesson without the controller it needs (the class, defined
    below, is looked up by name when called)."""
    def make(ctx):
        if ctx.lesson.scenario.controller not in controllers:
            raise ValueError(f"view {view} needs a controller among {', '.join(controllers)}, "
                             f"not {ctx.lesson.scenario.controller!r}")
        return globals()[view](ctx)
    return make


PID = ("pid", "pid_error")
VIEWS = {
    "pid_forms": _needs(PID, "PidFormsView"),
    "antiwindup_compare": _needs(PID, "AntiwindupView"),
    "symmetric_optimum": _needs(PID, "SymmetricOptimumView"),
    "state_space_compare": _needs(STATE_SPACE, "StateSpaceCompareView"),
    "pole_map": _needs(STATE_SPACE, "PoleMapView"),
    "observer_factors": _needs(STATE_SPACE, "ObserverFactorsView"),
}
PLOTS = ("pid_forms", "antiwindup_compare", "state_space_compare", "pole_map", "observer_factors")



class PidFormsView(PlotView):
    title = "PID forms"

    def __init__(self, ctx: ViewContext):
        super().__init__(ctx)
        with ctx.controls():
            self.folder = ctx.client.gui.add_folder("The PID in three forms")
            with self.folder:
                self.md = ctx.client.gui.add_markdown("…")

    def linear(self, a: Analysis) -> None:
        forms = pid_forms(a)
        self.show(figures.pid_forms_spec(forms))
        text = figures.pid_forms_table(forms)
        if self.md.content != text:
            self.md.content = text

    def remove(self) -> None:
        super().remove()
        self.folder.remove()


def _same_loops(a: Analysis, **changes) -> tuple:
    """The job: the analysed experiment with fields changed that leave its loops alone (e.g. the
    anti-windup), at the same slider values."""
    return replace(a.exp, **changes), a.loops


class AntiwindupView(PlotView):
    title = "Anti-windup"
    time_axes = ("x", "x2")

    def variants(self, a: Analysis) -> list:
        return [_same_loops(a, antiwindup=kind) for kind in ANTIWINDUP if kind != a.exp.antiwindup]

    def simulated(self, a: Analysis, s: Simulation) -> None:
        runs = {kind: s if kind == a.exp.antiwindup else variants.simulation_of(a, *_same_loops(a, antiwindup=kind))
                for kind in ANTIWINDUP}
        self.show(figures.antiwindup_spec(plots.frame(a), plots.runs(a, runs), a.exp.antiwindup))


@functools.lru_cache(maxsize=4)
def _designs(a: Analysis) -> dict:
    return designs(a)


class StateSpaceCompareView(PlotView):
    title = "Three designs"
    time_axes = ("x", "x2")

    def variants(self, a: Analysis) -> list:
        return [(d.exp, d.loops) for kind, d in _designs(a).items() if kind != a.exp.controller]

    def simulated(self, a: Analysis, s: Simulation) -> None:
        ds = _designs(a)
        runs = {kind: s if kind == a.exp.controller else variants.simulation_of(a, d.exp, d.loops)
                for kind, d in ds.items()}
        self.show(figures.state_space_spec(plots.frame(a), plots.runs(a, runs), a.exp.controller))


class PoleMapView(PlotView):
    title = "Pole map"

    def linear(self, a: Analysis) -> None:
        self.show(figures.pole_map_spec(plots.pole_map(_designs(a))))


def _factors(a: Analysis) -> tuple[float, ...]:
    return tuple(sorted(set(OBSERVER_FACTORS) | {float(a.exp.obs_factor)}))


class ObserverFactorsView(PlotView):
    title = "Observer poles"
    time_axes = ("x", "x2")

    def variants(self, a: Analysis) -> list:
        return observer_jobs(a, _factors(a))

    def simulated(self, a: Analysis, s: Simulation) -> None:
        jobs = observer_jobs(a, _factors(a))
        sims = [variants.simulation_of(a, e, lp) for e, lp in jobs]
        keys = ["sf"] + [f"{f:g}" for f in _factors(a)]
        runs = plots.runs(a, dict(zip(keys, sims)))
        sf = sims[0]
        gaps = {k: gap_pct(sf.theta, x.theta, a.exp.step) if sf.metrics["stable"] and x.metrics["stable"] else None
                for k, x in zip(keys[1:], sims[1:])}
        self.show(figures.observer_factors_spec(plots.frame(a), runs, gaps, a.exp.observer_model,
                                                f"{a.exp.obs_factor:g}"))


class SymmetricOptimumView(View):
    """A number a > 1 and a button: K_p, K_i of the symmetric-optimum PI on the current joint
    model (K_d = 0) are written to the sliders, which recomputes the page."""

    def __init__(self, ctx: ViewContext):
        self.ctx = ctx
        self._a: Analysis | None = None
        gui = ctx.client.gui
        with ctx.controls():
            self.folder = gui.add_folder("Tuning: symmetric optimum")
            with self.folder:
                self.factor = gui.add_number("a (ω_c = 1/(a T_1))", initial_value=2.0, min=1.05, max=10.0, step=0.05)
                self.button = gui.add_button("Set K_p, K_i by the symmetric optimum")
                self.md = gui.add_markdown("…")

        @self.button.on_click
        def _(event) -> None:
            try:
                self.apply()
            except Exception as exc:  # tell this browser, never break the session
                ctx.client.add_notification(title="Error", body=str(exc), color="red", auto_close_seconds=8.0)

        @self.factor.on_update
        def _(event) -> None:
            if self._a is not None:
                self._show(self._a)

    def apply(self) -> None:
        if self._a is None:
            return
        so = symmetric_optimum_of(self._a, float(self.factor.value))
        names = {s.name for s in self.ctx.lesson.sliders}
        values = {"Kp": so.parallel.Kp, "Ki": so.parallel.Ki}
        if "Kd" in names:
            values["Kd"] = 0.0
        missing = [n for n in values if n not in names]
        if missing:
            raise ValueError(f"this lesson has no slider for {', '.join(missing)}")
        self.ctx.set_values(values)

    def _show(self, a: Analysis) -> None:
        try:
            text = figures.symmetric_optimum_text(symmetric_optimum_of(a, float(self.factor.value)), loop_models(a))
        except ValueError as exc:
            text = str(exc)
        if self.md.content != text:
            self.md.content = text

    def linear(self, a: Analysis) -> None:
        self._a = a
        self._show(a)

    def remove(self) -> None:
        self.folder.remove()

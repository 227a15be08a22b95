"""Views of a motion tracked by the whole arm (joint-track, course I.3): the tracking error under
the controllers the lesson compares, the parts of ξ₂ along the motion, the look-up table's error
and the table of the runs. Named in app/ui/views/__init__.py (VIEWS, PLOTS).

The controllers compared are the options of the lesson's `controller` choice (else PD, PD + ξ₁
and PD + ξ₁ + ξ₂); each runs with the page's other values (payload, table, T_move, …), the page's
own controller drawn bold."""
from __future__ import annotations

from typing import Callable

import numpy as np

from app.experiments.joint_track import Analysis, Simulation
from app.experiments.joint_track.own_gains import OWN_GAINS
from app.experiments.joint_track.parts import table_errors, xi2_parts
from app.experiments.joint_track.simulate import motion
from app.figures import tracking as ft
from app.figures.common import BLUE, GREY, ORANGE, fmt
from app.page import variants
from app.ui.views.base import PlotView, View, ViewContext

COMPARED = ("pd", "feedforward", "computed-torque")
STYLE = {"pd": ("PD alone", ORANGE), "pid": ("PID alone", GREY), "feedforward": ("PD + ξ₁", ft.PURPLE),
         "computed-torque": ("PD + ξ₁ + ξ₂", BLUE), "pd-gravity": ("PD + ĝ(q)", ft.GREEN),
         "feedback-linearization": ("feedback linearization", BLUE), "sliding-mode": ("sliding mode", ft.GREEN),
         "adaptive-slotine-li": ("Slotine–Li adaptive", BLUE), "adaptive-rls": ("RLS + computed torque", ft.PURPLE),
         "gain-scheduled": ("gain-scheduled PD", BLUE)}


def run_name(exp) -> str:
    name = STYLE[exp.controller][0]
    if exp.controller == "computed-torque":
        if exp.gravity_only:
            name = "PD + ξ₁ + ξ₂ (gravity only)"
        elif exp.lut:
            name += f" (table, N = {exp.lut})"
    return name


def compared(ctx: ViewContext) -> tuple[str, ...]:
    choice = next((c for c in ctx.lesson.choices if c.name == "controller"), None)
    return tuple(choice.options) if choice else COMPARED


class _Comparison:
    """The runs of every compared controller at the page's values: the page's own, the others
    as variants."""

    def __init__(self, ctx: ViewContext):
        self.controllers = compared(ctx)
        self.joints = ctx.lesson.scenario.shown_joints

    def variants(self, a: Analysis) -> list:
        """The other controllers at the page's values; a law that sets its own gains (OWN_GAINS)
        neither lends its K_p, K_d to a PD nor takes a PD's: those are designed again."""
        out = []
        for c in self.controllers:
            if c != a.exp.controller:
                own = c in OWN_GAINS or a.exp.controller in OWN_GAINS
                out.append(variants.variant(a, controller=c, **(dict(Kp=None, Kd=None, Ki=None) if own else {})))
        return out

    def runs(self, a: Analysis, s: Simulation) -> list[tuple[object, Simulation, bool]]:
        """(request, simulation, is the page's own run), the page's own last (drawn on top)."""
        out = [(job[0], variants.simulation_of(a, *job), False) for job in self.variants(a)]
        return out + [(a.exp, s, True)]

    def columns(self) -> list[int]:
        return [k - 1 for k in self.joints]


class TrackingErrorView(_Comparison, PlotView):
    title = "Tracking error"

    def __init__(self, ctx: ViewContext):
        _Comparison.__init__(self, ctx)
        self.time_axes = tuple("x" if i == 0 else f"x{i + 1}" for i in range(len(self.joints)))
        PlotView.__init__(self, ctx)

    def simulated(self, a: Analysis, s: Simulation) -> None:
        cols = self.columns()
        runs = []
        for exp, sim, own in self.runs(a, s):
            res = sim.result
            runs.append(ft.Run(run_name(exp) + (" · this page" if own else ""), res.t, res.error[:, cols],
                               color=STYLE[exp.controller][1], width=3.0 if own else 1.6,
                               dash="solid" if own else "dash", stable=bool(res.stable), reason=res.reason))
        self.show(ft.tracking_error_spec(runs, self.joints, float(s.t[-1]) if len(s.t) else 1.0))


class Xi2PartsView(PlotView):
    title = "Parts of ξ₂"

    def __init__(self, ctx: ViewContext):
        self.joints = ctx.lesson.scenario.shown_joints
        self.time_axes = tuple("x" if i == 0 else f"x{i + 1}" for i in range(len(self.joints)))
        super().__init__(ctx)

    def linear(self, a: Analysis) -> None:
        p = xi2_parts(a.exp)
        cols = [k - 1 for k in self.joints]
        volts = a.exp.mode == "voltage"
        scale = p.volts_per_nm[cols] if volts else np.ones(len(cols))
        parts = {name: y[:, cols] * scale for name, y in p.parts.items()}
        self.show(ft.xi2_parts_spec(p.t, parts, self.joints, motion(a.exp)[1], unit="V" if volts else "N·m"))


class TableErrorView(PlotView):
    title = "Look-up table"

    def linear(self, a: Analysis) -> None:
        te = table_errors(a.exp)
        exp = a.exp
        n = exp.lut if exp.controller == "computed-torque" and exp.lut and not exp.gravity_only else None
        current = None if n is None else float(table_errors(exp, (n,)).worst[0])
        self.show(ft.table_error_spec(te.sizes, te.worst, n, current))


class TrackReadoutView(_Comparison, View):
    """The runs side by side (errors of the shown joints, peak voltage, the controller's cost per
    step) and the inertia ξ₁ assumes."""

    def __init__(self, ctx: ViewContext):
        _Comparison.__init__(self, ctx)
        with ctx.controls():
            self.folder = ctx.client.gui.add_folder("Readout: the runs compared")
            with self.folder:
                self.md = ctx.client.gui.add_markdown("…")

    def _set(self, text: str) -> None:
        if self.md.content != text:
            self.md.content = text

    def _inertia(self, a: Analysis) -> str:
        cols = self.columns()
        used = a.exp.ff_j_scale * a.j_eff_mean
        parts = [f"joint {k}: {fmt(used[c])} (pose: {fmt(a.j_eff_start[c])})" for k, c in zip(self.joints, cols)]
        return ("J_eff that ξ₁ uses = scale × mean over the joint ranges, kg·m² motor side — "
                + "; ".join(parts) + ". In brackets: J_m + r² d_kk(q) at the start pose.")

    def _gains(self, a: Analysis) -> str:
        exp, cols = a.exp, self.columns()
        volts = exp.mode == "voltage"
        unit = ("V/rad", "V·s/rad") if volts else ("N·m/rad", "N·m·s/rad")
        out = []
        for k, c in zip(self.joints, cols):
            act = exp.robot.actuators[c]
            line = f"joint {k}: K_p = {fmt(exp.Kp[c])} {unit[0]}, K_d = {fmt(exp.Kd[c])} {unit[1]}"
            if volts:
                line += f", R B_eff/K_m = {fmt(act.R * act.B_eff / act.Km)} V·s/rad"
            out.append(line)
        return "Gains (ζ = 1 on the worst-case J_eff): " + "; ".join(out) + "."

    def linear(self, a: Analysis) -> None:
        self._set("… simulating\n\n" + self._gains(a) + "\n\n" + self._inertia(a))

    def simulated(self, a: Analysis, s: Simulation) -> None:
        cols = self.columns()
        rows = []
        for exp, sim, own in self.runs(a, s):
            m = sim.metrics
            rows.append(ft.TableRow(run_name(exp) + (" (this page)" if own else ""),
                                    tuple(m["max_error"][c] for c in cols), tuple(m["final_error"][c] for c in cols),
                                    max(m["peak_voltage"]) if "peak_voltage" in m else None, sim.us_per_step,
                                    bool(m["stable"]), bool(m["saturated"])))
        self._set(ft.tracking_table(rows, self.joints) + "\n\n" + self._gains(a) + "\n\n" + self._inertia(a) +
                  "\n\nµs / step: the controller's own wall-clock time per control step on this server.")

    def remove(self) -> None:
        self.folder.remove()


VIEWS: dict[str, Callable[[ViewContext], View]] = {
    "tracking_error": TrackingErrorView,
    "xi2_parts": Xi2PartsView,
    "table_error": TableErrorView,
    "track_readout": TrackReadoutView,
}
PLOTS = ("tracking_error", "xi2_parts", "table_error")

"""Views of an adaptive law's run (joint-track with adaptive-slotine-li or adaptive-rls, torque
mode, course I.4.4): the estimate of the base parameters against the arm's values along the run,
the tracking error's envelope per second beside the same law without adaptation, and a readout
of the final estimates. Named in app/ui/views/__init__.py (VIEWS, PLOTS).

The law without adaptation: Slotine–Li at Γ = 0 (its fixed nominal model, the same Λ and K_D);
for RLS, feedback linearization at the same ω_n and ζ, which is the RLS law with its estimate
held at the nominal model's â₀."""
from __future__ import annotations

from typing import Callable

import numpy as np

from app.experiments.joint_track import Analysis, Simulation
from app.experiments.joint_track.adaptive_quantities import last_second_error, relative_estimate_error, torque_limits
from app.experiments.joint_track.spec import ADAPTIVE
from app.figures import adaptive as fa
from app.figures.common import BLUE, ORANGE, fmt, message_spec
from app.page import variants
from app.ui.views.base import PanelView, PlotView, View, ViewContext

LAW_NAMES = {"adaptive-slotine-li": "Slotine–Li", "adaptive-rls": "RLS + computed torque"}
NOT_ADAPTIVE = "the estimates belong to adaptive-slotine-li or adaptive-rls"


def fixed_counterpart(a: Analysis):
    """The job of the same law without adaptation (module docstring), or None."""
    if a.exp.controller == "adaptive-slotine-li":
        return variants.variant(a, gamma=0.0)
    if a.exp.controller == "adaptive-rls":
        return variants.variant(a, controller="feedback-linearization")
    return None


def fixed_name(exp) -> str:
    return ("Slotine–Li with γ = 0 (the nominal model, fixed)" if exp.controller == "adaptive-slotine-li"
            else "feedback linearization on the nominal model (RLS held at â₀)")


def own_name(exp) -> str:
    law = LAW_NAMES.get(exp.controller, exp.controller)
    return f"{law}, γ = {fmt(exp.gamma)} · this page" if exp.controller == "adaptive-slotine-li" else \
        f"{law} · this page"


class _WithCounterpart:
    def variants(self, a: Analysis) -> list:
        job = fixed_counterpart(a)
        return [] if job is None else [job]

    @staticmethod
    def counterpart(a: Analysis) -> Simulation | None:
        job = fixed_counterpart(a)
        return None if job is None else variants.simulation_of(a, *job)


class EstimatesView(PlotView):
    title = "Estimates"
    time_axes = ("x", "x2")

    def simulated(self, a: Analysis, s: Simulation) -> None:
        est = s.metrics.get("estimates")
        if a.exp.controller not in ADAPTIVE or not est:
            self.show(message_spec("The estimate against the arm's values", f"no estimate: {NOT_ADAPTIVE}"))
            return
        h = est["history"]
        self.show(fa.estimates_spec(h["t"], np.asarray(h["values"], float).reshape(len(h["t"]), -1),
                                    est["true"], est["initial"], est["names"], LAW_NAMES[a.exp.controller]))


class EnvelopeView(_WithCounterpart, PlotView):
    title = "Error per second"

    def __init__(self, ctx: ViewContext):
        self.joints = ctx.lesson.scenario.shown_joints
        super().__init__(ctx)

    def simulated(self, a: Analysis, s: Simulation) -> None:
        cols = [k - 1 for k in self.joints]
        runs = []
        other = self.counterpart(a)
        if other is not None:
            runs.append(fa.EnvelopeRun(fixed_name(a.exp), np.asarray(other.metrics["error_envelope"])[:, cols],
                                       color=ORANGE, own=False, stable=bool(other.metrics["stable"])))
        runs.append(fa.EnvelopeRun(own_name(a.exp), np.asarray(s.metrics["error_envelope"])[:, cols], color=BLUE,
                                   stable=bool(s.metrics["stable"])))
        self.show(fa.envelope_spec(runs, self.joints))


class AdaptiveReadoutView(_WithCounterpart, PanelView):
    """The law's gains, the estimates table, the estimate error, the last second's tracking error
    beside the law without adaptation, the peak torques against the drives' limits."""

    heading = "Readout: the estimates"

    def _gains(self, a: Analysis) -> str:
        exp = a.exp
        if exp.controller == "adaptive-slotine-li":
            return (f"Λ = {', '.join(fmt(x) for x in exp.lam)} 1/s, K_D = {', '.join(fmt(x) for x in exp.Kd)} "
                    f"N·m·s/rad, Γ = γ M⁻¹ with γ = {fmt(exp.gamma)} 1/s.")
        if exp.controller == "adaptive-rls":
            return (f"ω_n = {', '.join(fmt(x) for x in exp.wn)} rad/s, ζ = {', '.join(fmt(x) for x in exp.zeta)}, "
                    f"forgetting factor {fmt(exp.forgetting)}.")
        return ""

    def text(self, a: Analysis, s: Simulation | None) -> str:
        if a.exp.controller not in ADAPTIVE:
            return f"No estimate: {NOT_ADAPTIVE}."
        head = f"{LAW_NAMES[a.exp.controller]}: {self._gains(a)}"
        if s is None:
            return head + "\n\n… simulating"
        m = s.metrics
        if not m.get("stable", True):
            return head + f"\n\nThe run is unstable: {s.result.reason or 'it diverges'}."
        est = m["estimates"]
        rel = relative_estimate_error(*(np.asarray(est[k], float) for k in ("true", "initial", "final")))
        lines = [head, fa.estimates_table(est["names"], est["true"], est["initial"], est["final"]),
                 "Estimate error at the end, ‖â − β‖/‖â₀ − β‖: " + ("— (â₀ = β)" if rel is None else fmt(rel)) + "."]
        own = last_second_error(m)
        other = self.counterpart(a)
        fixed = None if other is None else last_second_error(other.metrics)
        lines.append(f"Largest |e| over the last second: {fmt(None if own is None else 1000 * own)} mrad; "
                     f"without adaptation ({fixed_name(a.exp)}): {fmt(None if fixed is None else 1000 * fixed)} mrad.")
        lim = torque_limits(a.exp.robot)
        peaks = "; ".join(f"joint {k + 1}: {fmt(p)} / {fmt(L)}" for k, (p, L) in enumerate(zip(m["peak_torque"], lim)))
        lines.append(f"Peak \\|τ\\| / limit [N·m]: {peaks}." + saturation(s))
        return "\n\n".join(lines)


def saturation(s: Simulation) -> str:
    """Which drives saturated and over which span of the run, or nothing."""
    sat = np.asarray(s.result.saturated, bool)
    out = []
    for k in range(sat.shape[1]):
        if sat[:, k].any():
            t = s.result.t[sat[:, k]]
            out.append(f"joint {k + 1}'s drive is at its limit for {fmt(1000 * sat[:, k].sum() * float(s.result.t[1] - s.result.t[0]))} ms "
                       f"between t = {fmt(float(t[0]))} and {fmt(float(t[-1]))} s")
    return (" " + "; ".join(out).capitalize() + ".") if out else " No drive saturates."


VIEWS: dict[str, Callable[[ViewContext], View]] = {
    "estimates": EstimatesView,
    "error_envelope": EnvelopeView,
    "adaptive_readout": AdaptiveReadoutView,
}
PLOTS = ("estimates", "error_envelope")

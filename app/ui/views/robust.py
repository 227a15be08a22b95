"""Views of the multivariable laws on the whole arm (joint-track, course I.4.2–I.4.3): the error
against the linear dynamics feedback linearization promises, the sliding surface with its layer,
the joint torques of the runs compared, a gain-scheduled joint's loop along the motion, and a readout of what each law promised and did. Named in
app/ui/views/__init__.py (VIEWS, PLOTS)."""
from __future__ import annotations

from typing import Callable

import numpy as np

from app.analysis.error_dynamics import error_overshoot, second_order_error
from app.experiments.joint_track import Analysis, Simulation
from app.experiments.joint_track.chattering import surface
from app.experiments.joint_track.own_gains import dkk_range, switching_parts
from app.experiments.joint_track.trajectory import motion
from app.experiments.joint_track.scheduling import loop_along
from app.figures import robust as fr
from app.figures.common import fmt, message_spec
from app.ui.views.base import PlotView, View, ViewContext
from app.ui.views.track import STYLE, _Comparison, run_name


def _time_axes(n: int) -> tuple[str, ...]:
    return tuple("x" if i == 0 else f"x{i + 1}" for i in range(n))


class _JointRows(PlotView):
    """A chart with one row per shown joint, sharing the time axis."""

    def __init__(self, ctx: ViewContext):
        self.joints = ctx.lesson.scenario.shown_joints
        self.time_axes = _time_axes(len(self.joints))
        super().__init__(ctx)


class PredictionView(_JointRows):
    """Feedback linearization's promise, e(t) from e(0) with ė(0) = 0, over the simulated error."""

    title = "Error vs prediction"

    def simulated(self, a: Analysis, s: Simulation) -> None:
        exp, res = a.exp, s.result
        if exp.controller != "feedback-linearization":
            self.show(message_spec("Error against the linear error dynamics",
                                   "the prediction belongs to feedback linearization: choose it to see it"))
            return
        cols = [k - 1 for k in self.joints]
        e0 = res.error[0, cols]
        pred = second_order_error(res.t, e0, np.asarray(exp.wn)[cols], np.asarray(exp.zeta)[cols])
        self.show(fr.prediction_spec(res.t, res.error[:, cols], pred, self.joints, float(res.t[-1]), e0,
                                     bool(res.stable), res.reason))


class SurfaceView(_JointRows):
    title = "Sliding surface"

    def simulated(self, a: Analysis, s: Simulation) -> None:
        exp, res = a.exp, s.result
        if exp.controller != "sliding-mode":
            self.show(message_spec("Sliding surface", "s = ė + Λe belongs to sliding mode: choose it to see it"))
            return
        cols = [k - 1 for k in self.joints]
        sv = surface(res, motion(exp)[0], np.asarray(exp.lam, float))
        self.show(fr.surface_spec(res.t, sv[:, cols], np.asarray(exp.phi)[cols], self.joints, float(res.t[-1])))


class ScheduledLoopView(PlotView):
    """The scenario's joint: J_eff along q*(t) and its loop's ω_n, ζ under both gain choices."""

    title = "Loop along the motion"
    time_axes = ("x", "x2", "x3")

    def __init__(self, ctx: ViewContext):
        self.joint = ctx.lesson.scenario.joint
        super().__init__(ctx)

    def linear(self, a: Analysis) -> None:
        exp = a.exp
        if exp.controller != "gain-scheduled":
            self.show(message_spec("Joint loop along the motion", "choose the gain-scheduled PD to see its loop"))
            return
        L, c = loop_along(exp), self.joint - 1
        page = "scheduled" if exp.schedule else "fixed"
        self.show(fr.scheduled_loop_spec(L.t, L.J_eff[:, c], {k: v[:, c] for k, v in L.wn.items()},
                                         {k: v[:, c] for k, v in L.zeta.items()}, self.joint,
                                         (float(exp.wn[c]), float(exp.zeta[c])), page))


class TorqueView(_Comparison, PlotView):
    title = "Joint torques"

    def __init__(self, ctx: ViewContext):
        _Comparison.__init__(self, ctx)
        self.time_axes = _time_axes(len(self.joints))
        PlotView.__init__(self, ctx)

    def simulated(self, a: Analysis, s: Simulation) -> None:
        cols = self.columns()
        runs = [(run_name(exp) + (" · this page" if own else ""), sim.result.t, sim.result.tau[:, cols],
                 STYLE[exp.controller][1], own) for exp, sim, own in self.runs(a, s)]
        self.show(fr.torque_spec(runs, self.joints, float(s.t[-1]) if len(s.t) else 1.0))


def _per_joint(values, cols, scale: float = 1.0) -> str:
    return " / ".join(fmt(None if values is None or values[c] is None else scale * values[c]) for c in cols)


class RobustReadoutView(_Comparison, View):
    """Per run: the shown joints' largest error, how often the command turns back and its total
    variation per second; for the page's law, what it promised."""

    def __init__(self, ctx: ViewContext):
        _Comparison.__init__(self, ctx)
        with ctx.controls():
            self.folder = ctx.client.gui.add_folder("Readout: what each law did")
            with self.folder:
                self.md = ctx.client.gui.add_markdown("…")

    def _set(self, text: str) -> None:
        if self.md.content != text:
            self.md.content = text

    def _promise(self, a: Analysis, m: dict | None) -> str:
        exp, cols = a.exp, self.columns()
        joints = ", ".join(str(k) for k in self.joints)
        if exp.controller == "feedback-linearization":
            wn, zeta = np.asarray(exp.wn), np.asarray(exp.zeta)
            return (f"Outer loop (joints {joints}): ω_n = {_per_joint(wn, cols)} rad/s, ζ = {_per_joint(zeta, cols)}, "
                    f"so K_p = ω_n² = {_per_joint(wn**2, cols)} 1/s² and K_d = 2ζω_n = "
                    f"{_per_joint(2 * zeta * wn, cols)} 1/s; from e(0) with the exact model the error swings past "
                    f"zero by {' / '.join(fmt(100 * error_overshoot(float(zeta[c]))) for c in cols)} % of e(0).")
        if exp.controller == "sliding-mode":
            lam, phi, K = (np.asarray(x, float) for x in (exp.lam, exp.phi, exp.K))
            text = (f"Surface s = ė + Λe with Λ = {_per_joint(lam, cols)} 1/s; on it the error decays like "
                    f"e^(−Λt). Layer φ = {_per_joint(phi, cols)} rad/s ("
                    + ("0: sign(s), no layer" if np.all(phi[cols] == 0) else
                       f"bound on |e| once inside: φ/Λ = {_per_joint(phi / lam, cols, 1000)} mrad") + "). "
                    f"Switching gain K = {_per_joint(K, cols)} N·m")
            g_max, d_max = switching_parts(exp)
            text += (f" (bound·max|ĝ_k| + η max d̂_kk with bound = {fmt(exp.bound)}, max|ĝ_k| = "
                     f"{_per_joint(g_max, cols)} N·m, η = {fmt(exp.eta)} rad/s², max d̂_kk = "
                     f"{_per_joint(d_max, cols)} kg·m²)")
            if np.all(phi[cols] > 0):
                d_min = dkk_range(exp)[0]
                text += (f"; layer gain per sample T K/(φ d̂_kk), at the smallest d̂_kk of the motion = "
                         f"{_per_joint(exp.period * K / (phi * d_min), cols)} "
                         f"(above about 2 the sampled law chatters inside the layer)")
            if m and m.get("K_needed"):
                text += (f"; the reaching condition needs K ≥ "
                         f"{_per_joint(m['K_needed'], cols)} N·m against what the model missed on this run "
                         f"(largest |Δ| = {_per_joint(m['model_error'], cols)} N·m)")
                after = m.get("error_after_reach")
                if after and any(after[c] is not None for c in cols):
                    text += f"; largest |e| once inside the layer: {_per_joint(after, cols, 1000)} mrad"
            return text + "."
        if exp.controller == "gain-scheduled":
            L = loop_along(exp)
            name = "scheduled" if exp.schedule else "fixed"
            wn, zeta = L.wn[name], L.zeta[name]
            how = ("K_p and K_d follow J_eff(q) at the measured q" if exp.schedule else
                   "K_p and K_d fixed where J_eff is largest (the worst case over the joint ranges)")
            return (f"Gain-scheduled PD, {how}: design ω_n = {_per_joint(np.asarray(exp.wn), cols)} rad/s, "
                    f"ζ = {_per_joint(np.asarray(exp.zeta), cols)}. Along q*(t), J_eff runs "
                    + "; ".join(f"joint {k}: {fmt(L.J_eff[:, c].min())} … {fmt(L.J_eff[:, c].max())} kg·m²"
                                for k, c in zip(self.joints, cols))
                    + ", and the loop's ω_n " + "; ".join(f"{fmt(wn[:, c].min())} … {fmt(wn[:, c].max())} rad/s"
                                                          for c in cols)
                    + ", ζ " + "; ".join(f"{fmt(zeta[:, c].min())} … {fmt(zeta[:, c].max())}" for c in cols) + ".")
        return ""

    def linear(self, a: Analysis) -> None:
        self._set("… simulating\n\n" + self._promise(a, None))

    def simulated(self, a: Analysis, s: Simulation) -> None:
        cols = self.columns()
        u, unit = ("τ", "N·m/s") if a.exp.mode == "torque" else ("v", "V/s")
        head = (["run"] + [f"max \\|e{k}\\| [mrad]" for k in self.joints] + [f"turns/s {u}{k}" for k in self.joints]
                + [f"Σ\\|Δ{u}{k}\\|/s [{unit}]" for k in self.joints])
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for exp, sim, own in self.runs(a, s):
            m = sim.metrics
            if not m["stable"]:
                cells = ["unstable"] * (3 * len(cols))
            else:
                cells = ([fmt(1000 * m["max_error"][c]) for c in cols] + [fmt(m["sign_changes"][c]) for c in cols]
                         + [fmt(m["control_tv"][c]) for c in cols])
            lines.append("| " + " | ".join([run_name(exp) + (" (this page)" if own else ""), *cells]) + " |")
        self._set("\n".join(lines) + "\n\n" + self._promise(a, s.metrics) +
                  f"\n\nturns/s: how often per second the command {u} turns back (its increments change sign).")

    def remove(self) -> None:
        self.folder.remove()


VIEWS: dict[str, Callable[[ViewContext], View]] = {
    "error_prediction": PredictionView,
    "sliding_surface": SurfaceView,
    "joint_torque": TorqueView,
    "scheduled_loop": ScheduledLoopView,
    "robust_readout": RobustReadoutView,
}
PLOTS = ("error_prediction", "sliding_surface", "joint_torque", "scheduled_loop")

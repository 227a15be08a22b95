"""Views of the PD on the whole arm (joint-track with pd or pd-gravity, torque mode, course I.4.1):
the Lyapunov function over the hold, the rest error against K_p with the run's end marked, and a
readout of the rest point, gravity and V. Named in app/ui/views/__init__.py (VIEWS, PLOTS)."""
from __future__ import annotations

from typing import Callable

import numpy as np

from app.experiments.joint_track import Analysis, Simulation
from app.experiments.joint_track.lyapunov import hold_lyapunov, holds_lyapunov
from app.experiments.joint_track.rest import compensated, has_rest_point, plant_of, rest_error, rest_error_sweep
from app.figures import whole_arm as fw
from app.figures.common import fmt, message_spec
from app.ui.views.base import PanelView, PlotView, View, ViewContext


class LyapunovView(PlotView):
    title = "Lyapunov function V"
    time_axes = ("x",)

    def simulated(self, a: Analysis, s: Simulation) -> None:
        res = s.result
        if not holds_lyapunov(a.exp, res):
            why = "the run is unstable" if not res.stable else "V is defined for pd or pd-gravity in torque mode"
            self.show(message_spec("Lyapunov function while q* holds", f"no V to draw: {why}"))
            return
        h = hold_lyapunov(a.exp, res, plant_of(a.exp), a.loops)
        if h is None:
            self.show(message_spec("Lyapunov function while q* holds", "the hold is too short to draw V"))
            return
        base = h.V_rest if h.V_rest is not None else float(np.min(h.V))
        self.show(fw.lyapunov_spec(h.t, h.V - base, h.kinetic, h.rise, float(h.V[0]), h.V_rest is not None))


def _kp_range(ctx: ViewContext) -> tuple[float, float] | None:
    s = next((s for s in ctx.lesson.sliders if s.name == "Kp"), None)
    return None if s is None else (max(s.min, 1e-3), s.max)


class RestErrorView(PlotView):
    """The fixed point of both laws over the K_p slider's range at the page's other values, drawn
    at once; the run's final error added when it is simulated."""

    title = "Rest error vs K_p"

    def __init__(self, ctx: ViewContext):
        super().__init__(ctx)
        self.joints = ctx.lesson.scenario.shown_joints
        self._range = _kp_range(ctx)
        self._sweep = None

    def _spec(self, a: Analysis, simulated=None) -> dict:
        kp = float(a.exp.Kp[0])
        if self._sweep is None or self._sweep[0] != (a.exp, self._range):
            self._sweep = ((a.exp, self._range), rest_error_sweep(a.exp, self._range or (0.1 * kp, 10 * kp)))
        sw = self._sweep[1]
        return fw.rest_error_spec(sw.kp, sw.pd, sw.pd_gravity, self.joints, kp, simulated)

    def linear(self, a: Analysis) -> None:
        if not has_rest_point(a.exp, "pd"):
            self.show(message_spec("Rest error against K_p", "the rest point is defined in torque mode after a quintic"))
            return
        self.show(self._spec(a))

    def simulated(self, a: Analysis, s: Simulation) -> None:
        if not has_rest_point(a.exp, "pd"):
            return
        stable = bool(s.result.stable)
        final = np.asarray(s.metrics["final_error"], float) if stable and has_rest_point(a.exp) else None
        self.show(self._spec(a, final))


def _row(values, unit_scale: float = 1.0) -> str:
    return " | ".join(fmt(unit_scale * float(v)) for v in values)


class RestReadoutView(PanelView):
    """Per shown joint: the gains and the motors' viscous friction, the gravity of the arm and of
    the model at q*, the predicted rest error beside the simulated end; V over the hold."""

    heading = "Readout: rest point and V"

    def __init__(self, ctx: ViewContext):
        self.joints = ctx.lesson.scenario.shown_joints
        super().__init__(ctx)

    def text(self, a: Analysis, s: Simulation | None) -> str:
        exp, cols = a.exp, [k - 1 for k in self.joints]
        q_star = np.asarray(exp.q_to, float)
        acts = exp.robot.actuators
        plant, hat = plant_of(exp), compensated(exp)
        g = plant.gravity(q_star)
        g_hat = hat.gravity(q_star) if hat is not None else np.zeros_like(g)
        eps = rest_error(exp)
        head = "| joint | " + " | ".join(str(k) for k in self.joints) + " |\n|---|" + "---|" * len(cols)
        rows = [f"| K_p [N·m/rad] | {_row([exp.Kp[c] for c in cols])} |",
                f"| K_d [N·m·s/rad] | {_row([exp.Kd[c] for c in cols])} |",
                f"| B = B_m/r² [N·m·s/rad] | {_row([acts[c].link_viscous for c in cols])} |",
                f"| g(q*) of the arm [N·m] | {_row(g[cols])} |",
                f"| ĝ(q*) the law adds [N·m] | {_row(g_hat[cols])} |",
                "| ε predicted [mrad] | " + (_row(eps[cols], 1000) if eps is not None else
                                             " | ".join("—" for _ in cols)) + " |"]
        lines = [f"q* = ({', '.join(fmt(x) for x in q_star)}) rad, held from t = T_move = {fmt(exp.T_move)} s "
                 f"to {fmt(exp.T_move + exp.duration)} s.", head + "\n" + "\n".join(rows)]
        if s is None:
            return "\n\n".join(lines + ["… simulating"])
        m = s.metrics
        if not m.get("stable", True):
            return "\n\n".join(lines + [f"The run is unstable: {s.result.reason or 'it diverges'}."])
        lim = [act.Km * act.v_max / (act.R * act.r) for act in acts]
        lines[1] += (f"\n| e = q* − q at the end [mrad] | {_row([m['final_error'][c] for c in cols], 1000)} |"
                     f"\n| peak \\|τ\\| / limit [N·m] | "
                     + " | ".join(f"{fmt(m['peak_torque'][c])} / {fmt(lim[c])}" for c in cols) + " |")
        if "V_increase" in m:
            lines.append(f"V over the hold: {fmt(m['V_hold_start'])} J at its start, {fmt(m['V_end'])} J at the end; "
                         f"largest rise {fw.rise_text(m['V_increase'], m['V_hold_start'])}.")
        return "\n\n".join(lines)


VIEWS: dict[str, Callable[[ViewContext], View]] = {
    "lyapunov_hold": LyapunovView,
    "rest_error_kp": RestErrorView,
    "rest_readout": RestReadoutView,
}
PLOTS = ("lyapunov_hold", "rest_error_kp")

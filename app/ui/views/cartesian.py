"""Views of the feedback schemes in x (task-track, course II.2.2–II.2.3) and of the contact preview:
the schemes the lesson compares on the page's path, the tip's response to a small step in two
poses, the operational-space inertia along q*(t), the error against the model's period, the
contact force, and a readout of what each scheme promised and did. Named in
app/ui/views/__init__.py (VIEWS, PLOTS)."""
from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

from app.experiments.task_track import Analysis, Simulation, resolve
from app.experiments.task_track import predictions as pr
from app.experiments.task_track.cost import step_costs
from app.experiments.task_track.simulate import tip
from app.figures import cartesian as fc
from app.figures.common import fmt, message_spec
from app.page import variants
from app.ui.views.base import PanelView, PlotView, View, ViewContext
from app.ui.views.task import sigma_unit

NAMES = {"igm": "IGM + joint loops", "inverse-jacobian": "inverse Jacobian", "transpose-jacobian": "transpose Jacobian",
         "cartesian-fl": "Cartesian FL", "impedance": "impedance"}
STEP, STEP_T = 0.01, 0.05                     # m, s: the tip-step comparison's step, made in STEP_T
PERIODS = (0.001, 0.005, 0.01, 0.02, 0.05)   # s: the model periods of the sweep


def compared(ctx: ViewContext) -> tuple[str, ...]:
    choice = next((c for c in ctx.lesson.choices if c.name == "scheme"), None)
    return tuple(choice.options) if choice else ("inverse-jacobian", "transpose-jacobian")


def run_name(exp) -> str:
    name = NAMES[exp.scheme]
    if exp.scheme in ("inverse-jacobian", "cartesian-fl") and exp.damping:
        name += f", λ = {fmt(exp.damping)} m"
    return name


class SchemeCompareView(PlotView):
    """Every scheme of the lesson's `scheme` choice on the page's path and values; each law's cost
    per control step measured side by side in this process (cost.step_costs) in the legend."""

    title = "Schemes compared"
    time_axes = ("x", "x2")

    def __init__(self, ctx: ViewContext):
        self.schemes = compared(ctx)
        super().__init__(ctx)

    def variants(self, a: Analysis) -> list:
        return [variants.variant(a, scheme=c) for c in self.schemes if c != a.exp.scheme]

    def linear(self, a: Analysis) -> None:
        self.costs = step_costs(a.exp, [c for c in self.schemes if c != "igm"])

    def simulated(self, a: Analysis, s: Simulation) -> None:
        costs = getattr(self, "costs", {})
        runs = []
        requests = [(exp, False) for exp, _ in self.variants(a)] + [(a.exp, True)]
        for exp, own in requests:
            sim = s if own else variants.simulation_of(a, exp)
            err = np.linalg.norm(sim.x_ref - sim.x, axis=1)
            ratio = np.max(np.abs(sim.result.qd) / a.limit, axis=1)
            cost = costs.get(exp.scheme)
            name = run_name(exp) + ("" if cost is None else f" · {fmt(cost, 2)} µs/step")
            runs.append((name, sim.t, err, ratio, bool(sim.metrics["stable"]), own))
        self.show(fc.scheme_compare_spec(runs, float(s.t[-1]) if len(s.t) else a.exp.duration))


class TipStepView(PlotView):
    """The transpose scheme's tip after a small step of x* towards the shoulder, at A and where
    σ_min along the path is least, with the page's K_px, K_dx (ĝ on): the same gains, two
    different dynamics."""

    title = "Tip step, two poses"

    def _jobs(self, a: Analysis) -> list[tuple[str, object, np.ndarray, np.ndarray]]:
        exp = a.exp
        if exp.Kp_x is None:        # the page's scheme has no tip gains: the transpose scheme's own, at A
            exp = resolve(dataclasses.replace(exp, scheme="transpose-jacobian"))[0]
        out = []
        for name, P, u in pr.step_poses(a.exp, a.design, a.sigma):
            job = dataclasses.replace(exp, scheme="transpose-jacobian", path="line", x_from=tuple(P),
                                      x_to=tuple(P + STEP * u), target_y=None, target_z=None, T_move=STEP_T,
                                      duration=0.6, gravity_comp=1.0, Kp_x=exp.Kp_x, Kd_x=exp.Kd_x)
            out.append((name, job, P, u))
        return out

    def variants(self, a: Analysis) -> list:
        return [(job, None) for _, job, _, _ in self._jobs(a)]

    def simulated(self, a: Analysis, s: Simulation) -> None:
        runs = []
        for name, job, P, u in self._jobs(a):
            try:
                res, m, _ = variants.result_of(job)
            except ValueError as e:               # e.g. a step the IGM cannot plan
                self.show(message_spec("Tip step, two poses", str(e)))
                return
            X = tip(a.exp.robot, res.q)[0]
            K = float(np.ravel(job.Kp_x)[0]) if job.Kp_x is not None else None
            omega = pr.tip_omega(a.exp.robot.variant(), res.q[0], u, K) if K else None
            runs.append((f"at {name}", res.t, (X - P) @ u / STEP, omega))
        self.show(fc.tip_step_spec(runs, 0.6, 1000 * STEP))


class InertiaView(PlotView):
    title = "Tip inertia M(q)"
    time_axes = ("x", "x2")

    def linear(self, a: Analysis) -> None:
        d = pr.inertia_along(a.exp, a.design)
        self.show(fc.inertia_spec(d["t"], d["sigma"], d["exact"], d["damped"], float(a.exp.damping),
                                  float(a.exp.threshold), float(a.exp.duration), sigma_unit(a.exp.robot)))


class PeriodSweepView(PlotView):
    title = "Model period"

    def variants(self, a: Analysis) -> list:
        if a.exp.scheme != "cartesian-fl":
            return []
        return [variants.variant(a, model_period=p) for p in PERIODS if abs(p - a.exp.model_period) > 1e-12]

    def simulated(self, a: Analysis, s: Simulation) -> None:
        if a.exp.scheme != "cartesian-fl":
            self.show(message_spec("Two rates", "the model's period belongs to Cartesian feedback linearization"))
            return
        points = {a.exp.model_period: s.metrics["max_path_error"]}
        for exp, _ in self.variants(a):
            points[exp.model_period] = variants.simulation_of(a, exp).metrics["max_path_error"]
        periods = sorted(points)
        self.show(fc.period_sweep_spec(periods, [points[p] for p in periods], a.exp.model_period,
                                       s.metrics["max_path_error"] if s.metrics["stable"] else None))


class ContactView(PlotView):
    title = "Contact force"
    time_axes = ("x", "x2")

    def simulated(self, a: Analysis, s: Simulation) -> None:
        if s.force is None:
            self.show(message_spec("Contact force", "no wall: the impedance scheme pushes against one"))
            return
        self.show(fc.contact_spec(s.t, s.force, s.depth, s.metrics["contact_force"]["predicted"],
                                  float(s.t[-1]) if len(s.t) else a.exp.duration,
                                  bool(len(s.t) and s.result.saturated[-1].any())))


def _vec(v, scale: float = 1.0) -> str:
    return " / ".join(fmt(scale * float(x)) for x in np.ravel(v))


class CartesianReadoutView(PanelView):
    """What the page's scheme promised and what its run did; the controller's cost per step."""

    heading = "Readout: the scheme in x"

    def text(self, a: Analysis, s: Simulation | None) -> str:
        exp = a.exp
        lines = [self._promise(a)]
        if s is None:
            return "\n\n".join(lines + ["… simulating"])
        m = s.metrics
        speeds = ", ".join(f"{fmt(v)} / {fmt(lim)}" for v, lim in zip(m["peak_joint_speed"]["simulated"], a.limit))
        status = "" if m["stable"] else "**UNSTABLE** — "
        lines.append(f"{status}Simulated: max |x* − x| = {1000 * m['max_path_error']:.2f} mm, at the end "
                     f"{1000 * m['final_error']:.2f} mm; peak |q̇| / limit per joint: {speeds} rad/s; drive "
                     f"saturated: {'yes' if m['saturated'] else 'no'}; least σ_min {fmt(m['min_sigma'])} "
                     f"{sigma_unit(exp.robot)}; the law took {fmt(s.us_per_step)} µs per control step in this run.")
        if exp.scheme == "transpose-jacobian":
            lines.append(f"The lag K_dx v_peak / K_px = {1000 * pr.lag(exp, a.design):.2f} mm against the run's "
                         f"largest error {1000 * m['max_path_error']:.2f} mm.")
            if not exp.gravity_comp:
                lines.append(f"Without ĝ the tip rests at e = K_px⁻¹ J⁻ᵀ g = ({_vec(pr.sag(exp, a.design), 1000)}) mm, "
                             f"|e| = {1000 * np.linalg.norm(pr.sag(exp, a.design)):.2f} mm; the run ends "
                             f"{1000 * m['final_error']:.2f} mm from B.")
        if "contact_force" in m:
            f = m["contact_force"]
            first = "never" if m["first_contact"] is None else f"first at {m['first_contact']:.3f} s"
            lines.append(f"Contact: peak {fmt(f['peak'])} N, at the end {fmt(f['final'])} N, at rest predicted "
                         f"{fmt(f['predicted'])} N; the tip touched the wall {m['contacts']} time(s), {first}.")
        return "\n\n".join(lines)

    def _promise(self, a: Analysis) -> str:
        exp = a.exp
        gc = "with ĝ(q)" if exp.gravity_comp else "without ĝ"
        if exp.scheme == "inverse-jacobian":
            return (f"Inverse Jacobian: δq = J⁺ e_x (λ = {fmt(exp.damping)} m), joint loops K_p = {_vec(exp.Kp)} "
                    f"N·m/rad, K_d = {_vec(exp.Kd)} N·m·s/rad, {gc}.")
        if exp.scheme == "transpose-jacobian":
            return (f"Transpose Jacobian: F = K_px e − K_dx ẋ, K_px = {_vec(exp.Kp_x)} N/m, K_dx = {_vec(exp.Kd_x)} "
                    f"N·s/m, τ = Jᵀ F {gc}.")
        if exp.scheme == "cartesian-fl":
            every = round(exp.model_period / exp.period)
            return (f"Cartesian feedback linearization: ω_n = {_vec(exp.wn)} rad/s, ζ = {_vec(exp.zeta)} "
                    f"(K_p = {_vec(np.square(exp.wn))} 1/s², K_d = {_vec(2 * np.asarray(exp.zeta) * exp.wn)} 1/s); "
                    f"M̂, V̂, Ĝ every {fmt(1000 * exp.model_period)} ms ({every} control period(s)), F every "
                    f"{fmt(1000 * exp.period)} ms; λ = {fmt(exp.damping)} m.")
        if exp.scheme == "impedance":
            w = a.design.wall
            return (f"Impedance: a spring K_px = {_vec(exp.Kp_x)} N/m and a damper K_dx = {_vec(exp.Kd_x)} N·s/m "
                    f"between the tip and x*, {gc}; the wall {fmt(exp.wall)} m from A across the path, "
                    f"K_e = {fmt(w.stiffness)} N/m, B_e = {fmt(w.damping)} N·s/m.")
        return f"{NAMES[exp.scheme]}."


VIEWS: dict[str, Callable[[ViewContext], View]] = {
    "scheme_compare": SchemeCompareView,
    "tip_step": TipStepView,
    "operational_inertia": InertiaView,
    "period_sweep": PeriodSweepView,
    "contact_force": ContactView,
    "cartesian_readout": CartesianReadoutView,
}
PLOTS = ("scheme_compare", "tip_step", "operational_inertia", "period_sweep", "contact_force")

"""The control law of every joint, built on the controller's (nominal) model.

Voltage mode uses app.control as it is: PDTacho (v = Kp(θ* − θ) − Kd θ̇), PID (derivative on the
measured velocity), Feedforward (xi1 + PD) and ComputedTorque (xi1 + xi2 + PD, xi2 from
NewtonEuler, LookupTable or GravityOnly).

Torque mode (app.control's Feedforward and ComputedTorque work in volts only) uses the small
LinkFeedforward below: τ = Kp(q* − q) − Kd q̇ + τ_ff, at the link, with
  feedforward:     τ_ff = (J_eff/r²) q̈* + (B_m/r²) q̇* + Kd q̇*   (the decoupled part, with each
                   joint's constant mean J_eff, as app.control's Feedforward uses in volts);
  computed torque: τ_ff = D̂(q*) q̈* + Ĉ(q*, q̇*) q̇* + ĝ(q*) + (J_m/r²) q̈* + (B_m/r²) q̇* + Kd q̇*
                   (the model's inverse dynamics with its rotors); with gravity_only, the
                   decoupled part + ĝ(q*), as ComputedTorque with GravityOnly in volts.
The Kd q̇* term turns the tachometer's −Kd q̇ into Kd (q̇* − q̇), as xi1 does in voltage mode.

pd-gravity (torque mode, course I.4.1): τ = Kp(q* − q) − Kd q̇ + ĝ(q), gravity at the measured q.
feedback-linearization and sliding-mode (torque mode, I.4.2–I.4.3): app.control.multivariable.
adaptive-slotine-li, adaptive-rls (torque mode) and gain-scheduled (voltage mode), I.4.4:
app.control.adaptive. Slotine–Li's Γ = γ M⁻¹, M the excitation (mean Y_bᵀ K_D⁻¹ Y_b) of the
designer's test motion — two sines per joint about the start pose, 0.3 rad at 0.3 + 0.2k Hz and
0.2 rad at 0.9 + 0.4k Hz (joint k = 0, 1, …) — so every direction of the estimate's error
decays at about γ on a motion as rich as that one, and Γ does not depend on the motion run.
"""
from __future__ import annotations

import numpy as np

from app.control import (PID, ComputedTorque, Feedforward, GravityOnly, LookupTable, NewtonEuler, PDTacho,
                         SampleController)
from app.control.computed_torque import resolve_j_eff
from app.control.adaptive import GainScheduledPD, RLSComputedTorque, SlotineLi, excitation
from app.control.multivariable import FeedbackLinearization, SlidingMode
from app.references import SumOfSines
from app.physics.law import ControlSample


class FeedbackPlus(SampleController):
    """τ = the PD feedback + a term at the link (torque mode), the term from `term(s)`; the PD's
    own state sees the command less that term."""

    def __init__(self, feedback: PDTacho) -> None:
        super().__init__(feedback.period)
        self.feedback = feedback
        self.extra = np.zeros(np.size(feedback.Kp))

    def term(self, s: ControlSample) -> np.ndarray:
        raise NotImplementedError

    def reset(self, n: int, e0=None) -> None:
        self.feedback.reset(n, e0)

    def output_sample(self, s: ControlSample) -> np.ndarray:
        if s.mode != "torque":
            raise ValueError(f"{type(self).__name__} works at the link in N·m: run it in torque mode")
        self.extra = self.term(s)
        return self.feedback.output(s.t, s.y_ref, s.y_ref_dot, s.y, s.y_dot) + self.extra

    def commit(self, u_applied: np.ndarray) -> None:
        self.feedback.commit(u_applied - self.extra)


class LinkFeedforward(FeedbackPlus):
    """τ = u_fb + τ_ff at the link (torque mode); see the module docstring. xi2: an
    app.control.inverse_dynamics source, or None for the decoupled feedforward alone."""

    def __init__(self, feedback: PDTacho, model, xi2=None, j_scale: float = 1.0) -> None:
        super().__init__(feedback)
        self.source = xi2
        acts = model.actuators
        r = np.array([a.r for a in acts])
        self.b_link = np.array([a.Bm for a in acts]) / r**2 + np.asarray(feedback.Kd, float)
        if xi2 is not None and xi2.includes_inertia:
            self.j_link = np.array([a.Jm for a in acts]) / r**2
        else:
            self.j_link = j_scale * resolve_j_eff(model, "mean") / r**2

    def term(self, s: ControlSample) -> np.ndarray:
        ff = self.j_link * s.qdd_ref + self.b_link * s.qd_ref
        if self.source is not None:
            ff = ff + self.source.torque(s.t, s.q_ref, s.qd_ref, s.qdd_ref)
        return ff


class GravityCompensatedPD(FeedbackPlus):
    """τ = Kp (q* − q) − Kd q̇ + ĝ(q) at the link (torque mode; course I.4.1): the PD on the whole
    arm with the model's gravity at the measured q added, so that the only rest point of a
    constant q* is q = q* (with the exact ĝ)."""

    def __init__(self, feedback: PDTacho, model) -> None:
        super().__init__(feedback)
        self.gravity = GravityOnly(model)

    def term(self, s: ControlSample) -> np.ndarray:
        return self.gravity.torque(s.t, s.q, s.qd, s.qd)


def xi2_source(exp, model, reference, t_end: float):
    """Where computed torque gets xi2: gravity only, a table of exp.lut points over the motion
    (t_end: the motion's end, or the run's for a sine), or Newton–Euler online."""
    if exp.gravity_only:
        return GravityOnly(model)
    if exp.lut:
        return LookupTable(model, reference, exp.lut, t_end=t_end)
    return NewtonEuler(model)


def make_law(exp, loops, model, reference, t_end: float):
    """The law of a resolved request (its gains in the mode's units) on the controller's model."""
    if exp.controller == "feedback-linearization":
        return FeedbackLinearization(exp.period, model, exp.wn, exp.zeta)
    if exp.controller == "sliding-mode":
        return SlidingMode(exp.period, model, exp.lam, exp.K, exp.phi)
    if exp.controller in ("adaptive-slotine-li", "adaptive-rls", "gain-scheduled"):
        return adaptive_law(exp, loops, model)
    Kp = np.array([lp.Kp for lp in loops])
    Kd = np.array([lp.Kd for lp in loops])
    if exp.controller == "pid":
        return PID(exp.period, Kp=Kp, Ki=np.array([lp.Ki for lp in loops]), Kd=Kd, derivative="measurement")
    fb = PDTacho(exp.period, Kp=Kp, Kd=Kd)
    if exp.controller == "pd":
        return fb
    if exp.controller == "pd-gravity":
        return GravityCompensatedPD(fb, model)
    xi2 = xi2_source(exp, model, reference, t_end) if exp.controller == "computed-torque" else None
    if exp.mode == "torque":
        return LinkFeedforward(fb, model, xi2, exp.ff_j_scale)
    j_eff = exp.ff_j_scale * resolve_j_eff(model, "mean")
    return Feedforward(fb, model, j_eff) if xi2 is None else ComputedTorque(fb, model, xi2, j_eff)


def test_motion(exp, n: int) -> SumOfSines:
    """The designer's exciting motion about the start pose (module docstring)."""
    k = np.arange(n)
    return SumOfSines(np.array(exp.q_from), [(0.3, 0.3 + 0.2 * k), (0.2, 0.9 + 0.4 * k)])


def adaptive_law(exp, loops, model):
    if exp.controller == "gain-scheduled":
        return GainScheduledPD(model, exp.period, exp.wn, exp.zeta, schedule=bool(exp.schedule))
    if exp.controller == "adaptive-rls":
        return RLSComputedTorque(model, exp.period, Kp=[lp.Kp for lp in loops], Kd=[lp.Kd for lp in loops],
                                 forgetting=exp.forgetting, P0=1.0, history_every=10)
    KD = np.array([lp.Kd for lp in loops])
    law = SlotineLi(model, exp.period, Lambda=exp.lam, KD=KD, Gamma=0.0, history_every=10)
    M = excitation(model, test_motion(exp, model.nq), 10.0, KD=KD, base=law.base)
    M = M + 1e-9 * np.trace(M) / len(M) * np.eye(len(M))
    law.Gamma = exp.gamma * np.linalg.inv(M)
    return law

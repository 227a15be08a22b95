"""The plain data the figures draw: small frozen dataclasses of arrays and numbers, built by an
experiment's adapters (e.g. app.experiments.joint_step.plots) and read by the figure functions
beside this module. Nothing here knows of an experiment, a lesson or the page.

Angles are those of the plots: θ − θ*(0⁻) of the stepped joint [rad, motor side], t = 0 at the
step.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.analysis import coupling, linear
from app.analysis.joint_loop import ReductionCheck
from app.analysis.motor_models import MotorComparison
from app.control.pid_forms import PIDParallel, PIDSeries, PIDStandard
from app.physics.motor import Actuator


@dataclass(frozen=True)
class Frame:
    """What a time response is drawn against: the stepped joint (0-based), the step θ* − θ*(0⁻)
    [rad], the run's length [s], the drive's limit v_max [V], the sampling period dt [s] and the
    time constant T [s] of a prefilter 1/(1 + T s) on the step (0: none)."""

    joint: int
    step: float
    duration: float
    v_max: float
    dt: float = 0.0
    prefilter: float = 0.0


@dataclass(frozen=True, eq=False)
class Run:
    """One simulated run as drawn: t [s], theta and theta_ref (θ, θ* minus θ*(0⁻)) [rad], the
    armature voltage v [V], where the drive saturated (bool per sample, or None), the step
    metrics (a dict: stable, overshoot_pct, final_error, saturated, saturated_time, …) and why
    the run stopped early (or None)."""

    t: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    theta_ref: np.ndarray | None = None
    saturated: np.ndarray | None = None
    metrics: dict = field(default_factory=dict)
    reason: str | None = None

    @property
    def stable(self) -> bool:
        return bool(self.metrics.get("stable", True))

    @property
    def settled(self) -> bool:
        """The run's verdict (app.analysis.settling) is "settled": it has step metrics."""
        return bool(self.metrics.get("settled", self.stable))


@dataclass(frozen=True, eq=False)
class StepPlot:
    """The step response: the linear model's prediction (t, theta; stable: Routh; eps_pos its rest
    error or None) and the simulated run (None: not yet). stale: the run belongs to earlier values."""

    frame: Frame
    t: np.ndarray
    theta: np.ndarray
    stable: bool
    eps_pos: float | None
    run: Run | None = None
    stale: bool = False


@dataclass(frozen=True, eq=False)
class StructureCurve:
    """One controller structure of the structure comparison: its name in STRUCTURE_NAME, its
    prediction on the comparison's times (None: the linear model is unstable) and its run."""

    structure: str
    prediction: np.ndarray | None
    run: Run | None


@dataclass(frozen=True, eq=False)
class StructureCompare:
    """Both structures at the same gains K_p, K_d; t the predictions' times; zero: −1/T_d of the
    error PD (None without a finite zero)."""

    frame: Frame
    t: np.ndarray
    Kp: float
    Kd: float
    zero: float | None
    curves: tuple[StructureCurve, ...]


@dataclass(frozen=True, eq=False)
class LocusPlot:
    """A root locus against `gain` ("Kp", "Kd", "Ki"), the closed-loop poles drawn on it, whether
    they are stable, the other gains shown in the title, and the gains held away from their
    sliders' values (e.g. K_d = 0), each as (name, value)."""

    gain: str
    locus: linear.RootLocus
    poles: np.ndarray
    stable: bool
    others: tuple[tuple[str, float], ...]
    held: tuple[tuple[str, float], ...] = ()
    full: "ModelStability | None" = None        # the same loop with L, drawn over it (dashed)
    full_locus: linear.RootLocus | None = None
    sampled: "ModelStability | None" = None     # … and sampled as simulated (its limits in the note)


@dataclass(frozen=True, eq=False)
class ModelStability:
    """The loop under one model — "reduced" (L = 0, the course's model), "full" (with the armature
    inductance L [H]) or "sampled" (the full model under the controller's sampling period T [s] and
    zero-order hold, as the robot is simulated): the characteristic polynomial (highest power
    first) and Routh test of a continuous model (None for the sampled one), the ranges (lo, hi) of
    `gain` (the other gains as set; hi may be inf) over which it is stable, the gains where
    continuous poles cross the jω axis, (K, ω ≥ 0), the gain's current value, whether the loop is
    stable there, and for the sampled loop the largest gain its scan tried."""

    model: str
    L: float
    poly: np.ndarray | None
    routh: linear.RouthResult | None
    gain: str
    value: float
    intervals: tuple[tuple[float, float], ...]
    crossings: tuple[tuple[float, float], ...]
    stable: bool
    period: float | None = None
    searched_to: float | None = None


@dataclass(frozen=True, eq=False)
class Readout:
    """The readout's numbers: the linear model's (ζ, ω_n) or None, closed-loop poles, stability,
    overshoot [%] and 2 % settling time [s] of its step response, ε_pos [rad], the dominant real
    pole [rad/s] when (ζ, ω_n) is not defined, the load d0 [N·m]; sim: the run's metrics (None:
    not yet); least: (J_eff, ζ, ω_n) of the same gains at the least J_eff(q) over the joint
    ranges, when it is below the design value (None otherwise, or where ζ is not defined)."""

    zeta_wn: tuple[float, float] | None
    poles: np.ndarray
    stable: bool
    overshoot_pct: float | None
    settling_time: float | None
    eps_pos: float | None
    dominant_pole: float | None
    d0: float
    sim: dict | None = None
    least: tuple[float, float, float] | None = None


@dataclass(frozen=True, eq=False)
class ErrorVsGain:
    """The course's steady errors against K_p: the grid kp, ε_pos(kp) and ε_vel(kp) (None: no
    ramp) [rad], the ramp's rate [rad/s], the gains as set, the load d0 [N·m], the simulated
    (K_p, ε) points and the current run's (ε_pos, ε_vel) (None where not run)."""

    kp: np.ndarray
    eps_pos: np.ndarray
    eps_vel: np.ndarray | None
    rate: float
    Kp: float
    Kd: float
    d0: float
    points_pos: list[tuple[float, float]] = field(default_factory=list)
    points_vel: list[tuple[float, float]] = field(default_factory=list)
    current: tuple[float | None, float | None] = (None, None)


@dataclass(frozen=True)
class PIDForms:
    """The current gains in the three forms (app.control.pid_forms). series is None when it does
    not exist; `refusal` then says why. standard is None without integral action."""

    parallel: PIDParallel
    standard: PIDStandard | None
    series: PIDSeries | None
    refusal: str | None


@dataclass(frozen=True)
class SymmetricOptimum:
    """The PI of the symmetric optimum on the reduced joint Θ/V = K_v/(s(1 + T_1 s)),
    K_v = K_m/(R B_eff), T_1 = J_eff/B_eff; ω_c = 1/(a T_1), predicted margin atan((a²−1)/(2a))."""

    a: float
    Kv: float
    T1: float
    series: PIDSeries
    parallel: PIDParallel
    wc: float
    pm_deg: float


@dataclass(frozen=True)
class LoopModels:
    """The current loop on the reduced model and on the full one (with L): phase margin [deg] and
    crossover [rad/s] of the open loop, overshoot [%] of the predicted step (prefilter included
    when it is on). None where undefined (no crossover, unstable)."""

    pm_reduced: float | None
    wc_reduced: float | None
    pm_full: float | None
    wc_full: float | None
    overshoot_reduced: float | None
    overshoot_full: float | None
    prefilter: bool


@dataclass(frozen=True, eq=False)
class DesignPoles:
    """A state-space design on the pole map: K = [K₁, K₂], its closed-loop poles and, for the
    observer, the observer's poles [rad/s] (else None)."""

    K: np.ndarray
    poles: np.ndarray
    observer_poles: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class JointMotion:
    """A joint along a simulated motion: t [s], J_eff(q(t)) [kg·m²], the link positions q [rad]
    (one column per joint), the parts of d_k (an app.analysis.coupling.DisturbanceParts) and the
    part d_kk q̈_k kept in J_eff [N·m]; all None when the run is too short. t_end: the run's end,
    r the joint's gear ratio, unstable: why the run failed (None: it did not)."""

    joint: int
    t_end: float
    r: float
    t: np.ndarray | None = None
    j_eff: np.ndarray | None = None
    q: np.ndarray | None = None
    parts: coupling.DisturbanceParts | None = None
    own: np.ndarray | None = None
    unstable: str | None = None


@dataclass(frozen=True, eq=False)
class MotorReadout:
    """The motor readout: the actuator (app.physics.motor.Actuator), its load J [kg·m²], the two
    models compared (MotorComparison) and checked (joint_loop.ReductionCheck), and the closed
    loop at K_p, K_d with the reduced and the full motor model."""

    actuator: Actuator
    J: float
    comparison: MotorComparison
    check: ReductionCheck
    Kp: float
    Kd: float
    poles_reduced: np.ndarray
    poles_full: np.ndarray
    full_stable: bool


@dataclass(frozen=True)
class ZieglerNicholsPanel:
    """The ultimate-gain experiment as the page runs it: the gains set [V/rad, V/(rad·s), V·s/rad],
    the run's verdict in words (None: not simulated yet) and the period of its oscillation over
    the second half [s] (None: it does not oscillate there)."""

    Kp: float
    Ki: float
    Kd: float
    verdict: str | None
    period: float | None


@dataclass(frozen=True, eq=False)
class PDLead:
    """The PD in frequency (course I.2.2): the open loop with the proportional part only
    (p_only = K_p P) and with the PD (pd = D_PD P, D_PD = K_p + K_d s/(1 + τ s)) on the same
    frequencies, and the controller's own phase arg D_PD(jω) there [deg]; the gains."""

    p_only: linear.BodeData
    pd: linear.BodeData
    lead_deg: np.ndarray
    Kp: float
    Kd: float
    tau: float


@dataclass(frozen=True, eq=False)
class FrictionPlot:
    """A run of a joint with dry friction: t [s], the error ε = θ* − θ [motor rad], the voltage v
    [V], whether static friction held the joint (bool per sample); the dead band (ε_lo, ε_hi) of
    the proportional action (None: no K_p), the break-away voltages at rest (static friction) and
    the voltages a slow slide needs (Coulomb), both (v_lo, v_hi); the step [rad], K_p, K_i, the
    run's verdict in words and the hunting period [s] (None: not hunting)."""

    t: np.ndarray | None
    error: np.ndarray | None
    v: np.ndarray | None
    stuck: np.ndarray | None
    band: tuple[float, float] | None
    v_static: tuple[float, float]
    v_coulomb: tuple[float, float]
    step: float
    Kp: float
    Ki: float
    verdict: str | None = None
    period: float | None = None


@dataclass(frozen=True, eq=False)
class JointData:
    """The numbers of the stepped joint a student computes with, as the page simulates them: its
    motor and gear (the actuator, with the lesson's sliders applied), the design inertia J_eff
    [kg·m²], the load r d₀ the motor holds at rest where the step ends [N·m, motor side], the
    control period [s], and the dry friction (T_c+, T_c−, T_s+, T_s−) [N·m, motor side] or None."""

    joint: int
    robot: str
    actuator: Actuator
    J_eff: float
    r_d0: float
    period: float
    friction: tuple[float, float, float, float] | None = None

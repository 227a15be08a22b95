"""The lesson as the rest of the program sees it: its sliders, choices, exercises (checks and typed
answers), scenario, and the names a lesson may use (views, actions, held gains)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

# The views a lesson may ask for; app/ui/views/ implements exactly these (a unit test checks).
VIEW_NAMES = ("arm", "step_response", "root_locus_kp", "root_locus_kd", "bode", "readout", "exercise")
VIEW_NAMES += ("pid_forms", "antiwindup_compare", "symmetric_optimum", "state_space_compare", "pole_map",
               "observer_factors")
VIEW_NAMES += ("motor_speed_step", "motor_bode", "motor_diagram", "motor_readout", "j_eff_motion", "disturbance_parts", "gear_sweep")
VIEW_NAMES += ("structure_compare", "pole_zero", "voltage", "voltage_filter", "routh", "actions", "error_vs_gain", "ramp_error")
VIEW_NAMES += ("block_diagram", "tracking_error", "xi2_parts", "table_error", "track_readout", "ziegler_nichols", "ramp_laws", "pd_lead", "friction",
               "joint_data")
VIEW_NAMES += ("task_arm", "path_error", "task_readout", "pose_arm", "sigma_q2", "pose_readout")
VIEW_NAMES += ("lyapunov_hold", "rest_error_kp", "rest_readout")
VIEW_NAMES += ("estimates", "error_envelope", "adaptive_readout")
VIEW_NAMES += ("error_prediction", "sliding_surface", "joint_torque", "robust_readout", "scheduled_loop")
VIEW_NAMES += ("scheme_compare", "tip_step", "operational_inertia", "period_sweep", "contact_force", "cartesian_readout")

# Buttons a lesson may offer (`actions:`, shown by the view "actions"), each with the sliders it
# sets; app/ui/views/pd.py ACTION_RULES implements exactly these (a unit test checks).
ACTIONS: dict[str, tuple[str, ...]] = {"kd_for_critical_damping": ("Kd",)}
# Plot views that may hold some gains fixed (`hold: {root_locus_kp: {Kd: 0}}`, the notes' K_p locus).
HOLDABLE = {"root_locus_kp": ("Kd", "Ki"), "root_locus_kd": ("Kp", "Ki")}


class LessonError(ValueError):
    """A lesson file is refused; the message starts with "file:line: field '…':"."""



# --- the lesson, as the rest of the program sees it ----------------------------------------
@dataclass(frozen=True)
class Slider:
    """One slider. Values are SI (the unit of the experiment's parameter); the slider shows value/scale, so
    that e.g. J_eff reads 4.48 with unit "10⁻⁴ kg·m²" and scale 1e-4."""

    name: str
    symbol: str
    unit: str
    min: float
    max: float
    step: float
    initial: float
    group: str = "Parameters"
    scale: float = 1.0

    @property
    def label(self) -> str:
        """What the page shows, e.g. "K_p [V/rad]" (the symbol as the lesson writes it)."""
        return f"{self.symbol} [{self.unit}]" if self.unit else self.symbol

    def clamp(self, value: float) -> float:
        """The SI value nearest to `value` inside [min, max]."""
        return min(max(float(value), self.min), self.max)


@dataclass(frozen=True)
class Choice:
    """A dropdown for a text-valued experiment field (its type's `choices`), e.g. the anti-windup."""

    name: str
    label: str
    options: tuple[str, ...]
    initial: str
    group: str = "Parameters"
    shown: tuple[str, ...] = ()      # what the dropdown shows for each option (default: the option)

    @property
    def labels(self) -> tuple[str, ...]:
        return self.shown or self.options

    def label_of(self, option: str) -> str:
        return dict(zip(self.options, self.labels)).get(option, option)

    def option_of(self, label: str) -> str | None:
        """The option a dropdown label stands for (None: no option of this choice)."""
        return dict(zip(self.labels, self.options)).get(label)


@dataclass(frozen=True)
class Check:
    """Passes when |quantity − target| ≤ tol, or min ≤ quantity ≤ max (either bound optional)."""

    quantity: str
    target: float | None = None
    tol: float | None = None
    min: float | None = None
    max: float | None = None

    def passes(self, value: float | None) -> bool:
        if value is None or not math.isfinite(value):
            return False
        if self.target is not None:
            return abs(value - self.target) <= self.tol
        return (self.min is None or value >= self.min) and (self.max is None or value <= self.max)

    def describe(self) -> str:
        if self.target is not None:
            return f"{self.target:g} ± {self.tol:g}"
        if self.min is not None and self.max is not None:
            return f"between {self.min:g} and {self.max:g}"
        return f"≥ {self.min:g}" if self.min is not None else f"≤ {self.max:g}"


@dataclass(frozen=True)
class Answer:
    """A number the student types (an answer box on the page), right when it is within tol of the
    quantity's value at the current run (or within rel × |value|): e.g. the voltage K_p θ* the
    linear design asks for at the step. label: the box's label, in the quantity's unit, e.g.
    "v at the step [V]"."""

    quantity: str
    label: str
    tol: float | None = None
    rel: float | None = None

    def passes(self, typed: float | None, value: float | None) -> bool:
        if typed is None or value is None or not (math.isfinite(typed) and math.isfinite(value)):
            return False
        return abs(typed - value) <= (self.tol if self.tol is not None else self.rel * abs(value))

    @property
    def step(self) -> float:
        """The box's increment, so that it keeps the digits that count: a tenth of the decade of
        tol (with rel, which scales with the answer, 0.001)."""
        tol = self.tol if self.tol is not None else 0.01
        return 10.0 ** math.floor(math.log10(tol)) / 10


@dataclass(frozen=True)
class Exercise:
    """question: Markdown with the math already converted to MathML. checks: conditions on the
    run that must all hold; answer: a typed number checked too (either may be absent, not both).
    given: slider values the exercise holds fixed (name → SI value; met within half a slider step)."""

    question: str
    checks: tuple[Check, ...]
    given: tuple[tuple[str, float | str], ...] = ()   # slider values (SI) and choices' texts
    answer: Answer | None = None

    @property
    def check(self) -> Check:
        """The first condition (the only one of most exercises)."""
        return self.checks[0]


@dataclass(frozen=True)
class Scenario:
    experiment: str
    joint: int                  # 1-based, as the course numbers joints
    controller: str
    duration: float = 1.0
    fixed: tuple[tuple[str, float], ...] = ()
    reference: str = "step"     # the experiment's references (joint-step: "pose", every joint to target_pose)
    target_pose: str | tuple[float, ...] | None = None   # a pose name (joint-track: or joint values, rad)
    start_pose: str | tuple[float, ...] | None = None    # joint-track: where the motion starts
    joints: tuple[int, ...] = ()                         # the joints the plots show (1-based; () = joint)

    @property
    def shown_joints(self) -> tuple[int, ...]:
        return self.joints or (self.joint,)


@dataclass(frozen=True)
class Lesson:
    id: str
    chapter: str
    title: str
    robot: str
    scenario: Scenario
    sliders: tuple[Slider, ...]
    views: tuple[str, ...]
    exercises: tuple[Exercise, ...]
    body: str                   # Markdown with MathML
    source: Path = field(compare=False)
    choices: tuple[Choice, ...] = ()
    actions: tuple[str, ...] = ()                                    # ACTIONS names
    hold: tuple[tuple[str, tuple[tuple[str, float], ...]], ...] = ()  # view → gains it holds

    def held(self, view: str) -> dict[str, float]:
        """The gains the view `view` holds fixed (empty: it uses the sliders' values)."""
        return dict(dict(self.hold).get(view, ()))

    @property
    def label(self) -> str:
        """The entry in the lesson picker."""
        return f"{self.chapter} · {self.title}"

    def slider(self, name: str) -> Slider:
        return next(s for s in self.sliders if s.name == name)

    def initial_values(self) -> dict[str, float | str]:
        """Slider values (SI) and, for the lesson's choices, their initial text values."""
        return {**{s.name: s.initial for s in self.sliders}, **{c.name: c.initial for c in self.choices}}


def chapter_key(chapter: str) -> tuple:
    """"I.2.3" → (1, 2, 3): the course's order."""
    head, *rest = chapter.split(".")
    return ({"I": 1, "II": 2, "III": 3}[head], *map(int, rest))

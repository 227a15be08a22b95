"""Lesson files: lessons/*.md, YAML front matter (the experiment) + Markdown body (the text).

    ---
    id: geared-joint
    chapter: "I.2"
    title: Independent joint control of a geared joint
    robot: puma560
    scenario: {experiment: joint-step, joint: 2, controller: pid, duration: 1.0, fixed: {coulomb: 0}}
    sliders:
      - {name: Kp, symbol: K_p, unit: V/rad, min: 1, max: 60, step: 0.5, initial: 20, group: Controller}
    views: [arm, step_response, root_locus_kp, bode, readout, exercise]
    exercises:
      - question: Keep $K_p = 20$ V/rad and set $K_d$ for $\\zeta = 1$.
        given: {Kp: 20}
        check: {quantity: zeta, target: 1.0, tol: 0.02}
      - question: Make the run settle in under 0.3 s with less than 5 % overshoot.
        check:                  # a list: every condition must hold (each is shown with its value)
          - {quantity: settling_time, max: 0.3}
          - {quantity: overshoot_pct, min: 0, max: 5}
      - question: Type the voltage the loop asks for at the step, and find the smallest $v_{max}$ …
        check: {quantity: settling_time, min: 0.09, max: 0.1}     # two-sided: "the smallest"
        answer: {quantity: step_voltage_pred, rel: 0.02, label: "v at the step [V]"}   # a box to type in
    ---
    Lesson text, with $inline$ and $$display$$ LaTeX math.

Everything is checked when the lessons are loaded (at server start): a refusal is a LessonError
"lessons/x.md:LINE: field 'sliders[2].max': …" pointing at the offending YAML node. Nothing in a
lesson file is ever executed: checks are declarative (a quantity of the scenario's experiment type
compared with a number, or a list of such conditions that must all hold; an answer the student
types, compared with a quantity the current run computes, e.g. the course formula's value), views
are names looked up in VIEW_NAMES, slider names are the experiment type's parameters
(app.experiments.registry looks the type up by scenario.experiment).
Math is converted to MathML here, on the server, once (latex2mathml).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from app import LESSONS_DIR, ROOT
from app.experiments.registry import TYPES
from app.mathml import MathError, markdown_with_mathml  # noqa: F401  (re-exported)

# The views a lesson may ask for; app/ui/views/ implements exactly these (a unit test checks).
VIEW_NAMES = ("arm", "step_response", "root_locus_kp", "root_locus_kd", "bode", "readout", "exercise")
VIEW_NAMES += ("pid_forms", "antiwindup_compare", "symmetric_optimum", "state_space_compare", "pole_map",
               "observer_factors")
VIEW_NAMES += ("motor_speed_step", "motor_bode", "motor_diagram", "motor_readout", "j_eff_motion", "disturbance_parts", "gear_sweep")
VIEW_NAMES += ("structure_compare", "pole_zero", "voltage", "voltage_filter", "routh", "actions", "error_vs_gain", "ramp_error")
VIEW_NAMES += ("block_diagram", "tracking_error", "xi2_parts", "table_error", "track_readout", "ziegler_nichols", "ramp_laws", "pd_lead")

# Buttons a lesson may offer (`actions:`, shown by the view "actions"), each with the sliders it
# sets; app/ui/views/pd.py ACTION_RULES implements exactly these (a unit test checks).
ACTIONS: dict[str, tuple[str, ...]] = {"kd_for_critical_damping": ("Kd",)}
# Plot views that may hold some gains fixed (`hold: {root_locus_kp: {Kd: 0}}`, the notes' K_p locus).
HOLDABLE = {"root_locus_kp": ("Kd", "Ki"), "root_locus_kd": ("Kp", "Ki")}

_LESSON_KEYS = {"id": True, "chapter": True, "title": True, "robot": True, "scenario": True,
                "sliders": True, "views": True, "exercises": False, "choices": False,
                "actions": False, "hold": False}
_SCENARIO_KEYS = {"experiment": True, "joint": True, "controller": True, "duration": False, "fixed": False,
                  "reference": False, "target_pose": False, "start_pose": False, "joints": False}
_SLIDER_KEYS = {"name": True, "symbol": True, "unit": True, "min": True, "max": True, "step": True,
                "initial": True, "group": False, "scale": False}
_CHOICE_KEYS = {"name": True, "label": True, "options": True, "initial": True, "group": False}
_EXERCISE_KEYS = {"question": True, "check": False, "answer": False, "given": False}
_CHECK_KEYS = {"quantity": True, "target": False, "tol": False, "min": False, "max": False}
_ANSWER_KEYS = {"quantity": True, "label": True, "tol": False, "rel": False}
_ID_RE = re.compile(r"^[a-z0-9][a-z0-9-]{0,63}$")
_CHAPTER_RE = re.compile(r"^(I|II|III)(\.\d+){0,3}$")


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



# --- YAML with line numbers ----------------------------------------------------------------
class _Doc:
    """The front matter as Python values plus the line of every node, by field path."""

    def __init__(self, where: str, first_line: int):
        self.where, self.first_line = where, first_line
        self.lines: dict[str, int] = {}
        self.etype = None          # the scenario's experiment type, once read (its params, quantities, …)

    def error(self, path: str, message: str) -> LessonError:
        line = self.lines.get(path)
        while line is None and path:
            path_up = re.sub(r"(\.[^.\[]+|\[\d+\])$", "", path)
            if path_up == path:
                break
            path, line = path_up, self.lines.get(path_up)
        line = self.first_line if line is None else line
        return LessonError(f"{self.where}:{line}: field '{path or '(front matter)'}': {message}")

    def plain(self, node: yaml.Node, path: str) -> Any:
        self.lines.setdefault(path, self.first_line + node.start_mark.line)
        if isinstance(node, yaml.MappingNode):
            out = {}
            for key_node, value_node in node.value:
                if not isinstance(key_node, yaml.ScalarNode):
                    raise self.error(path, "keys must be plain names")
                key = key_node.value
                sub = f"{path}.{key}" if path else key
                self.lines[sub] = self.first_line + key_node.start_mark.line
                if key in out:
                    raise self.error(sub, "given twice")
                out[key] = self.plain(value_node, sub)
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self.plain(item, f"{path}[{i}]") for i, item in enumerate(node.value)]
        return _scalar(node)


_FLOAT_RE = re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$")


def _scalar(node: yaml.ScalarNode) -> Any:
    """A scalar as YAML 1.2 reads it (2e-4 is a number; yes/no stay text)."""
    text = node.value
    if node.style in ("'", '"', "|", ">"):
        return text
    if text in ("true", "True"):
        return True
    if text in ("false", "False"):
        return False
    if text in ("null", "~", ""):
        return None
    if re.fullmatch(r"[-+]?\d+", text):
        return int(text)
    if _FLOAT_RE.match(text):
        return float(text)
    return text


# --- loading --------------------------------------------------------------------------------
def _show(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def _split(text: str, where: str) -> tuple[str, str, int]:
    """(front matter, body, line of the body's first line)."""
    lines = text.splitlines(keepends=True)
    if not lines or lines[0].strip() != "---":
        raise LessonError(f"{where}:1: field '(front matter)': a lesson starts with a line '---', "
                          f"then YAML, then a line '---', then the Markdown text")
    for i in range(1, len(lines)):
        if lines[i].strip() == "---":
            return "".join(lines[1:i]), "".join(lines[i + 1:]), i + 2
    raise LessonError(f"{where}:1: field '(front matter)': no closing '---' line")


def _keys(doc: _Doc, value: Any, path: str, spec: dict[str, bool]) -> dict:
    if not isinstance(value, dict):
        raise doc.error(path, f"must be a mapping with {', '.join(spec)}")
    for key in value:
        if key not in spec:
            raise doc.error(f"{path}.{key}" if path else key,
                            f"unknown field (allowed: {', '.join(spec)})")
    for key, required in spec.items():
        if required and key not in value:
            raise doc.error(path, f"missing field '{key}'")
    return value


def _number(doc: _Doc, value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise doc.error(path, f"must be a number, got {value!r}")
    return float(value)


def _text(doc: _Doc, value: Any, path: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise doc.error(path, f"must be a non-empty text, got {value!r}")
    return value.strip()


def _param(doc: _Doc, name: Any, path: str) -> str:
    params = doc.etype.params
    if name not in params:
        raise doc.error(path, f"unknown parameter {name!r} of {doc.etype.name} (allowed: {', '.join(params)})")
    return name


def _in_spec(doc: _Doc, name: str, value: float, path: str) -> float:
    spec = doc.etype.params[name]
    if not spec.lo <= value <= spec.hi:
        raise doc.error(path, f"{value:g} is outside the range of {name}: {spec.lo:g} … {spec.hi:g} "
                              f"{spec.unit}".rstrip())
    return value


def _math(doc: _Doc, text: str, path: str) -> str:
    try:
        return markdown_with_mathml(text)
    except MathError as exc:
        raise doc.error(path, str(exc)) from None


def _scenario(doc: _Doc, raw: Any, robot_name: str) -> Scenario:
    from app.physics.robot import load_robot

    s = _keys(doc, raw, "scenario", _SCENARIO_KEYS)
    if s["experiment"] not in TYPES:
        raise doc.error("scenario.experiment", f"unknown experiment {s['experiment']!r} "
                                               f"(allowed: {', '.join(TYPES)})")
    doc.etype = TYPES[s["experiment"]]
    if s["controller"] not in doc.etype.controllers:
        raise doc.error("scenario.controller", f"unknown controller {s['controller']!r} "
                                               f"(allowed: {', '.join(doc.etype.controllers)})")
    robot = load_robot(robot_name)
    joint = s["joint"]
    if isinstance(joint, bool) or not isinstance(joint, int) or not 1 <= joint <= robot.nq:
        raise doc.error("scenario.joint", f"must be a joint number 1 … {robot.nq} of {robot.name}, "
                                          f"got {joint!r}")
    duration = _number(doc, s.get("duration", 1.0), "scenario.duration")
    if not 0 < duration <= 10:
        raise doc.error("scenario.duration", f"must be in 0 … 10 s, got {duration:g}")
    fixed = s.get("fixed") or {}
    if not isinstance(fixed, dict):
        raise doc.error("scenario.fixed", "must be a mapping of parameter: value")
    pairs = []
    for name, value in fixed.items():
        path = f"scenario.fixed.{name}"
        if name in doc.etype.choices:
            if value not in doc.etype.choices[name]:
                raise doc.error(path, f"{value!r} is not a value of {name} "
                                      f"(allowed: {', '.join(doc.etype.choices[name])})")
            pairs.append((name, value))
            continue
        _param(doc, name, path)
        pairs.append((name, _in_spec(doc, name, _number(doc, value, path), path)))
    reference = s.get("reference", doc.etype.references[0])
    if reference not in doc.etype.references:
        raise doc.error("scenario.reference", f"unknown reference {reference!r} "
                                              f"(allowed: {', '.join(doc.etype.references)})")
    pose = s.get("target_pose")
    if doc.etype.name == "joint-step":
        if s.get("start_pose") is not None:
            raise doc.error("scenario.start_pose", "joint-step starts at the robot's home pose")
        if (reference == "pose") != (pose is not None) or (pose is not None and pose not in robot.poses):
            raise doc.error("scenario.target_pose", f"reference 'pose' needs target_pose, one of the poses of "
                                                    f"{robot.name}: {', '.join(robot.poses)} (and only it); got {pose!r}")
    else:
        pose = _pose(doc, pose, "scenario.target_pose", robot)
    start = _pose(doc, s.get("start_pose"), "scenario.start_pose", robot)
    joints = s.get("joints") or []
    if not isinstance(joints, list) or any(isinstance(j, bool) or not isinstance(j, int) or not 1 <= j <= robot.nq
                                           for j in joints) or len(set(joints)) != len(joints):
        raise doc.error("scenario.joints", f"must be a list of distinct joint numbers 1 … {robot.nq}, got {joints!r}")
    return Scenario(s["experiment"], joint, s["controller"], duration, tuple(pairs), reference, pose, start,
                    tuple(joints))


def _pose(doc: _Doc, value: Any, path: str, robot) -> str | tuple[float, ...] | None:
    """A pose of a scenario: a pose name of the robot file, or nq joint values within the limits."""
    if value is None or (isinstance(value, str) and value in robot.poses):
        return value
    if isinstance(value, list) and len(value) == robot.nq:
        q = tuple(_number(doc, x, f"{path}[{k}]") for k, x in enumerate(value))
        for k, x in enumerate(q):
            if not robot.q_lower[k] - 1e-6 <= x <= robot.q_upper[k] + 1e-6:
                raise doc.error(f"{path}[{k}]", f"joint {k + 1} = {x:g} rad is beyond its limits "
                                                f"{robot.q_lower[k]:g} … {robot.q_upper[k]:g} rad")
        return q
    raise doc.error(path, f"must be a pose of {robot.name} ({', '.join(robot.poses)}) or a list of "
                          f"{robot.nq} joint values in rad, got {value!r}")


def _slider(doc: _Doc, raw: Any, i: int) -> Slider:
    path = f"sliders[{i}]"
    s = _keys(doc, raw, path, _SLIDER_KEYS)
    name = _param(doc, s["name"], f"{path}.name")
    lo, hi, step, initial = (_number(doc, s[k], f"{path}.{k}") for k in ("min", "max", "step", "initial"))
    scale = _number(doc, s.get("scale", 1.0), f"{path}.scale")
    for key, value in (("min", lo), ("max", hi)):
        _in_spec(doc, name, value, f"{path}.{key}")
    if not lo < hi:
        raise doc.error(f"{path}.max", f"must be above min = {lo:g}, got {hi:g}")
    if not 0 < step <= hi - lo:
        raise doc.error(f"{path}.step", f"must be in 0 … max − min = {hi - lo:g}, got {step:g}")
    if not lo <= initial <= hi:
        raise doc.error(f"{path}.initial", f"{initial:g} is outside min … max = {lo:g} … {hi:g}")
    if not scale > 0:
        raise doc.error(f"{path}.scale", f"must be > 0, got {scale:g}")
    unit = s["unit"]
    if not isinstance(unit, str):
        raise doc.error(f"{path}.unit", f"must be a text (\"\" for none), got {unit!r}")
    group = _text(doc, s.get("group", "Parameters"), f"{path}.group")
    return Slider(name, _text(doc, s["symbol"], f"{path}.symbol"), unit.strip(), lo, hi, step, initial,
                  group, scale)


def _choice(doc: _Doc, raw: Any, i: int) -> Choice:
    path = f"choices[{i}]"
    c = _keys(doc, raw, path, _CHOICE_KEYS)
    name = c["name"]
    choices = doc.etype.choices
    if name not in choices:
        raise doc.error(f"{path}.name", f"unknown choice {name!r} (allowed: {', '.join(choices)})")
    options = c["options"]
    if not isinstance(options, list) or not options:
        raise doc.error(f"{path}.options", "must be a non-empty list")
    for j, o in enumerate(options):
        if o not in choices[name] or options.index(o) != j:
            raise doc.error(f"{path}.options[{j}]", f"{o!r} is not a value of {name} or is given twice "
                                                     f"(allowed: {', '.join(choices[name])})")
    if c["initial"] not in options:
        raise doc.error(f"{path}.initial", f"must be one of the options {', '.join(options)}, got {c['initial']!r}")
    group = _text(doc, c.get("group", "Parameters"), f"{path}.group")
    return Choice(name, _text(doc, c["label"], f"{path}.label"), tuple(options), c["initial"], group)


def _quantity(doc: _Doc, name: Any, path: str) -> str:
    quantities = doc.etype.quantities
    if name not in quantities:
        raise doc.error(path, f"unknown quantity {name!r} of {doc.etype.name} (allowed: {', '.join(quantities)})")
    return name


def _check(doc: _Doc, raw: Any, path: str) -> Check:
    c = _keys(doc, raw, path, _CHECK_KEYS)
    quantity = _quantity(doc, c["quantity"], f"{path}.quantity")
    values = {k: _number(doc, c[k], f"{path}.{k}") for k in ("target", "tol", "min", "max") if k in c}
    if ("target" in values) != ("tol" in values):
        raise doc.error(path, "give target and tol together")
    if "target" in values and ("min" in values or "max" in values):
        raise doc.error(path, "give either target + tol or min/max, not both")
    if not values:
        raise doc.error(path, "give target + tol, or min and/or max")
    if "tol" in values and not values["tol"] > 0:
        raise doc.error(f"{path}.tol", f"must be > 0, got {values['tol']:g}")
    if "min" in values and "max" in values and not values["min"] < values["max"]:
        raise doc.error(f"{path}.max", f"must be above min = {values['min']:g}, got {values['max']:g}")
    return Check(quantity, **values)


def _checks(doc: _Doc, raw: Any, path: str) -> tuple[Check, ...]:
    """check: one condition (a mapping) or a list of conditions that must all hold."""
    if isinstance(raw, list):
        if not raw:
            raise doc.error(path, "must be a condition {quantity: …} or a non-empty list of them")
        return tuple(_check(doc, c, f"{path}[{j}]") for j, c in enumerate(raw))
    return (_check(doc, raw, path),)


def _answer(doc: _Doc, raw: Any, path: str) -> Answer:
    a = _keys(doc, raw, path, _ANSWER_KEYS)
    quantity = _quantity(doc, a["quantity"], f"{path}.quantity")
    if ("tol" in a) == ("rel" in a):
        raise doc.error(path, "give tol (absolute, in the quantity's unit) or rel (a fraction of the value), one of them")
    key = "tol" if "tol" in a else "rel"
    bound = _number(doc, a[key], f"{path}.{key}")
    if not bound > 0 or (key == "rel" and not bound < 1):
        raise doc.error(f"{path}.{key}", f"must be > 0{' and < 1' if key == 'rel' else ''}, got {bound:g}")
    return Answer(quantity, _text(doc, a["label"], f"{path}.label"), **{key: bound})


def _exercise(doc: _Doc, raw: Any, i: int, sliders: dict[str, Slider], choices: dict[str, Choice]) -> Exercise:
    path = f"exercises[{i}]"
    e = _keys(doc, raw, path, _EXERCISE_KEYS)
    question = _math(doc, _text(doc, e["question"], f"{path}.question"), f"{path}.question")
    if "check" not in e and "answer" not in e:
        raise doc.error(path, "give a check (conditions on the run), an answer (a number the student types), or both")
    checks = _checks(doc, e["check"], f"{path}.check") if "check" in e else ()
    answer = _answer(doc, e["answer"], f"{path}.answer") if "answer" in e else None
    given = e.get("given") or {}
    if not isinstance(given, dict):
        raise doc.error(f"{path}.given", "must be a mapping of slider name: value")
    pairs = []
    for name, value in given.items():
        gpath = f"{path}.given.{name}"
        if name in choices:
            if value not in choices[name].options:
                raise doc.error(gpath, f"{value!r} is not an option of the choice {name!r} "
                                       f"({', '.join(choices[name].options)})")
            pairs.append((name, value))
            continue
        if name not in sliders:
            raise doc.error(gpath, f"no slider {name!r} in this lesson (sliders: {', '.join(sliders)})")
        v = _number(doc, value, gpath)
        if not sliders[name].min <= v <= sliders[name].max:
            raise doc.error(gpath, f"{v:g} is outside the slider's range "
                                   f"{sliders[name].min:g} … {sliders[name].max:g}")
        pairs.append((name, v))
    return Exercise(question, checks, tuple(pairs), answer)


def _yaml_error(exc: yaml.YAMLError, front: str, where: str) -> LessonError:
    """file:line: field 'key': … from a YAML error; the line is where the construct that failed
    began (an unclosed bracket, a bad indent), the key the nearest one at or above it."""
    marks = [m for m in (getattr(exc, "context_mark", None), getattr(exc, "problem_mark", None)) if m]
    line0 = marks[0].line if marks else 0
    src = front.splitlines()
    key = None
    for j in range(min(line0, len(src) - 1), -1, -1):
        m = re.match(r"\s*-?\s*([A-Za-z_]\w*)\s*:", src[j])
        if m:
            key = m.group(1)
            break
    problem = getattr(exc, "problem", None) or str(exc)
    if len(marks) == 2 and marks[1].line != marks[0].line:
        problem += f" (noticed on line {2 + marks[1].line})"
    return LessonError(f"{where}:{2 + line0}: field '{key or '(front matter)'}': not valid YAML: {problem}")


def load_lesson(path: Path) -> Lesson:
    """One lesson file, fully checked (robot, joint, ranges, views, math). Raises LessonError."""
    from app.physics.robot import RobotFileError, list_robots

    path = Path(path)
    where = _show(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise LessonError(f"{where}:1: field '(file)': cannot be read: {exc}") from None
    front, body, body_line = _split(text, where)
    doc = _Doc(where, first_line=2)
    try:
        node = yaml.compose(front, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        raise _yaml_error(exc, front, where) from None
    if node is None:
        raise LessonError(f"{where}:2: field '(front matter)': empty")
    raw = _keys(doc, doc.plain(node, ""), "", _LESSON_KEYS)

    lesson_id = raw["id"]
    if not isinstance(lesson_id, str) or not _ID_RE.match(lesson_id):
        raise doc.error("id", f"must be lower-case letters, digits and '-', got {lesson_id!r}")
    if lesson_id != path.stem:
        raise doc.error("id", f"must be the file's name '{path.stem}' (lessons are found by id), "
                              f"got {lesson_id!r}")
    chapter = raw["chapter"]
    if not isinstance(chapter, str) or not _CHAPTER_RE.match(chapter):
        raise doc.error("chapter", f"must be the course's numbering like \"I.2.2\" (quoted), got {chapter!r}")
    title = _text(doc, raw["title"], "title")
    if raw["robot"] not in list_robots():
        raise doc.error("robot", f"unknown robot {raw['robot']!r} (robots: {', '.join(list_robots())})")
    try:
        scenario = _scenario(doc, raw["scenario"], raw["robot"])
    except RobotFileError as exc:
        raise doc.error("robot", str(exc)) from None

    if not isinstance(raw["sliders"], list) or not raw["sliders"]:
        raise doc.error("sliders", "must be a list of at least one slider")
    sliders = tuple(_slider(doc, s, i) for i, s in enumerate(raw["sliders"]))
    names = [s.name for s in sliders]
    for i, s in enumerate(sliders):
        if names.index(s.name) != i:
            raise doc.error(f"sliders[{i}].name", f"slider {s.name!r} is given twice")
        if s.name in dict(scenario.fixed):
            raise doc.error(f"sliders[{i}].name", f"{s.name!r} is also fixed in scenario.fixed")
    if not scenario.controller.startswith("pid") and "Ki" in names:
        raise doc.error(f"sliders[{names.index('Ki')}].name", "Ki needs a PID controller (scenario.controller)")

    views = raw["views"]
    if not isinstance(views, list) or not views:
        raise doc.error("views", f"must be a list of views among {', '.join(VIEW_NAMES)}")
    for i, v in enumerate(views):
        if v not in VIEW_NAMES:
            raise doc.error(f"views[{i}]", f"unknown view {v!r} (allowed: {', '.join(VIEW_NAMES)})")
        if views.index(v) != i:
            raise doc.error(f"views[{i}]", f"view {v!r} is given twice")

    raw_ch = raw.get("choices") or []
    if not isinstance(raw_ch, list):
        raise doc.error("choices", "must be a list")
    choices = tuple(_choice(doc, c, i) for i, c in enumerate(raw_ch))
    for i, c in enumerate(choices):
        if [x.name for x in choices].index(c.name) != i or c.name in dict(scenario.fixed):
            raise doc.error(f"choices[{i}].name", f"{c.name!r} is given twice")

    actions, hold = _actions_and_hold(doc, raw, views, {s.name for s in sliders})
    raw_ex = raw.get("exercises") or []
    if not isinstance(raw_ex, list):
        raise doc.error("exercises", "must be a list")
    by_name = {s.name: s for s in sliders}
    exercises = tuple(_exercise(doc, e, i, by_name, {c.name: c for c in choices}) for i, e in enumerate(raw_ex))
    if exercises and "exercise" not in views:
        raise doc.error("views", "the lesson has exercises: add the view 'exercise'")

    try:
        body_md = markdown_with_mathml(body)
    except MathError as exc:
        line = body_line + body.count("\n", 0, exc.offset)
        raise LessonError(f"{where}:{line}: field 'body': {exc}") from None
    return Lesson(lesson_id, chapter, title, raw["robot"], scenario, sliders, tuple(views), exercises,
                  body_md, path, choices, actions, hold)


def _actions_and_hold(doc: _Doc, raw: dict, views: list, sliders: set) -> tuple[tuple, tuple]:
    actions = raw.get("actions") or []
    if not isinstance(actions, list):
        raise doc.error("actions", f"must be a list of actions among {', '.join(ACTIONS)}")
    for i, name in enumerate(actions):
        if name not in ACTIONS or actions.index(name) != i:
            raise doc.error(f"actions[{i}]", f"unknown or repeated action {name!r} (allowed: {', '.join(ACTIONS)})")
        missing = [s for s in ACTIONS[name] if s not in sliders]
        if missing:
            raise doc.error(f"actions[{i}]", f"{name!r} sets the slider(s) {', '.join(missing)}: add them")
    if actions and "actions" not in views:
        raise doc.error("views", "the lesson has actions: add the view 'actions'")
    hold = raw.get("hold") or {}
    if not isinstance(hold, dict):
        raise doc.error("hold", "must be a mapping view: {gain: value}")
    out = []
    for view, gains in hold.items():
        if view not in HOLDABLE or view not in views:
            raise doc.error(f"hold.{view}", f"must be one of the lesson's views among {', '.join(HOLDABLE)}")
        if not isinstance(gains, dict) or not gains:
            raise doc.error(f"hold.{view}", "must be a mapping gain: value")
        for g, v in gains.items():
            if g not in HOLDABLE[view]:
                raise doc.error(f"hold.{view}.{g}", f"{view} may hold {', '.join(HOLDABLE[view])}, not {g!r}")
            _in_spec(doc, g, _number(doc, v, f"hold.{view}.{g}"), f"hold.{view}.{g}")
        out.append((view, tuple((g, float(v)) for g, v in gains.items())))
    return tuple(actions), tuple(out)


def load_lessons(directory: Path = LESSONS_DIR) -> dict[str, Lesson]:
    """Every lessons/*.md, in the course's order (chapter, then id). Raises LessonError on the
    first malformed file (so the server does not start with a broken lesson)."""
    directory = Path(directory)
    files = sorted(directory.glob("*.md"))
    if not files:
        raise LessonError(f"{_show(directory)}:0: field '(directory)': no lesson files (*.md)")
    lessons = [load_lesson(p) for p in files]
    lessons.sort(key=lambda le: (chapter_key(le.chapter), le.id))
    return {le.id: le for le in lessons}

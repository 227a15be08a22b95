"""The lesson's exercises checked against a run: for each, every condition's value and whether it
holds, the typed answer (if the exercise asks for one) and whether it is right, whether the sliders
hold the values the exercise gives, and whether the exercise passes. Data only; the page writes it
out with app.figures.exercises."""
from __future__ import annotations

import math
from dataclasses import dataclass

from app.experiments.registry import get


@dataclass(frozen=True)
class ConditionState:
    label: str
    unit: str
    value: float | None
    passed: bool
    wanted: str                      # the check in words ("1 ± 0.02", "≤ 0.05")
    undefined: str = ""              # what value None means (the quantity's own words)


@dataclass(frozen=True)
class AnswerState:
    label: str                       # the box's label, e.g. "K_d [V·s/rad]"
    typed: float | None              # None: nothing typed yet
    passed: bool


@dataclass(frozen=True)
class ExerciseState:
    number: int                      # from 1
    question: str
    conditions: tuple[ConditionState, ...]
    answer: AnswerState | None
    given: dict[str, float | str]    # the values the exercise holds (slider name → SI value, choice → text)
    missing: tuple[str, ...]         # given values the sliders do not hold (slider names)
    waiting: bool                    # a simulated quantity while the simulation is not ready
    passed: bool

    @property
    def value(self) -> float | None:
        """The first condition's value (the only one of most exercises)."""
        return self.conditions[0].value if self.conditions else None


def given_unmet(lesson, given: tuple[tuple[str, float | str], ...], values: dict) -> list[str]:
    """Names of the exercise's held values that the sliders (within half a step) or the choices
    (the same text) do not hold."""
    def unmet(name, v) -> bool:
        have = values.get(name)
        if isinstance(v, str):
            return have != v
        if not isinstance(have, (int, float)) or math.isnan(have):
            return True
        return abs(have - v) > 0.5 * lesson.slider(name).step + 1e-12
    return [name for name, v in given if unmet(name, v)]


def evaluate(lesson, a, s, values: dict[str, float], answers: dict[int, float | None] | None = None
             ) -> list[ExerciseState]:
    """Every exercise of the lesson at the analysis a and the simulation s (None: not ready);
    answers: what the student typed, by exercise index from 0 (absent or None: nothing typed)."""
    quantities = get(lesson.scenario.experiment).quantities
    answers = answers or {}
    out = []
    for i, ex in enumerate(lesson.exercises):
        missing = tuple(given_unmet(lesson, ex.given, values))
        conditions, waiting = [], False
        for c in ex.checks:
            q = quantities[c.quantity]
            value = q.get(a, s)
            waiting |= q.kind == "sim" and s is None
            conditions.append(ConditionState(q.label, q.unit, value, c.passes(value), c.describe(), q.undefined))
        answer = None
        if ex.answer is not None:
            q = quantities[ex.answer.quantity]
            waiting |= q.kind == "sim" and s is None
            typed = answers.get(i)
            answer = AnswerState(ex.answer.label, typed, ex.answer.passes(typed, q.get(a, s)))
        passed = (not missing and not waiting and all(c.passed for c in conditions)
                  and (answer is None or answer.passed))
        out.append(ExerciseState(i + 1, ex.question, tuple(conditions), answer, dict(ex.given), missing, waiting,
                                 passed))
    return out

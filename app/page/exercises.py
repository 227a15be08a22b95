"""The lesson's exercises checked against a run: for each, the quantity's value, whether the
sliders hold the values the exercise gives, and whether the check passes. Data only; the page
writes it out with app.figures.exercises."""
from __future__ import annotations

import math
from dataclasses import dataclass

from app.experiments.registry import get


@dataclass(frozen=True)
class ExerciseState:
    number: int                      # from 1
    question: str
    label: str
    unit: str
    value: float | None
    given: dict[str, float | str]    # the values the exercise holds (slider name → SI value, choice → text)
    missing: tuple[str, ...]         # given values the sliders do not hold (slider names)
    waiting: bool                    # a simulated quantity while the simulation is not ready
    passed: bool
    wanted: str                      # the check in words ("= 1 ± 0.02", "≤ 0.05")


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


def evaluate(lesson, a, s, values: dict[str, float]) -> list[ExerciseState]:
    """Every exercise of the lesson at the analysis a and the simulation s (None: not ready)."""
    quantities = get(lesson.scenario.experiment).quantities
    out = []
    for i, ex in enumerate(lesson.exercises, 1):
        q = quantities[ex.check.quantity]
        missing = tuple(given_unmet(lesson, ex.given, values))
        value = q.get(a, s)
        waiting = q.kind == "sim" and s is None
        passed = not missing and not waiting and ex.check.passes(value)
        out.append(ExerciseState(i, ex.question, q.label, q.unit, value, dict(ex.given), missing, waiting, passed,
                                 ex.check.describe()))
    return out

"""Exercises evaluated as the page evaluates them, at any slider values: the lesson's values
become a request of its experiment type, the analysis and (when an exercise checks a simulated
quantity) the simulation, then app.page.exercises.evaluate with the values the analysis ran
with. Runs are cached by (lesson, values), since many probes share them."""
from __future__ import annotations

import functools

from app.experiments.registry import get
from app.lessons import load_lessons
from app.page.exercises import evaluate

LESSONS = load_lessons()


def _needs_sim(lesson) -> bool:
    quantities = get(lesson.scenario.experiment).quantities
    names = [c.quantity for ex in lesson.exercises for c in ex.checks]
    names += [ex.answer.quantity for ex in lesson.exercises if ex.answer is not None]
    return any(quantities[n].kind == "sim" for n in names)


@functools.lru_cache(maxsize=512)
def _run(lesson_id: str, items: tuple):
    lesson = LESSONS[lesson_id]
    etype = get(lesson.scenario.experiment)
    a = etype.analyse(etype.from_lesson(lesson, dict(items)))
    s = etype.simulation(a, *etype.run_job(a.exp)) if _needs_sim(lesson) else None
    return a, s


def values_for(lesson_id: str, i: int | None = None, **changes) -> dict:
    """The lesson's initial values, exercise i's given values (i from 0), then the changes."""
    lesson = LESSONS[lesson_id]
    given = dict(lesson.exercises[i].given) if i is not None else {}
    return {**lesson.initial_values(), **given, **changes}


def states(lesson_id: str, values: dict, answers: dict | None = None):
    """(analysis, simulation, the exercise states) at these slider/choice values; answers: the
    numbers typed into the exercises' answer boxes (exercise index from 0 → value)."""
    lesson = LESSONS[lesson_id]
    a, s = _run(lesson_id, tuple(sorted(values.items())))
    etype = get(lesson.scenario.experiment)
    return a, s, evaluate(lesson, a, s, etype.values_of(a), answers or {})


def passes(lesson_id: str, i: int, answer: float | None = None, **changes) -> bool:
    """Whether exercise i (from 0) passes at its given values with the changes (and the typed answer)."""
    answers = {} if answer is None else {i: answer}
    return states(lesson_id, values_for(lesson_id, i, **changes), answers)[2][i].passed


def state(lesson_id: str, i: int, answer: float | None = None, **changes):
    answers = {} if answer is None else {i: answer}
    return states(lesson_id, values_for(lesson_id, i, **changes), answers)[2][i]


def probes(lesson_id: str, i: int):
    """The probes of exercise i: (where, values) at the initial values with the given ones, then
    with each slider not given at its min and at its max, and each choice not given at each option."""
    lesson = LESSONS[lesson_id]
    base = values_for(lesson_id, i)
    given = dict(lesson.exercises[i].given)
    out = [("initial values", base)]
    for sl in lesson.sliders:
        if sl.name not in given:
            out += [(f"{sl.name} = {sl.min:g} (min)", {**base, sl.name: sl.min}),
                    (f"{sl.name} = {sl.max:g} (max)", {**base, sl.name: sl.max})]
    for ch in lesson.choices:
        if ch.name not in given:
            out += [(f"{ch.name} = {o}", {**base, ch.name: o}) for o in ch.options if o != base[ch.name]]
    return out


def passes_at_ends(lesson_id: str) -> list[str]:
    """Every (exercise, probe) of the lesson where the exercise passes without typed answers: each is a defect."""
    found = []
    for i, _ in enumerate(LESSONS[lesson_id].exercises):
        for where, values in probes(lesson_id, i):
            if states(lesson_id, values)[2][i].passed:
                found.append(f"{lesson_id} exercise {i + 1} passes at {where}")
    return found

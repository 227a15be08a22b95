"""A student's progress in one lesson, kept by their browser (localStorage): the slider and choice
values, the exercises done, and the numbers typed in the answer boxes. A reload, Previous/Next or
the picker bring the student back to where they were; "Reset this lesson" forgets it.

What comes back from the browser is data a student (or anyone) can edit, so `decode` trusts none
of it: JSON only, at most MAX_CHARS, only the lesson's own slider names with finite numbers
(clamped to the slider's range), only its choices' options, only its exercises' indices, only
finite typed answers. Anything else is dropped — never an error, never a path or code.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

PREFIX = "armlab.progress."     # + the lesson id: one localStorage item per lesson
MAX_CHARS = 20_000


@dataclass
class Progress:
    values: dict[str, float | str] = field(default_factory=dict)   # slider → SI value, choice → option
    done: set[int] = field(default_factory=set)                    # exercise indices (from 0) once passed
    answers: dict[int, float] = field(default_factory=dict)        # exercise index → the number typed


def key(lesson_id: str) -> str:
    return PREFIX + lesson_id


def encode(p: Progress) -> str:
    return json.dumps({"values": p.values, "done": sorted(p.done),
                       "answers": {str(i): v for i, v in sorted(p.answers.items())}},
                      separators=(",", ":"), allow_nan=False)


def _finite(x) -> float | None:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def decode(lesson, text) -> Progress:
    """The lesson's progress in `text` (a localStorage item, or None), keeping only what is valid."""
    out = Progress()
    if not isinstance(text, str) or len(text) > MAX_CHARS:
        return out
    try:
        raw = json.loads(text)
    except ValueError:
        return out
    if not isinstance(raw, dict):
        return out
    values = raw.get("values")
    if isinstance(values, dict):
        sliders = {s.name: s for s in lesson.sliders}
        choices = {c.name: c for c in lesson.choices}
        for name, v in values.items():
            if name in sliders and (x := _finite(v)) is not None:
                out.values[name] = sliders[name].clamp(x)
            elif name in choices and isinstance(v, str) and v in choices[name].options:
                out.values[name] = v
    n = len(lesson.exercises)
    done = raw.get("done")
    if isinstance(done, list):
        out.done = {i for i in done if isinstance(i, int) and not isinstance(i, bool) and 0 <= i < n}
    answers = raw.get("answers")
    if isinstance(answers, dict):
        for i, v in answers.items():
            if isinstance(i, str) and i.isdigit() and int(i) < n and lesson.exercises[int(i)].answer is not None \
                    and (x := _finite(v)) is not None:
                out.answers[int(i)] = x
    return out

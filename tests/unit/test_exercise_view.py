"""The exercise folder: several conditions each shown with its value, a typed answer checked at
once against the last run, through ExerciseView with a stand-in GUI (no browser)."""
from __future__ import annotations

import contextlib

from exercise_probe import LESSONS, states, values_for
from app import figures
from app.ui.views import ViewContext
from app.ui.views.core import ExerciseView


class _Handle:
    def __init__(self, label=None, value=None):
        self.label, self.value, self.content, self.updates = label, value, None, []

    def on_update(self, fn):
        self.updates.append(fn)
        return fn

    def remove(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class _Gui:
    def __init__(self):
        self.markdowns, self.numbers = [], []

    def add_folder(self, label):
        return _Handle(label)

    def add_markdown(self, content):
        h = _Handle()
        h.content = content
        self.markdowns.append(h)
        return h

    def add_number(self, label, initial_value, **kw):
        h = _Handle(label, initial_value)
        h.kw = kw
        self.numbers.append(h)
        return h


class _Client:
    def __init__(self):
        self.gui = _Gui()


def test_the_answer_box_checks_what_is_typed_against_the_last_run():
    le = LESSONS["accuracy"]
    client = _Client()
    view = ExerciseView(ViewContext(client, le, contextlib.nullcontext, lambda title: contextlib.nullcontext()))
    assert [n.label for n in client.gui.numbers] == ["v at the step [V]"]   # one box: exercise 3's
    box = client.gui.numbers[0]
    assert box.kw["step"] < 0.02 * 2400
    a, s, _ = states("accuracy", values_for("accuracy", 2, v_max=170))
    view.simulated(a, s)
    text = client.gui.markdowns[2].content
    assert "Type your answer in the box v at the step [V]" in text and not view.passed[2]
    assert "✓ 2 % settling time of the simulated robot" in text            # the condition holds, shown with its value
    box.value = 2400.0
    box.updates[0](None)
    assert view.passed[2] and "✓ Right: your answer v at the step [V] = 2400" in client.gui.markdowns[2].content
    box.value = 40.0                                                       # v_max is not what the design assumed
    box.updates[0](None)
    assert not view.passed[2] and "○ Not yet right" in client.gui.markdowns[2].content


def test_each_condition_is_shown_with_its_value_and_band():
    le = LESSONS["geared-joint"]
    a, s, st = states("geared-joint", values_for("geared-joint", 2, Ki=800))
    text, ok = figures.exercises(le, st)[2]
    assert not ok
    lines = text.split("\n\n")[1:]
    assert lines[0].startswith("✓ |θ* − θ| at the end of the simulation") and "(wanted ≤ 0.001 rad)" in lines[0]
    assert lines[1].startswith("○ overshoot of the simulated robot = ") and "(wanted ≤ 10 %)" in lines[1]
    a, s, st = states("geared-joint", values_for("geared-joint", 2, Ki=90))
    text, ok = figures.exercises(le, st)[2]
    assert ok and "✓ Done." in text and text.count("✓") == 3


def test_an_exercise_may_hold_a_choice():
    """joint-step's values_of carries the anti-windup, as the page's evaluate needs for a given choice."""
    from app.experiments import joint_step
    from app.page.exercises import given_unmet

    le = LESSONS["pid"]
    a = joint_step.analyse(joint_step.from_lesson(le, {**le.initial_values(), "antiwindup": "clamp"}))
    values = joint_step.values_of(a)
    assert values["antiwindup"] == "clamp"
    assert given_unmet(le, (("antiwindup", "clamp"), ("step", 10.0)), values) == []
    assert given_unmet(le, (("antiwindup", "backcalc"),), values) == ["antiwindup"]

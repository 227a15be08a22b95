"""Lesson files: every shipped lesson loads and computes; malformed files are refused with the
file, the line and the field; math becomes MathML."""
from __future__ import annotations

import re
import textwrap

import pytest

from app import LESSONS_DIR
from app.experiments.joint_step import JOINT_STEP_PARAMS, QUANTITIES
from app.lessons import VIEW_NAMES, LessonError, chapter_key, load_lesson, load_lessons, \
    markdown_with_mathml

GOOD = """\
---
id: {id}
chapter: "I.2.2"
title: A test lesson
robot: pendulum
scenario:
  experiment: joint-step
  joint: 1
  controller: tacho
sliders:
  - {{name: Kp, symbol: K_p, unit: V/rad, min: 1, max: 50, step: 0.5, initial: 20}}
  - {{name: Kd, symbol: K_d, unit: V·s/rad, min: 0, max: 1, step: 0.01, initial: 0.1}}
  - {{name: step, symbol: θ*, unit: rad, min: 0.1, max: 5, step: 0.1, initial: 1}}
views: [arm, step_response, readout, exercise]
exercises:
  - question: Set $\\zeta = 1$.
    check: {{quantity: zeta, target: 1, tol: 0.02}}
---
Some text with $K_p$ and

$$\\frac{{r d_0}}{{K_p K_m / R}}$$
"""


def write(tmp_path, text: str, name: str = "t-lesson") -> object:
    path = tmp_path / f"{name}.md"
    path.write_text(text, encoding="utf-8")
    return path


def refusal(tmp_path, text: str, name: str = "t-lesson") -> str:
    with pytest.raises(LessonError) as info:
        load_lesson(write(tmp_path, text, name))
    return str(info.value)


def line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


# --- the shipped lessons ------------------------------------------------------------------------
def test_every_lesson_file_loads():
    lessons = load_lessons()
    files = sorted(p.stem for p in LESSONS_DIR.glob("*.md"))
    assert sorted(lessons) == files and len(files) >= 2
    keys = [chapter_key(le.chapter) for le in lessons.values()]
    assert keys == sorted(keys)                               # the course's order
    from app.experiments.registry import get

    for le in lessons.values():
        assert le.label.startswith(le.chapter) and le.title in le.label
        for s in le.sliders:
            spec = get(le.scenario.experiment).params[s.name]
            assert spec.lo <= s.min < s.max <= spec.hi and s.min <= s.initial <= s.max
        assert "<math" in le.body and not re.search(r"(?<!\\)\$", le.body)


def test_registries_match_the_ui():
    from app.experiments.registry import TYPES, get
    from app.ui.views import VIEWS

    assert set(VIEWS) == set(VIEW_NAMES)
    assert get("joint-step").quantities is QUANTITIES
    for etype in TYPES.values():
        for name, q in etype.quantities.items():
            assert q.name == name and q.kind in ("linear", "sim") and q.label and callable(q.get)


def test_every_lesson_computes_at_its_initial_values():
    from app import figures
    from app.experiments.registry import get
    from app.page import exercises

    for le in load_lessons().values():
        etype = get(le.scenario.experiment)
        a = etype.analyse(etype.from_lesson(le, le.initial_values()))
        s = etype.simulation(a, *etype.run_job(a.exp))
        assert s.metrics["stable"] and getattr(a, "stable", True)
        for name, q in etype.quantities.items():
            value = q.get(a, s)
            assert value is None or value == value          # never NaN
        states = exercises.evaluate(le, a, s, etype.values_of(a))
        assert len(figures.exercises(le, states)) == len(le.exercises)


def test_first_lesson_is_the_geared_joint():
    le = load_lessons()["geared-joint"]
    assert le.robot == "puma560" and le.scenario.joint == 2 and le.scenario.controller == "pid"
    assert {s.name for s in le.sliders} >= {"Kp", "Kd", "Ki", "r", "J_eff", "step"}
    assert {"arm", "step_response", "root_locus_kp", "bode", "readout", "exercise"} <= set(le.views)
    assert any(e.check.quantity == "zeta" and e.check.target == 1.0 for e in le.exercises)
    assert le.slider("Kp").label == "K_p [V/rad]"


def test_a_good_file_loads(tmp_path):
    le = load_lesson(write(tmp_path, GOOD.format(id="t-lesson")))
    assert le.id == "t-lesson" and le.chapter == "I.2.2" and len(le.sliders) == 3
    assert le.exercises[0].check.passes(1.01) and not le.exercises[0].check.passes(1.05)
    assert le.initial_values() == {"Kp": 20.0, "Kd": 0.1, "step": 1.0}


# --- refusals: file, line, field ----------------------------------------------------------------
def test_bad_yaml(tmp_path):
    text = GOOD.format(id="t-lesson").replace("title: A test lesson", "title: [unclosed")
    msg = refusal(tmp_path, text)
    assert msg.startswith(f"{tmp_path / 't-lesson.md'}:") or "t-lesson.md:" in msg
    line = int(re.match(r".*?t-lesson\.md:(\d+):", msg).group(1))
    assert abs(line - line_of(text, "title: [unclosed")) <= 1, msg
    assert "not valid YAML" in msg and "field '" in msg


def test_unknown_field(tmp_path):
    text = GOOD.format(id="t-lesson").replace("robot: pendulum", "robot: pendulum\ncolour: blue")
    msg = refusal(tmp_path, text)
    assert f"t-lesson.md:{line_of(text, 'colour: blue')}: field 'colour': unknown field" in msg


def test_unknown_slider_field(tmp_path):
    text = GOOD.format(id="t-lesson").replace("initial: 0.1}", "initial: 0.1, colour: red}")
    msg = refusal(tmp_path, text)
    assert f"t-lesson.md:{line_of(text, 'colour: red')}: field 'sliders[1].colour'" in msg


def test_slider_out_of_the_parameter_range(tmp_path):
    text = GOOD.format(id="t-lesson").replace("min: 0.1, max: 5,", "min: 0.1, max: 5000,")
    msg = refusal(tmp_path, text)
    assert f"t-lesson.md:{line_of(text, 'max: 5000')}: field 'sliders[2].max'" in msg
    assert "outside the range of step" in msg and "1000" in msg


def test_slider_initial_outside_its_range(tmp_path):
    text = GOOD.format(id="t-lesson").replace("step: 0.5, initial: 20", "step: 0.5, initial: 80")
    msg = refusal(tmp_path, text)
    assert f"t-lesson.md:{line_of(text, 'initial: 80')}: field 'sliders[0].initial'" in msg


def test_unknown_slider_parameter(tmp_path):
    text = GOOD.format(id="t-lesson").replace("name: Kd,", "name: Kdd,")
    msg = refusal(tmp_path, text)
    assert f"t-lesson.md:{line_of(text, 'Kdd')}: field 'sliders[1].name': unknown parameter 'Kdd'" in msg


def test_unknown_view(tmp_path):
    text = GOOD.format(id="t-lesson").replace("views: [arm, step_response,", "views: [arm, nyquist,")
    msg = refusal(tmp_path, text)
    assert f"t-lesson.md:{line_of(text, 'nyquist')}: field 'views[1]': unknown view 'nyquist'" in msg


def test_unknown_quantity_and_bad_check(tmp_path):
    text = GOOD.format(id="t-lesson").replace("quantity: zeta,", "quantity: happiness,")
    msg = refusal(tmp_path, text)
    assert f":{line_of(text, 'happiness')}: field 'exercises[0].check.quantity'" in msg
    text = GOOD.format(id="t-lesson").replace("target: 1, tol: 0.02", "target: 1")
    assert "field 'exercises[0].check': give target and tol together" in refusal(tmp_path, text)


CHECKS = """\
  - question: Settle fast, without overshoot.
    check:
      - {{quantity: settling_time, max: 0.3}}
      - {{quantity: overshoot_pct, min: 0, max: 5}}
  - question: Type the voltage at the step.
    answer: {{quantity: step_voltage_pred, rel: 0.02, label: "v [V]"}}
---
"""


def with_checks(extra: str = CHECKS) -> str:
    """GOOD with two more exercises: a list of conditions, and a typed answer."""
    head, _, body = GOOD.format(id="t-lesson").partition("---\nSome text")
    return head + extra.format() + "Some text" + body


def test_a_list_of_conditions_and_a_typed_answer_load(tmp_path):
    le = load_lesson(write(tmp_path, with_checks()))
    both, typed = le.exercises[1], le.exercises[2]
    assert [c.quantity for c in both.checks] == ["settling_time", "overshoot_pct"] and both.answer is None
    assert both.checks[1].passes(4.9) and not both.checks[1].passes(5.1) and not both.checks[1].passes(-0.1)
    assert typed.checks == () and typed.answer.quantity == "step_voltage_pred" and typed.answer.label == "v [V]"
    assert typed.answer.passes(101.9, 100.0) and not typed.answer.passes(102.1, 100.0)
    assert not typed.answer.passes(None, 100.0) and not typed.answer.passes(100.0, None)
    assert le.exercises[0].check is le.exercises[0].checks[0]      # one condition: the mapping as before


@pytest.mark.parametrize("old, new, field, words", [
    ("settling_time, max: 0.3", "happiness, max: 0.3", "exercises[1].check[0].quantity", "unknown quantity 'happiness'"),
    ("min: 0, max: 5}", "min: 9, max: 5}", "exercises[1].check[1].max", "must be above min = 9"),
    ("min: 0, max: 5}", "min: 0, max: 5, colour: red}", "exercises[1].check[1].colour", "unknown field"),
    ("rel: 0.02,", "rel: 2,", "exercises[2].answer.rel", "must be > 0 and < 1"),
    ("rel: 0.02,", "tol: 1, rel: 0.02,", "exercises[2].answer", "give tol"),
    (', label: "v [V]"', "", "exercises[2].answer", "missing field 'label'"),
    ("quantity: step_voltage_pred", "quantity: happiness", "exercises[2].answer.quantity", "unknown quantity"),
])
def test_bad_conditions_and_answers_are_refused_with_their_line(tmp_path, old, new, field, words):
    text = with_checks()
    assert text.count(old) == 1
    text = text.replace(old, new)
    msg = refusal(tmp_path, text)
    assert f"t-lesson.md:{line_of(text, new or 'Type the voltage') + (1 if not new else 0)}: field '{field}'" in msg, msg
    assert words in msg, msg


def test_an_exercise_needs_a_check_or_an_answer(tmp_path):
    text = with_checks().replace("    answer: {quantity: step_voltage_pred, rel: 0.02, label: \"v [V]\"}\n", "")
    msg = refusal(tmp_path, text)
    assert f"t-lesson.md:{line_of(text, 'Type the voltage')}: field 'exercises[2]': give a check" in msg
    text = with_checks().replace("    check:\n      - {quantity: settling_time, max: 0.3}\n"
                                 "      - {quantity: overshoot_pct, min: 0, max: 5}\n", "    check: []\n")
    msg = refusal(tmp_path, text)
    assert f"t-lesson.md:{line_of(text, 'check: []')}: field 'exercises[1].check': must be a condition" in msg


def test_missing_field_and_wrong_id(tmp_path):
    text = GOOD.format(id="t-lesson").replace("title: A test lesson\n", "")
    assert "field '(front matter)': missing field 'title'" in refusal(tmp_path, text)
    msg = refusal(tmp_path, GOOD.format(id="other"))
    assert ":2: field 'id': must be the file's name" in msg


def test_joint_controller_robot_are_checked(tmp_path):
    msg = refusal(tmp_path, GOOD.format(id="t-lesson").replace("joint: 1", "joint: 3"))
    assert "field 'scenario.joint'" in msg and "1 … 1" in msg
    msg = refusal(tmp_path, GOOD.format(id="t-lesson").replace("controller: tacho", "controller: magic"))
    assert "field 'scenario.controller'" in msg
    msg = refusal(tmp_path, GOOD.format(id="t-lesson").replace("robot: pendulum", "robot: r2d2"))
    assert "field 'robot': unknown robot 'r2d2'" in msg


def test_unbalanced_math_in_body_names_its_line(tmp_path):
    text = GOOD.format(id="t-lesson") + "\nA price of $5 is not math.\n"
    msg = refusal(tmp_path, text)
    assert f"t-lesson.md:{line_of(text, 'A price of')}: field 'body': unbalanced $" in msg


def test_no_front_matter(tmp_path):
    assert "t-lesson.md:1: field '(front matter)'" in refusal(tmp_path, "# Just markdown\n")


# --- math ---------------------------------------------------------------------------------------
def test_mathml_conversion():
    out = markdown_with_mathml(r"Inline $\theta^* - \theta$ and display $$\varepsilon_{\mathrm{pos}} = "
                               r"\frac{r d_0}{K_p K_m / R}$$ done.")
    assert out.count("<math") == 2 and 'display="block"' in out and 'display="inline"' in out
    assert "$" not in out
    assert "<mfrac>" in out and "&#x003B8;" in out            # θ
    # nothing inside the MathML that Markdown would read as emphasis or a link
    inner = re.findall(r">([^<]+)<", out)
    assert not any(c in t for t in inner for c in "*_[]`")


def test_dollars_code_and_escapes():
    assert markdown_with_mathml(r"costs \$5") == "costs $5"
    assert markdown_with_mathml("`$x$` stays") == "`$x$` stays"
    with pytest.raises(ValueError):
        markdown_with_mathml("one $ alone")

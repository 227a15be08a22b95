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
from app.lessons.load import load_lesson, load_lessons
from app.lessons.model import (ACTIONS, HOLDABLE, VIEW_NAMES, Answer, Check, Choice, Exercise, Lesson, LessonError,
                               Scenario, Slider, chapter_key)
from app.mathml import MathError, markdown_with_mathml  # noqa: F401  (re-exported)

__all__ = ["ACTIONS", "HOLDABLE", "VIEW_NAMES", "Answer", "Check", "Choice", "Exercise", "Lesson", "LessonError",
           "Scenario", "Slider", "chapter_key", "load_lesson", "load_lessons"]

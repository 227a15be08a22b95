"""The exercises of the PID and state-space lessons pass only at their answer: each check fails at
the initial values with the exercise's given values, and at each end of every other slider and
at every other option of each choice; it passes at the answer computed from the course's
formulas (by hand here, not by the page's own tuning code)."""
from __future__ import annotations

import math

import pytest

from app.experiments import joint_step
from app.lessons import load_lessons
from app.page import exercises

LESSONS = load_lessons()

# the pendulum, by hand (robots/pendulum.urdf, pendulum.yaml): rod m = 2 kg, l = 0.45 m
M, HALF_L, G0, D11 = 2.0, 0.225, 9.81, 0.1352
R, KM, KB, JM, BM, GEAR = 1.6, 0.228, 0.228, 200e-6, 0.817e-3, 0.01
J_EFF = JM + GEAR**2 * D11
B_EFF = BM + KB * KM / R


def _on_step(value: float, step: float) -> float:
    return round(value / step) * step


def _so_gains(a_factor: float = 2.0) -> dict:
    """The symmetric optimum: k' = 1/(a K_v T_1), T_i' = a² T_1; parallel K_p = k', K_i = k'/T_i'."""
    Kv, T1 = KM / (R * B_EFF), J_EFF / B_EFF
    k = 1 / (a_factor * Kv * T1)
    return {"Kp": k, "Ki": k / (a_factor**2 * T1), "Kd": 0.0}


def _pid_answers() -> list[dict]:
    le = LESSONS["pid"]
    kd = 12.0**2 / (4 * 400.0)                                  # T_i = 4 T_d: K_d = K_p²/(4 K_i)
    d0 = M * G0 * HALF_L * math.sin(GEAR * 10.0)                # gravity at the end of the 10 rad step
    kp = GEAR * d0 * R / (0.002 * KM)                           # ε_pos = r d0/(K_p K_m/R) = 0.002
    so = _so_gains()
    return [
        {"Kd": _on_step(kd, le.slider("Kd").step)},
        {"Kp": _on_step(kp, le.slider("Kp").step)},
        {"Kp": _on_step(so["Kp"], 0.01), "Ki": _on_step(so["Ki"], 1.0)},
        {"step": 7.5},              # clamping: the overshoot falls with the step, below 10 % from 7.5 rad
        {"prefilter": "on"},        # and the typed T_i' = K_p/K_i (TYPED)
    ]


TYPED = {("pid", 4): 18.23 / 711}   # what the student types where an exercise asks for a number


def _ss_answers() -> list[dict]:
    """LQR on J θ̈ + B_eff θ̇ = (K_m/R) v, a = B_eff/J, b = K_m/(R J), Q = diag(q1, q2), R_u = 1:
    K₁ = √q1 and (a + b K₂)² = a² + 2 b K₁ + b² q2, so the closed loop s² + (a + b K₂) s + b K₁."""
    a, b = B_EFF / J_EFF, KM / (R * J_EFF)
    k1 = 4 * a**2 / b                                           # ζ = 0.75 with q2 = 0: b K₁ = 4 a²
    k1b = math.sqrt(10000.0)
    q2 = (2 * b * k1b - a**2) / b**2                            # ζ = 1: (a + b K₂)² = 4 b K₁
    return [{"Q_theta": _on_step(k1**2, 10.0)}, {"Q_omega": _on_step(q2, 0.01)}, {"obs_factor": 5.6}]


ANSWERS = {"pid": _pid_answers(), "state-space": _ss_answers()}


def _value(le, ex, values: dict):
    a = joint_step.analyse(joint_step.from_lesson(le, values))
    q = joint_step.QUANTITIES[ex.check.quantity]
    s = joint_step.simulate_analysis(a) if q.kind == "sim" else None
    return q.get(a, s)


def _ends(le, ex, answer: dict) -> list[tuple[str, object]]:
    """Every (name, value) to try: both ends of each slider and every option of each choice the
    exercise leaves free, but not the answer's own value."""
    given = dict(ex.given)
    out = []
    for s in le.sliders:
        if s.name not in given:
            out += [(s.name, s.min), (s.name, s.max)]
    for c in le.choices:
        if c.name not in given:
            out += [(c.name, o) for o in c.options if o != answer.get(c.name)]
    return out


CASES = [(lid, i) for lid in ANSWERS for i in range(len(LESSONS[lid].exercises))]


def test_every_exercise_has_its_answer():
    for lid, answers in ANSWERS.items():
        assert len(answers) == len(LESSONS[lid].exercises), lid


@pytest.mark.parametrize("lesson_id, i", CASES)
def test_the_check_passes_at_the_answer(lesson_id, i):
    le = LESSONS[lesson_id]
    ex = le.exercises[i]
    values = {**le.initial_values(), **dict(ex.given), **ANSWERS[lesson_id][i]}
    assert not exercises.given_unmet(le, ex.given, values)
    value = _value(le, ex, values)
    assert ex.check.passes(value), f"{lesson_id} exercise {i + 1}: {value} at the answer, want {ex.check.describe()}"
    # and as the page judges it: from the values the analysis ran with (choices included)
    a = joint_step.analyse(joint_step.from_lesson(le, values))
    s = joint_step.simulate_analysis(a) if joint_step.QUANTITIES[ex.check.quantity].kind == "sim" else None
    typed = TYPED.get((lesson_id, i))
    state = exercises.evaluate(le, a, s, joint_step.values_of(a), {i: typed})[i]
    assert state.passed and not state.missing, state
    if typed is not None:                            # the number matters: a wrong one fails
        assert not exercises.evaluate(le, a, s, joint_step.values_of(a), {i: 2 * typed})[i].passed
        assert not exercises.evaluate(le, a, s, joint_step.values_of(a))[i].passed


# Q_θ = 0 gives the LQR no gain: the lesson's own run stays at rest and python-control's
# step_info divides by its zero final value (simulate.metrics; reported, not ours to change here)
@pytest.mark.filterwarnings("ignore:invalid value encountered in divide:RuntimeWarning")
@pytest.mark.parametrize("lesson_id, i", CASES)
def test_the_check_fails_at_the_start_and_at_every_end(lesson_id, i):
    le = LESSONS[lesson_id]
    ex = le.exercises[i]
    start = {**le.initial_values(), **dict(ex.given)}
    value = _value(le, ex, start)
    assert not ex.check.passes(value), f"{lesson_id} exercise {i + 1} passes at the start ({value})"
    for name, end in _ends(le, ex, ANSWERS[lesson_id][i]):
        value = _value(le, ex, {**start, name: end})
        assert not ex.check.passes(value), f"{lesson_id} exercise {i + 1} passes at {name} = {end} ({value})"


def test_the_answers_are_the_pages_own_tuning():
    """The hand formulas above against the page's symmetric optimum and its pendulum."""
    from app.experiments.joint_step import designs
    le = LESSONS["pid"]
    a = joint_step.analyse(joint_step.from_lesson(le, le.initial_values()))
    assert a.loop.J_eff == pytest.approx(J_EFF, rel=1e-9) and a.actuator.B_eff == pytest.approx(B_EFF, rel=1e-12)
    so = designs.symmetric_optimum_of(a, 2.0).parallel
    assert (so.Kp, so.Ki) == pytest.approx((_so_gains()["Kp"], _so_gains()["Ki"]), rel=1e-9)
    q1 = a.q0.copy()
    q1[0] += GEAR * 10.0
    assert a.exp.robot.gravity(q1)[0] == pytest.approx(M * G0 * HALF_L * math.sin(GEAR * 10.0), rel=1e-6)

"""The Joint data panel: the stepped joint's constants as the page simulates them (the robot file's,
with the lesson's fixed values and sliders applied), on every joint-step lesson."""
from __future__ import annotations

import pytest

from app import figures
from app.experiments import joint_step
from app.experiments.joint_step import plots
from app.lessons import load_lessons
from app.physics.robot import load_robot

LESSONS = load_lessons()


def panel(lesson_id: str, **values) -> str:
    le = LESSONS[lesson_id]
    a = joint_step.analyse(joint_step.from_lesson(le, {**le.initial_values(), **values}))
    return figures.joint_data_markdown(plots.joint_data(a)), a


def row(text: str, name: str) -> str:
    return next(line for line in text.splitlines() if line.startswith(f"| {name}"))


def test_every_joint_step_lesson_has_the_panel():
    for le in LESSONS.values():
        if le.scenario.experiment == "joint-step":
            assert "joint_data" in le.views, le.id


def test_the_shoulder_of_geared_joint():
    text, a = panel("geared-joint")
    act = load_robot("puma560").actuators[1]
    assert "| 0.228 N·m/A |" in row(text, "K_m")
    assert "| 1.6 Ω |" in row(text, "R (")
    assert f"| {figures.fmt(act.Bm + act.Kb * act.Km / act.R)} N·m·s/rad |" in row(text, "B_eff")
    assert "= 1/108 |" in row(text, "r =")
    assert f"{figures.fmt(4.48)} 10⁻⁴ kg·m²" in row(text, "J_eff")
    assert "T_c" not in text                                        # geared-joint fixes coulomb = 0


def test_the_pages_own_values_show():
    text, _ = panel("pd-tacho")
    assert "| 8 Ω |" in row(text, "R (")                             # its fixed winding, not the file's
    text, a = panel("geared-joint", r=0.02, J_eff=6e-4)
    assert "| 0.02 = 1/50 |" in row(text, "r =") and "| 6 10⁻⁴ kg·m² |" in row(text, "J_eff")


def test_the_load_at_rest_is_r_times_gravity_where_the_step_ends():
    text, a = panel("accuracy")
    exp = a.exp
    r_d0 = a.actuator.r * joint_step.end_load(exp)[1]
    assert r_d0 != 0 and f"| {figures.fmt(r_d0)} N·m |" in row(text, "r d₀")


@pytest.mark.parametrize("stiction, static_row", [(1.0, False), (2.0, True)])
def test_the_friction_of_the_waist(stiction, static_row):
    text, _ = panel("pid-friction", stiction=stiction)
    assert "| 0.395, 0.435 N·m |" in row(text, "T_c+")
    assert ("| 0.79, 0.87 N·m |" in text) == static_row

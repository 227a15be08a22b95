"""joint-step, the experiment of chapter I.1–I.2: one joint's motor angle stepped (or ramped,
or moved by a quintic) under gravity, the others held by their own loops, the full robot with
its DC motors simulated and compared with the course's linear single-joint model.

    spec        what it accepts: JointStep, JOINT_STEP_PARAMS, CONTROLLERS, REFERENCES
    design      resolve(): default gains, state-space designs, the loops, the checked step
    simulate    the controllers, the rest state, the run, its step metrics; run_job()
    analysis    the linear analysis (Analysis) and the run as the page draws it (Simulation)
    motion      J_eff(q(t)) and the parts of d_k along a run
    quantities  the named numbers exercises check
    lesson      a lesson's request at slider values, and the values of an analysis
    run         one run as `armlab run joint-step` prints it
    loops       the loops beside the analysed one (the other PD structure, gains held), the
                course's error formulas
    designs     the state-space designs compared, the PID's forms, the symmetric optimum
    motor       the full motor model against the reduced one
    plots       the analysis and runs as the data the figures draw (app.figures.data)

TYPE is this experiment behind the protocol of app.experiments.base.
"""
from __future__ import annotations

from app.experiments.base import ExperimentType
from app.experiments.joint_step import cli
from app.experiments.joint_step.analysis import (Analysis, JEff, Simulation, analyse, eps_vel, j_eff_range,
                                                 ramp_load, simulate_analysis, simulation)
from app.experiments.joint_step.design import (critical_kd, default_gains, desired_poles, end_load, end_pose,
                                               joint_model, resolve, state_gains, with_actuator, with_gear)
from app.experiments.joint_step.lesson import CHOICE_FIELDS, from_lesson, lesson_choice, values_of
from app.experiments.joint_step.quantities import QUANTITIES, quantity
from app.experiments.joint_step.run import JointStepResult, run_joint_step
from app.experiments.joint_step.simulate import (make_joint_controller, metrics, preload_controller, reference_for,
                                                 rest_state, run_job, settle_time, simulate)
from app.experiments.joint_step.spec import (ACTUATOR_FIELDS, ANTIWINDUP, CONTROLLERS, JOINT_STEP_PARAMS, OBSERVER_MODELS,
                                             PREFILTER, REFERENCES, STATE_SPACE, JointStep, load)


TYPE = ExperimentType(
    name="joint-step", request_type=JointStep, params=JOINT_STEP_PARAMS, controllers=tuple(CONTROLLERS),
    references=REFERENCES, choices=CHOICE_FIELDS, quantities=QUANTITIES, from_lesson=from_lesson,
    analyse=analyse, run_job=run_job, simulation=simulation, values_of=values_of, cli=cli,
    choice_labels={"antiwindup": {"clamp": "clamping", "backcalc": "back-calculation"},
                   "observer_model": {"reduced+gravity": "reduced + gravity", "full+gravity": "full + gravity"}})

__all__ = [
    "TYPE", "Analysis", "JEff", "Simulation", "analyse", "eps_vel", "j_eff_range", "ramp_load", "simulate_analysis",
    "simulation", "critical_kd", "default_gains", "desired_poles", "end_load", "end_pose", "joint_model", "resolve",
    "state_gains", "with_actuator", "with_gear", "from_lesson", "lesson_choice", "values_of", "QUANTITIES",
    "quantity", "JointStepResult", "run_joint_step", "make_joint_controller", "metrics", "preload_controller",
    "reference_for", "rest_state", "run_job", "settle_time", "simulate", "ACTUATOR_FIELDS", "ANTIWINDUP",
    "CONTROLLERS", "JOINT_STEP_PARAMS", "OBSERVER_MODELS", "PREFILTER", "REFERENCES", "STATE_SPACE", "JointStep", "load",
]

"""task-track, the experiment of chapter II: the end effector follows a straight line or a half
circle from A to B (quintic timing over T_move, then held), under the elementary controller of
II.2.1 (scheme "igm": x*(t) → the IGM on one aspect → q*(t) → joint-track's joint loops) or a
loop closed on x (II.2.2–II.2.3 and impedance: feedback.py, app.control.cartesian), with
the course's three problems detected: a path that leaves the workspace and BEGIN/END in aspects
no IGM branch joins (refused before simulating, with where and why), and the joint speeds a
singularity asks for (measured against the motors', with the drives' saturation, the tip's
departure from the path and the singularity warnings along the run).

    spec      what it accepts: TaskTrack, PARAMS, SCHEMES, PATHS, ASPECTS
    path      x*(t): the line or the half circle, timed by a quintic
    model     the controller's geometry (l1_error) and the joints' speed limits
    plan      q*(t): the IGM on one aspect along x*(t), its refusals (PlanError)
    design    resolve(): points, orientation, aspect, the plan, the joint loops
    feedback  the feedback schemes (II.2.2 on): their defaults, the law, the wall
    contact   the impedance run's contact force, and its rest against the wall
    watch     σ_min along a run, the warnings with hysteresis
    simulate  the run (joint-track's loops follow q*), the tip, the metrics; run_job()
    protocol  analyse, simulation, from_lesson, values_of, QUANTITIES
    cli       `armlab run task-track`

TYPE is this experiment behind the protocol of app.experiments.base.
"""
from __future__ import annotations

from app.experiments.base import ExperimentType
from app.experiments.joint_track import TYPE as JOINT_TRACK
from app.experiments.task_track import cli
from app.experiments.task_track.design import Design, resolve
from app.experiments.task_track.path import CartesianPath
from app.experiments.task_track.plan import ASPECT, WORKSPACE, Plan, PlanError
from app.experiments.task_track.protocol import (QUANTITIES, Analysis, Simulation, analyse, from_lesson,
                                                 simulation, values_of)
from app.experiments.task_track.simulate import metrics, run_job, simulate
from app.experiments.task_track.spec import ASPECTS, JOINT_LAWS, MODES, PARAMS, PATHS, SCHEMES, TaskTrack, load

TYPE = ExperimentType(
    name="task-track", request_type=TaskTrack, params=PARAMS, controllers=SCHEMES, references=PATHS,
    choices={"scheme": SCHEMES, "path": PATHS, "joint_law": JOINT_LAWS, "mode": MODES, "aspect": ASPECTS},
    quantities=QUANTITIES, from_lesson=from_lesson, analyse=analyse, run_job=run_job, simulation=simulation,
    values_of=values_of, cli=cli,
    choice_labels={"scheme": {"igm": "IGM + joint loops", "inverse-jacobian": "inverse Jacobian + joint loops",
                              "transpose-jacobian": "transpose Jacobian", "cartesian-fl": "Cartesian feedback linearization",
                              "impedance": "impedance (spring and damper at the tip)"},
                   "joint_law": JOINT_TRACK.choice_labels["controller"]})

__all__ = ["TYPE", "ASPECT", "WORKSPACE", "Analysis", "CartesianPath", "Design", "Plan", "PlanError", "QUANTITIES",
           "Simulation", "analyse", "from_lesson", "metrics", "resolve", "run_job", "simulate", "simulation",
           "values_of", "ASPECTS", "JOINT_LAWS", "MODES", "PARAMS", "PATHS", "SCHEMES", "TaskTrack", "load"]

"""arm-pose, the experiment of chapter II.1: the arm held at joint values q (the sliders q1 … qn);
its kinematics there — the tip's pose, J's singular values, the manipulability, the singularity
by kind, the aspect — and every IGM solution for a target point B (a draggable point on the
page), or why B is out of reach. Nothing moves: the page's "simulation" is the pose itself.

    spec      what it accepts: ArmPose, PARAMS
    protocol  analyse, simulation, from_lesson, values_of, QUANTITIES
    cli       `armlab run arm-pose`

TYPE is this experiment behind the protocol of app.experiments.base.
"""
from __future__ import annotations

from app.experiments.arm_pose import cli
from app.experiments.arm_pose.protocol import (QUANTITIES, Analysis, Simulation, analyse, from_lesson, resolve,
                                               run_job, simulation, values_of)
from app.experiments.arm_pose.spec import CONTROLLERS, PARAMS, REFERENCES, ArmPose, load
from app.experiments.base import ExperimentType

TYPE = ExperimentType(
    name="arm-pose", request_type=ArmPose, params=PARAMS, controllers=CONTROLLERS, references=REFERENCES,
    choices={}, quantities=QUANTITIES, from_lesson=from_lesson, analyse=analyse, run_job=run_job,
    simulation=simulation, values_of=values_of, cli=cli)

__all__ = ["TYPE", "Analysis", "ArmPose", "PARAMS", "QUANTITIES", "Simulation", "analyse", "from_lesson", "load",
           "resolve", "run_job", "simulation", "values_of"]

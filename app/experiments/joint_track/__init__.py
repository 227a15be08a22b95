"""joint-track, the experiment of chapter I.3: the whole arm follows a joint-space motion (a
quintic between two poses, or a sine per joint), every joint under pd, pid, feedforward (xi1) or
computed torque (xi1 + xi2), in voltage or torque mode; the simulated robot may carry an
unmodelled payload and mass_scale, the controller's model is the nominal robot.

    spec      what it accepts: JointTrack, PARAMS, CONTROLLERS, MOTIONS, MODES
    design    resolve(): poses, per-joint values, the default gains (joint-step's rule)
    laws      the control law of each controller and mode (LinkFeedforward for torque mode)
    simulate  the two robots, the motion, the rest state, the run, the metrics; run_job()
    protocol  analyse, simulation, from_lesson, values_of, QUANTITIES
    cli       `armlab run joint-track`

TYPE is this experiment behind the protocol of app.experiments.base.
"""
from __future__ import annotations

from app.experiments.base import ExperimentType
from app.experiments.joint_track import cli
from app.experiments.joint_track.design import JointLoop, resolve
from app.experiments.joint_track.laws import LinkFeedforward, make_law
from app.experiments.joint_track.protocol import (QUANTITIES, Analysis, Simulation, analyse, from_lesson,
                                                  simulation, values_of)
from app.experiments.joint_track.simulate import metrics, motion, rest_state, robots, run_job, simulate
from app.experiments.joint_track.spec import CONTROLLERS, MODES, MOTIONS, PARAMS, JointTrack, load


TYPE = ExperimentType(
    name="joint-track", request_type=JointTrack, params=PARAMS, controllers=CONTROLLERS, references=MOTIONS,
    choices={"controller": CONTROLLERS, "mode": MODES, "motion": MOTIONS}, quantities=QUANTITIES, from_lesson=from_lesson, analyse=analyse,
    run_job=run_job, simulation=simulation, values_of=values_of, cli=cli,
    choice_labels={"controller": {"pd": "PD", "pid": "PID", "feedforward": "PD + feedforward",
                                  "computed-torque": "computed torque", "pd-gravity": "PD + gravity compensation",
                                  "feedback-linearization": "feedback linearization",
                                  "sliding-mode": "sliding mode", "adaptive-slotine-li": "Slotine–Li adaptive",
                                  "adaptive-rls": "RLS + computed torque", "gain-scheduled": "gain-scheduled PD"}})

__all__ = ["TYPE", "JointLoop", "resolve", "LinkFeedforward", "make_law", "QUANTITIES", "Analysis", "Simulation",
           "analyse", "from_lesson", "simulation", "values_of", "metrics", "motion", "rest_state", "robots",
           "run_job", "simulate", "CONTROLLERS", "MODES", "MOTIONS", "PARAMS", "JointTrack", "load"]

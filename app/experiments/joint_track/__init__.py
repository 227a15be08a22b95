"""joint-track, the experiment of chapters I.3–I.4: the whole arm follows a joint-space motion (a
quintic between two poses, or one or two sines per joint), under independent joint laws (pd, pid,
feedforward xi1, computed torque xi1 + xi2) or the whole-arm laws of I.4 (pd-gravity, feedback
linearization, sliding mode, Slotine–Li and RLS adaptive, gain scheduling), in voltage or torque
mode; the simulated robot may carry an unmodelled payload and mass_scale, the controller's model
is the nominal robot.

    spec        what it accepts: JointTrack, PARAMS, CONTROLLERS, MOTIONS, MODES; JointLoop
    values      one value per joint, poses within the limits, the default target
    trajectory  the planned motion (quintic, sine, two sines)
    design      resolve(): every value checked and filled, the default gains (joint-step's rule)
    own_gains   the I.4 laws' own gains and the defaults they size along the motion
    laws        the control law of each controller and mode (LinkFeedforward for torque mode)
    simulate    the two robots, the rest state, the run, the metrics; run_job()
    chattering  the command's turns and variation, the error envelope, the sliding surface
    lyapunov, rest, scheduling   V over the hold, the PD's rest point, a scheduled loop's ω_n, ζ
    protocol    analyse, simulation, from_lesson, values_of, QUANTITIES (+ whole_arm,
                robust_quantities, adaptive_quantities)
    cli         `armlab run joint-track`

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

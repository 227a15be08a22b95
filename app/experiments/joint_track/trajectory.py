"""The planned motion of a resolved joint-track request: a quintic, a sine, or two sines."""
from __future__ import annotations

import numpy as np

from app.experiments.joint_track.spec import JointTrack
from app.references import Quintic, Sine, SumOfSines


def motion(exp: JointTrack):
    """(reference, seconds simulated, end of the planned motion): a quintic runs T_move +
    duration seconds and ends at T_move; a sine (plus a second one when amplitude2 ≠ 0) runs
    `duration` seconds and never ends."""
    if exp.motion == "sine":
        q0 = np.array(exp.q_from)
        sine = Sine(q0, np.array(exp.amplitude), np.array(exp.frequency))
        if np.any(np.asarray(exp.amplitude2) != 0):
            sine = SumOfSines(q0, [(exp.amplitude, exp.frequency), (exp.amplitude2, exp.frequency2)])
        return sine, exp.duration, exp.duration
    return Quintic(np.array(exp.q_from), np.array(exp.q_to), T=exp.T_move), exp.T_move + exp.duration, exp.T_move

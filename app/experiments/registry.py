"""The experiment types by name (`scenario.experiment` in a lesson, the word after `armlab run`)."""
from __future__ import annotations

from app.experiments import arm_pose, joint_step, joint_track, task_track
from app.experiments.base import ExperimentType
from app.params import ParamError

TYPES: dict[str, ExperimentType] = {t.name: t for t in (joint_step.TYPE, joint_track.TYPE, task_track.TYPE, arm_pose.TYPE)}


def get(name: str) -> ExperimentType:
    """The experiment type called `name`; ParamError naming the allowed ones otherwise."""
    try:
        return TYPES[name]
    except KeyError:
        raise ParamError(f"unknown experiment {name!r}; allowed: {', '.join(TYPES)}") from None


def type_of(request) -> ExperimentType:
    """The type of a request (an experiment's request dataclass)."""
    for t in TYPES.values():
        if isinstance(request, t.request_type):
            return t
    raise TypeError(f"{type(request).__name__} is no experiment request")

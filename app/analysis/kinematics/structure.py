"""Which closed form a robot's kinematics has, found from its pinocchio model (not its name)."""
from __future__ import annotations

import functools

from app.analysis.kinematics.planar import Planar2RGeometry
from app.analysis.kinematics.puma import PumaGeometry
from app.analysis.kinematics.reasons import KinematicsError

Geometry = Planar2RGeometry | PumaGeometry
_FORMS = (Planar2RGeometry, PumaGeometry)


@functools.lru_cache(maxsize=64)       # a Robot is immutable and hashed by identity
def geometry_of(robot) -> Geometry:
    """The robot's geometry as its file has it: a planar 2R arm or a PUMA-type 6R arm."""
    refusals = []
    for form in _FORMS:
        try:
            return form.from_model(robot.model, robot.ee_frame, robot.q_lower, robot.q_upper,
                                   robot.name)
        except KinematicsError as e:
            refusals.append(str(e))
    raise KinematicsError(f"{robot.name}: no closed-form kinematics here: " + "; ".join(refusals))

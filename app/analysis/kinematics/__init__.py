"""Kinematics of the lab's arms (course II.1): FK, the Jacobian and its singular values, the
singularities by kind, the inverse geometric model with its aspects, the reachable workspace,
the velocity (manipulability) ellipsoid.

Pure numerics (no UI). The closed forms take a geometry read from the robot's pinocchio model
(`geometry_of(robot)`), so a model with a wrong link length is `geometry.perturbed(l1_error=…)`.
"""
from app.analysis.kinematics.ellipsoid import velocity_ellipsoid
from app.analysis.kinematics.forward import (ee_pose, jacobian, manipulability, singular_values,
                                             task_jacobian, translational_manipulability)
from app.analysis.kinematics.inverse import IKResult, Solution, inverse, inverse_of, own_aspect
from app.analysis.kinematics.planar import Planar2RGeometry
from app.analysis.kinematics.puma import PumaGeometry
from app.analysis.kinematics.reasons import (HOLE, LIMIT, OFF_PLANE, OUTSIDE, REASONS,
                                             KinematicsError)
from app.analysis.kinematics.singular import THRESHOLD, Singularity, singular_pose, singularity
from app.analysis.kinematics.structure import geometry_of
from app.analysis.kinematics.workspace import Annulus, annulus, reachable, sample_workspace

__all__ = ["Annulus", "HOLE", "IKResult", "KinematicsError", "LIMIT", "OFF_PLANE", "OUTSIDE",
           "Planar2RGeometry", "PumaGeometry", "REASONS", "Singularity", "Solution", "THRESHOLD",
           "annulus", "ee_pose", "geometry_of", "inverse", "inverse_of", "jacobian",
           "manipulability", "own_aspect", "reachable", "sample_workspace", "singular_pose", "singular_values",
           "singularity", "task_jacobian", "translational_manipulability", "velocity_ellipsoid"]

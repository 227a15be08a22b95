"""The robot files, loaded once per module (robots are immutable and shared)."""
from __future__ import annotations

import pytest

from app.physics.robot import load_robot


@pytest.fixture(scope="module")
def pendulum():
    return load_robot("pendulum")


@pytest.fixture(scope="module")
def planar():
    return load_robot("planar2r")


@pytest.fixture(scope="module")
def puma():
    return load_robot("puma560")

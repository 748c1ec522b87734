"""Shared fixtures of the sim tests: pinocchio's model of the same URDF."""

from __future__ import annotations

import pinocchio as pin
import pytest

import sim  # noqa: F401  (selects the GL backend before MuJoCo is imported)
from control.description import a1_urdf_path


@pytest.fixture(scope="session")
def pin_model() -> pin.Model:
    """Pinocchio's free-flyer model of the A1 URDF."""
    return pin.buildModelFromUrdf(str(a1_urdf_path()), pin.JointModelFreeFlyer())

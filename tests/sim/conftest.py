"""Shared fixtures of the sim tests: pinocchio's model of the same URDF."""

from __future__ import annotations

import pinocchio as pin
import pytest

import sim  # noqa: F401  (selects the GL backend before MuJoCo is imported)
from robots import A1


@pytest.fixture(scope="session")
def pin_model() -> pin.Model:
    """Pinocchio's free-flyer model of the A1 URDF."""
    return pin.buildModelFromUrdf(str(A1.urdf_path()), pin.JointModelFreeFlyer())

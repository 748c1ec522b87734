"""Every 12-joint quadruped example-robot-data ships: pinocchio and MuJoCo agree on it.

The robots are discovered from the installed example-robot-data (every URDF under its
``robots`` folder), not listed here. Each is described from its URDF's structure
(:func:`robots.describe_urdf`); URDFs that are not quadrupeds with three joints per leg, or
whose names do not fit one ``{leg}_{part}`` pattern, are skipped with the reason. For the
others both builders of the project run — :class:`control.model.Robot` (pinocchio) and
:func:`sim.model.build_spec` (MuJoCo) — and must agree on total mass, joint order and
limits, and the feet and trunk at random non-zero poses.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import sim  # noqa: F401  (selects the GL backend before MuJoCo is imported)
from mp_ompl.errors import MpOmplError, OutOfRangeError, UnavailableError, UnknownNameError
from robots import QuadrupedDescription, describe_urdf, robots_dir


def _shipped_urdfs() -> list[str]:
    try:
        base = robots_dir()
    except UnavailableError:
        return []
    return sorted(str(p.relative_to(base)) for p in base.rglob("*.urdf"))


URDFS = _shipped_urdfs()


def describe_or_skip(relative: str) -> QuadrupedDescription:
    name = relative.split("/")[0].removesuffix("_description")
    try:
        return describe_urdf(name, relative)
    except (OutOfRangeError, UnknownNameError) as exc:  # not a 12-joint, 3-per-leg quadruped
        pytest.skip(f"does not fit: {exc}")


def qpos_from_q(q: np.ndarray) -> np.ndarray:
    """MuJoCo's free-joint qpos (quaternion w first) from pinocchio's q (x, y, z, w)."""
    return np.concatenate([q[0:3], q[6:7], q[3:6], q[7:]])


def random_poses(limits, rng: np.random.Generator, n: int):
    """n configurations q (pinocchio's convention): a random base pose and every joint
    uniform within its URDF range (ranges wider than a turn are cut to ±π)."""
    low, high = np.maximum(limits.lower_rad, -np.pi), np.minimum(limits.upper_rad, np.pi)
    for _ in range(n):
        quat = rng.normal(size=4)
        yield np.concatenate(
            [rng.uniform(-1.0, 1.0, 3), quat / np.linalg.norm(quat), rng.uniform(low, high)]
        )


def test_the_shipped_quadrupeds_are_found() -> None:
    if not URDFS:
        pytest.skip("example-robot-data is not installed")
    found = []
    for relative in URDFS:
        try:
            found.append(describe_urdf("x", relative).urdf_relative)
        except MpOmplError:
            continue
    # The ones this suite must cover whatever else a release adds.
    for relative in ("a1_description/urdf/a1.urdf", "go1_description/urdf/go1.urdf"):
        assert relative in found


@pytest.mark.parametrize("relative", URDFS or ["(example-robot-data not installed)"])
def test_pinocchio_and_mujoco_models_agree(relative: str) -> None:
    if not URDFS:
        pytest.skip("example-robot-data is not installed")
    from control.model import Robot
    from sim.model import ROOT_JOINT, build_spec

    description = describe_or_skip(relative)
    robot = Robot(description)  # pinocchio
    try:
        spec = build_spec(robot=description)
    except UnavailableError as exc:
        pytest.skip(f"{relative}: a file the MuJoCo model needs is missing: {exc}")
    model = spec.compile()
    pin_model = robot.model

    # Mass: both equal the sum of the URDF's link masses.
    urdf_mass = description.urdf().total_mass_kg()
    mujoco_mass = float(model.body_mass.sum())
    assert pin.computeTotalMass(pin_model) == pytest.approx(urdf_mass, rel=1e-12)
    assert mujoco_mass == pytest.approx(urdf_mass, rel=1e-12)
    assert robot.mass_kg == pytest.approx(mujoco_mass, rel=1e-12)

    # Joint order and limits: the URDF's <joint> limits in both.
    names = description.joint_names
    assert tuple(pin_model.names[2:]) == names
    assert tuple(model.joint(i).name for i in range(1, model.njnt)) == names
    assert model.joint(0).name == ROOT_JOINT
    assert model.body(int(model.jnt_bodyid[0])).name == description.trunk_body
    limits = description.joint_limits()
    np.testing.assert_array_equal(pin_model.lowerPositionLimit[7:], limits.lower_rad)
    np.testing.assert_array_equal(pin_model.upperPositionLimit[7:], limits.upper_rad)
    np.testing.assert_array_equal(model.jnt_range[1:, 0], limits.lower_rad)
    np.testing.assert_array_equal(model.jnt_range[1:, 1], limits.upper_rad)
    np.testing.assert_array_equal(pin_model.effortLimit[6:], limits.effort_nm)
    np.testing.assert_array_equal(model.actuator_ctrlrange[:, 1], limits.effort_nm)

    # Feet and trunk at random non-zero poses.
    import mujoco

    data = mujoco.MjData(model)
    pin_data = pin_model.createData()
    feet_pin = [pin_model.getFrameId(f) for f in description.foot_frames]
    feet_mj = [model.site(f).id for f in description.foot_frames]
    trunk = model.body(description.trunk_body).id
    worst_m = 0.0
    for q in random_poses(limits, np.random.default_rng(7), 20):
        data.qpos[:] = qpos_from_q(q)
        mujoco.mj_kinematics(model, data)
        pin.framesForwardKinematics(pin_model, pin_data, q)
        pin_feet = np.array([pin_data.oMf[f].translation for f in feet_pin])  # (4, 3)
        worst_m = max(worst_m, float(np.abs(pin_feet - data.site_xpos[feet_mj]).max()))
        base = pin_data.oMi[1]  # the free-flyer joint's frame
        np.testing.assert_allclose(data.xpos[trunk], base.translation, atol=1e-12)
        np.testing.assert_allclose(data.xmat[trunk].reshape(3, 3), base.rotation, atol=1e-12)
    assert worst_m < 1e-9

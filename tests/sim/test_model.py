"""The MuJoCo A1 agrees with pinocchio's model of the same URDF, and with the URDF itself."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from mp_ompl.errors import OutOfRangeError
from robots import A1
from sim import QuadrupedSim, SimParams
from sim.model import TRUNK_BODY
from sim.state import q_to_qpos, rotation_from_q, v_to_qvel

FOOT_FRAMES, JOINT_NAMES, LEG_NAMES = A1.foot_frames, A1.joint_names, A1.leg_names


@pytest.fixture(scope="module")
def sim_flat() -> QuadrupedSim:
    return QuadrupedSim("flat", 0)


def random_states(pin_model: pin.Model, seed: int, n: int):
    """n random (q, v) in pinocchio's convention; joints uniform within the URDF ranges."""
    rng = np.random.default_rng(seed)
    limits = A1.joint_limits()
    for _ in range(n):
        q = np.empty(19)
        q[0:3] = rng.uniform(-1.0, 1.0, 3)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        q[7:] = rng.uniform(limits.lower_rad, limits.upper_rad)
        yield q, rng.normal(scale=2.0, size=18)


def set_state(sim: QuadrupedSim, q: np.ndarray, v: np.ndarray) -> None:
    q_to_qpos(q, out=sim.mujoco_qpos)
    v_to_qvel(v, rotation_from_q(q), out=sim.mujoco_qvel)
    sim.forward()


def test_total_mass_matches_pinocchio(sim_flat: QuadrupedSim, pin_model: pin.Model) -> None:
    mujoco_mass = sim_flat.model.body_subtreemass[sim_flat.model.body(TRUNK_BODY).id]
    assert mujoco_mass == pytest.approx(pin.computeTotalMass(pin_model), abs=1e-12)
    assert mujoco_mass == pytest.approx(13.741, abs=1e-9)  # sum of the URDF's link masses


def test_joint_and_actuator_order_is_pinocchios(
    sim_flat: QuadrupedSim, pin_model: pin.Model
) -> None:
    model = sim_flat.model
    assert tuple(pin_model.names[2:]) == JOINT_NAMES
    mujoco_joints = tuple(model.joint(i).name for i in range(1, model.njnt))
    assert mujoco_joints == JOINT_NAMES
    qpos_adr = [int(model.jnt_qposadr[model.joint(j).id]) for j in JOINT_NAMES]
    assert qpos_adr == [pin_model.joints[pin_model.getJointId(j)].idx_q for j in JOINT_NAMES]
    actuated = [model.joint(int(model.actuator_trnid[a, 0])).name for a in range(model.nu)]
    assert tuple(actuated) == JOINT_NAMES
    assert tuple(model.site(i).name for i in range(4)) == FOOT_FRAMES


def test_limits_come_from_the_urdf(sim_flat: QuadrupedSim, pin_model: pin.Model) -> None:
    model = sim_flat.model
    limits = A1.joint_limits()
    np.testing.assert_array_equal(limits.lower_rad, pin_model.lowerPositionLimit[7:])
    np.testing.assert_array_equal(limits.upper_rad, pin_model.upperPositionLimit[7:])
    np.testing.assert_array_equal(limits.velocity_radps, pin_model.velocityLimit[6:])
    np.testing.assert_array_equal(limits.effort_nm, pin_model.effortLimit[6:])
    np.testing.assert_array_equal(model.jnt_range[1:, 0], limits.lower_rad)
    np.testing.assert_array_equal(model.jnt_range[1:, 1], limits.upper_rad)
    assert np.all(model.jnt_limited[1:] == 1)
    np.testing.assert_array_equal(model.actuator_ctrlrange[:, 1], limits.effort_nm)
    np.testing.assert_array_equal(model.actuator_forcerange[:, 0], -limits.effort_nm)
    np.testing.assert_array_equal(sim_flat.torque_limit_nm, np.full(12, 33.5))
    np.testing.assert_array_equal(limits.velocity_radps, np.full(12, 21.0))


def test_physics_options_and_joint_parameters(sim_flat: QuadrupedSim) -> None:
    model = sim_flat.model
    params = SimParams()
    assert model.opt.timestep == 0.001
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    np.testing.assert_array_equal(model.dof_damping[6:], np.tile([0.0, 0.1, 0.1], 4))
    np.testing.assert_array_equal(model.dof_armature[6:], np.full(12, params.armature_kgm2))
    np.testing.assert_array_equal(model.dof_frictionloss[6:], np.full(12, 0.2))
    assert np.all(model.dof_damping[:6] == 0.0) and np.all(model.dof_armature[:6] == 0.0)
    for leg in LEG_NAMES:
        foot = model.geom(f"{leg}_foot")
        assert foot.type == mujoco.mjtGeom.mjGEOM_SPHERE and foot.size[0] == 0.02
        np.testing.assert_array_equal(foot.friction, [0.8, 0.02, 0.01])
        assert foot.condim == 6 and foot.priority == 1


def test_robot_geoms_do_not_collide_with_each_other(sim_flat: QuadrupedSim) -> None:
    model = sim_flat.model
    robot = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0]
    for a in robot:
        for b in robot:
            assert not (model.geom_contype[a] & model.geom_conaffinity[b])


def test_foot_positions_match_pinocchio_on_random_configurations(
    sim_flat: QuadrupedSim, pin_model: pin.Model
) -> None:
    data = pin_model.createData()
    frame_ids = [pin_model.getFrameId(f) for f in FOOT_FRAMES]
    worst = 0.0
    for q, v in random_states(pin_model, seed=1, n=200):
        set_state(sim_flat, q, v)
        pin.framesForwardKinematics(pin_model, data, q)
        pin_feet = np.array([data.oMf[f].translation for f in frame_ids])  # (4, 3)
        worst = max(worst, float(np.abs(pin_feet - sim_flat.foot_pos_world).max()))
        base = data.oMf[pin_model.getFrameId("trunk")]
        np.testing.assert_allclose(sim_flat.data.xpos[1], base.translation, atol=1e-12)
        np.testing.assert_allclose(sim_flat.data.xmat[1].reshape(3, 3), base.rotation, atol=1e-12)
    assert worst < 1e-6


def test_velocity_convention_matches_pinocchio(
    sim_flat: QuadrupedSim, pin_model: pin.Model
) -> None:
    """Foot velocities from pinocchio's (q, v) equal MuJoCo's from the converted qvel, and
    the base's linear velocity in ``v`` is expressed in the base frame."""
    data = pin_model.createData()
    model, mdata = sim_flat.model, sim_flat.data
    result = np.zeros(6)
    for q, v in random_states(pin_model, seed=2, n=100):
        set_state(sim_flat, q, v)
        pin.forwardKinematics(pin_model, data, q, v)
        pin.updateFramePlacements(pin_model, data)
        for foot in FOOT_FRAMES:
            vel = pin.getFrameVelocity(
                pin_model, data, pin_model.getFrameId(foot), pin.LOCAL_WORLD_ALIGNED
            ).linear
            site = model.site(foot).id
            mujoco.mj_objectVelocity(model, mdata, mujoco.mjtObj.mjOBJ_SITE, site, result, 0)
            np.testing.assert_allclose(result[3:], vel, atol=1e-9)
        base_local = pin.getFrameVelocity(pin_model, data, pin_model.getFrameId("trunk"))
        np.testing.assert_allclose(base_local.linear, v[0:3], atol=1e-12)
        np.testing.assert_allclose(base_local.angular, v[3:6], atol=1e-12)
        np.testing.assert_allclose(sim_flat.q, q, atol=1e-15)
        np.testing.assert_allclose(sim_flat.v, v, atol=1e-12)


def test_integration_follows_pinocchio_integrate(
    sim_flat: QuadrupedSim, pin_model: pin.Model
) -> None:
    """Over one free-flight step, q advances as pinocchio's integrate(q, v dt) to O(dt²)."""
    for q, v in random_states(pin_model, seed=3, n=20):
        q[2] = 5.0  # far from the ground
        set_state(sim_flat, q, v)
        sim_flat.step_passive()
        predicted = pin.integrate(pin_model, q, sim_flat.v * sim_flat.dt_s)
        # MuJoCo integrates translation and rotation separately, pinocchio on SE(3):
        # they differ by O(|w| |v| dt^2 / 2) ~ 1e-5 at these speeds.
        np.testing.assert_allclose(sim_flat.q[7:], predicted[7:], atol=1e-12)
        np.testing.assert_allclose(sim_flat.q[:7], predicted[:7], atol=5e-5)


def test_foot_sites_are_the_urdf_foot_frames(sim_flat: QuadrupedSim) -> None:
    model = sim_flat.model
    for foot, site in zip(FOOT_FRAMES, A1.foot_frames, strict=True):
        geom = model.geom(foot)
        assert geom.bodyid == model.site(site).bodyid
        np.testing.assert_allclose(geom.pos, model.site(site).pos, atol=1e-15)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("timestep_s", 0.1),
        ("armature_kgm2", -1.0),
        ("frictionloss_nm", -0.1),
        ("impratio", 0.5),
        ("body_friction", 9.0),
    ],
)
def test_bad_params_are_rejected_naming_the_field(field: str, value: float) -> None:
    with pytest.raises(OutOfRangeError, match=f"^{field}="):
        SimParams(**{field: value})

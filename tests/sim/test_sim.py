"""QuadrupedSim: torque input, determinism, arenas without warnings, the passive drop, errors."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mp_ompl.errors import MalformedArrayError, OutOfRangeError, UnknownNameError
from robots import A1
from sim import (
    PhysicsDivergedError,
    QuadrupedSim,
    StonesArena,
    TrunkKick,
    airborne_state,
)

JOINT_NAMES = A1.joint_names

LIMIT_NM = 33.5


def random_torque_run(sim: QuadrupedSim, seed: int, steps: int) -> None:
    """Uniform random torques within the limits, a fresh draw every physics step."""
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        sim.step(rng.uniform(-LIMIT_NM, LIMIT_NM, 12))


# ---------------------------------------------------------------- torque input
@pytest.fixture(scope="module")
def sim_flat() -> QuadrupedSim:
    return QuadrupedSim("flat", 0)


@pytest.mark.parametrize(
    ("index", "value", "message"),
    [
        (0, float("nan"), r"^tau_nm\[FL_hip_joint\]=nan not in \[-33\.5, 33\.5\] N·m$"),
        (5, float("inf"), r"^tau_nm\[FR_calf_joint\]=inf not in \[-33\.5, 33\.5\] N·m$"),
        (10, -33.6, r"^tau_nm\[RR_thigh_joint\]=-33\.6 not in \[-33\.5, 33\.5\] N·m$"),
    ],
)
def test_bad_torque_raises_naming_joint_value_and_limit(
    sim_flat: QuadrupedSim, index: int, value: float, message: str
) -> None:

    sim_flat.reset()
    tau = np.zeros(12)
    tau[index] = value
    with pytest.raises(OutOfRangeError, match=message) as info:
        sim_flat.step(tau)
    assert info.value.field == f"tau_nm[{JOINT_NAMES[index]}]"
    assert info.value.allowed == f"[{-LIMIT_NM}, {LIMIT_NM}] N·m"
    assert sim_flat.step_count == 0  # nothing was applied


def test_torque_at_the_limit_is_applied_unclipped(sim_flat: QuadrupedSim) -> None:
    sim_flat.reset()
    tau = np.linspace(-LIMIT_NM, LIMIT_NM, 12)
    sim_flat.step(tau)
    np.testing.assert_array_equal(sim_flat.tau_nm, tau)
    np.testing.assert_array_equal(sim_flat.data.actuator_force, tau)


def test_torque_shape_is_checked(sim_flat: QuadrupedSim) -> None:
    with pytest.raises(MalformedArrayError, match=r"^tau_nm\.shape=\(11,\) not in \(12,\)$"):
        sim_flat.step(np.zeros(11))
    sim_flat.step([0.0] * 12)  # sequences are accepted


def test_torque_moves_the_named_joint(sim_flat: QuadrupedSim) -> None:
    """Joint order check through the dynamics: torque on one joint accelerates that joint."""
    for index in range(12):
        sim_flat.reset(initial_state=airborne_state(height_m=3.0))
        tau = np.zeros(12)
        tau[index] = 5.0
        for _ in range(5):
            sim_flat.step(tau)
        joint_speed = np.abs(sim_flat.v[6:])
        assert int(np.argmax(joint_speed)) == index


# ---------------------------------------------------------------- determinism
def stones_landing(seed: int, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Drop the robot onto the stone field under random torques; full qpos/qvel after."""
    sim = QuadrupedSim(
        "stones", seed, initial_state=airborne_state(height_m=0.45, base_xy_m=(0.8, 0.0))
    )
    random_torque_run(sim, seed=seed, steps=steps)
    assert sim.mujoco_warnings == 0
    return sim.data.qpos.copy(), sim.data.qvel.copy()


def test_same_seed_gives_bit_identical_trajectories() -> None:
    qpos_a, qvel_a = stones_landing(seed=11, steps=600)
    qpos_b, qvel_b = stones_landing(seed=11, steps=600)
    assert np.array_equal(qpos_a, qpos_b) and np.array_equal(qvel_a, qvel_b)
    qpos_c, _ = stones_landing(seed=12, steps=600)
    assert not np.array_equal(qpos_a, qpos_c)


def test_different_seeds_give_different_stone_layouts() -> None:
    arena = StonesArena()
    layouts = []
    for seed in (0, 1, 2):
        sim = QuadrupedSim(arena, seed)
        sizes = np.array([sim.model.geom(n).size for n in arena.stone_names()])
        layouts.append((sizes, arena.stone_positions_m(sim.physics)))
    for i in range(3):
        for j in range(i + 1, 3):
            assert not np.allclose(layouts[i][0], layouts[j][0])
            assert np.abs(layouts[i][1] - layouts[j][1]).max() > 0.01
    again = QuadrupedSim(arena, 1)
    np.testing.assert_array_equal(arena.stone_positions_m(again.physics), layouts[1][1])


def test_reset_draws_a_new_layout_from_the_stream_or_a_given_seed() -> None:
    arena = StonesArena()
    sim = QuadrupedSim(arena, 5)
    first = arena.stone_positions_m(sim.physics)
    sim.reset()
    second = arena.stone_positions_m(sim.physics)
    assert np.abs(first - second).max() > 0.01  # the stream moved on (dm-control style)
    sim.reset(random_state=9)
    third = arena.stone_positions_m(sim.physics)
    sim.reset(random_state=np.random.RandomState(9))
    np.testing.assert_array_equal(arena.stone_positions_m(sim.physics), third)


def test_stones_rest_on_the_floor_without_overlap() -> None:
    arena = StonesArena()
    sim = QuadrupedSim(arena, 3)
    model = sim.model
    positions = arena.stone_positions_m(sim.physics)
    sizes = np.array([model.geom(n).size for n in arena.stone_names()])
    np.testing.assert_allclose(positions[:, 2], sizes[:, 2], atol=1e-12)  # flat on z = 0
    radii = np.hypot(sizes[:, 0], sizes[:, 1])
    gaps = np.linalg.norm(positions[:, None, :2] - positions[None, :, :2], axis=2)
    gaps -= radii[:, None] + radii[None, :]
    np.fill_diagonal(gaps, np.inf)
    assert gaps.min() > 0.0
    heights = 2.0 * sizes[:, 2]
    assert heights.min() >= 0.02 and heights.max() <= 0.06  # "a few cm high"


def test_stones_move_when_stepped_on() -> None:
    arena = StonesArena()
    sim = QuadrupedSim(arena, 4, initial_state=airborne_state(height_m=0.45, base_xy_m=(0.8, 0.0)))
    before = arena.stone_positions_m(sim.physics)
    for _ in range(1000):
        sim.step_passive()
    moved = np.linalg.norm(arena.stone_positions_m(sim.physics) - before, axis=1)
    assert moved.max() > 0.005  # at least one stone was pushed by more than 5 mm
    assert np.sort(moved)[-10] < moved.max()  # ... not the whole field
    assert sim.mujoco_warnings == 0


# ---------------------------------------------------------------- arenas
@pytest.mark.parametrize("arena", ["flat", "stones", "ledge"])
def test_every_arena_steps_one_second_of_random_torques_without_warnings(arena: str) -> None:
    sim = QuadrupedSim(arena, 21)
    random_torque_run(sim, seed=21, steps=1000)
    assert sim.time_s == pytest.approx(1.0, abs=1e-9)
    assert sim.mujoco_warnings == 0
    assert np.all(np.isfinite(sim.data.qpos)) and np.all(np.isfinite(sim.data.qvel))


def test_unknown_arena_lists_the_valid_ones() -> None:
    with pytest.raises(UnknownNameError, match=r"^arena='moon' not in {flat, stones, ledge}$"):
        QuadrupedSim("moon", 0)


def test_random_state_must_be_explicit() -> None:
    with pytest.raises(OutOfRangeError, match=r"^random_state=None not in an int seed"):
        QuadrupedSim("flat")


def test_ledge_toss_lands_half_a_metre_lower() -> None:
    start = airborne_state(
        height_m=0.45, ground_z_m=0.5, velocity_world_mps=(2.0, 0.0, 0.0), base_xy_m=(0.3, 0.0)
    )
    sim = QuadrupedSim("ledge", 0, initial_state=start)
    for _ in range(1500):
        sim.step_passive()
    assert sim.q[0] > 0.7  # beyond the edge at x = 0.5 m
    assert sim.base_height_m < 0.2  # down on the floor, not on the 0.5 m platform
    assert sim.mujoco_warnings == 0


# ---------------------------------------------------------------- passive drop, contacts
def test_passive_drop_ends_lying_still_without_nan() -> None:
    sim = QuadrupedSim("flat", 0, initial_state=airborne_state(height_m=0.5))
    assert not sim.has_fallen and sim.foot_contacts.tolist() == [False] * 4
    touchdown = None
    speeds = []
    for k in range(3000):
        sim.step_passive()
        if touchdown is None and sim.foot_contacts.any():
            touchdown = sim.time_s
        if k >= 2500:
            speeds.append(np.abs(sim.v).max())
    # Free fall of the feet from 0.5 - 0.2686 m: t = sqrt(2 h / g) ~ 0.217 s.
    assert touchdown == pytest.approx(np.sqrt(2 * (0.5 - 0.2686) / 9.81), abs=0.01)
    assert np.all(np.isfinite(sim.q)) and np.all(np.isfinite(sim.v))
    assert max(speeds) < 0.02  # still over the last 0.5 s
    assert sim.base_height_m < 0.12  # collapsed onto the folded legs
    assert sim.has_fallen and sim.fell  # thighs rest on the ground
    assert sim.foot_contacts.all()
    assert sim.mujoco_warnings == 0


def test_passive_damping_slows_the_collapse() -> None:
    peak = {}
    for damping in (0.0, 2.0):
        sim = QuadrupedSim("flat", 0, passive_damping_nms_per_rad=damping)
        speeds = []
        for _ in range(300):
            sim.step_passive()
            speeds.append(np.abs(sim.v[6:]).max())
        peak[damping] = max(speeds)
        np.testing.assert_array_equal(sim.tau_nm, np.zeros(12))
    assert peak[2.0] < 0.5 * peak[0.0]
    with pytest.raises(OutOfRangeError, match=r"^passive_damping_nms_per_rad=-1\.0"):
        QuadrupedSim("flat", 0, passive_damping_nms_per_rad=-1.0)


def test_step_after_passive_restores_the_model_damping() -> None:
    sim = QuadrupedSim("flat", 0, passive_damping_nms_per_rad=3.0)
    base = sim.model.dof_damping[6:].copy()
    sim.step_passive()
    np.testing.assert_allclose(sim.model.dof_damping[6:], base + 3.0)
    sim.step(np.zeros(12))
    np.testing.assert_array_equal(sim.model.dof_damping[6:], base)


def test_standing_start_touches_with_feet_only_then_falls_without_torque() -> None:
    sim = QuadrupedSim("flat", 0)
    assert sim.foot_contacts.all() and not sim.fell
    for _ in range(1000):
        sim.step(np.zeros(12))
    assert sim.has_fallen and sim.fall_time_s is not None and 0.0 < sim.fall_time_s < 1.0


def test_read_buffers_are_reused_and_state_copies_are_not(sim_flat: QuadrupedSim) -> None:
    sim_flat.reset()
    q, v, contacts = sim_flat.q, sim_flat.v, sim_flat.foot_contacts
    kept = sim_flat.state()
    sim_flat.step(np.zeros(12))
    assert sim_flat.q is q and sim_flat.v is v and sim_flat.foot_contacts is contacts
    assert not np.array_equal(kept.q, sim_flat.q)


def test_divergence_raises_instead_of_silently_resetting() -> None:
    sim = QuadrupedSim("flat", 0, initial_state=airborne_state(height_m=1.0))
    sim.data.qvel[6] = 1e12  # beyond MuJoCo's 1e10 sanity bound
    with pytest.raises(
        PhysicsDivergedError, match=r"^mujoco: simulation diverged at t=0\.0010 s \(mjWARN_"
    ):
        sim.step_passive()
    assert sim.mujoco_warnings >= 1
    assert sim.time_s > 0.0  # the diverged state is kept, not reset to t = 0


# ---------------------------------------------------------------- seeded sweep (slow)
GRAVITY_MPS2 = 9.81
LOWEST_TOSS_M = 0.4  # the tosses below start 0.4-0.8 m above the ground


def robot_com_and_velocity(sim: QuadrupedSim) -> tuple[np.ndarray, np.ndarray]:
    """The whole robot's centre of mass (3,) and its velocity (3,), world frame (m, m/s),
    of the state in ``sim.data`` (call ``sim.forward()`` first after a step)."""
    model, data = sim.model, sim.data
    trunk = model.body("trunk").id
    jac = np.zeros((3, model.nv))
    mujoco.mj_jacSubtreeCom(model, data, jac, trunk)
    return data.subtree_com[trunk].copy(), jac @ data.qvel


@pytest.mark.slow
@pytest.mark.parametrize("arena", ["flat", "stones", "ledge"])
def test_seeded_tosses_fly_ballistically_and_come_to_rest(arena: str) -> None:
    """20 seeded tosses per arena (random height, velocity, attitude, kick), motors off,
    checked against physics rather than against a measured success count:

    - free flight: until the robot first touches anything (or the kick starts) its centre
      of mass follows Newton's parabola com0 + v0 t - g t²/2 — whatever the tumbling —
      within g·dt·t, the global error bound of MuJoCo's first-order integrator (its
      semi-implicit Euler lags the parabola by g·dt·t/2);
    - every run stays finite and warning-free;
    - every run comes to rest: after 4 s the kinetic energy of the whole scene is below
      0.1 % of m·g·0.4 m, the least potential energy a toss releases. A robot still
      bouncing or sliding (1 cm/s of the 12 kg trunk is 0.6 mJ; the bound is ~50 mJ)
      fails. On flat ground and stones every run also has max |v| < 0.05 (rad/s, m/s);
      on the ledge that joint-speed bound is not asserted: a robot lying across the edge
      keeps a foot on it that MuJoCo's soft contact lets creep at ~0.05 rad/s, which the
      energy bound rightly counts as rest (~2e-4 J)."""
    rng = np.random.RandomState(1234)
    spawn_x = 0.9 if arena == "stones" else 0.0
    ground = 0.5 if arena == "ledge" else 0.0
    for seed in range(20):
        start = airborne_state(
            height_m=rng.uniform(LOWEST_TOSS_M, 0.8),
            ground_z_m=ground,
            base_xy_m=(spawn_x, 0.0),
            velocity_world_mps=(rng.uniform(-1.5, 1.5), rng.uniform(-0.5, 0.5), 0.0),
            angular_velocity_world_radps=rng.uniform(-2.0, 2.0, 3),
            rpy_rad=rng.uniform(-0.3, 0.3, 3),
        )
        kick = TrunkKick.random(rng, impulse_range_ns=(0.0, 10.0), start_range_s=(0.0, 1.0))
        sim = QuadrupedSim(arena, seed, initial_state=start, disturbances=[kick])
        model, data = sim.model, sim.data
        model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
        robot_geoms = set(
            np.flatnonzero(model.body_rootid[model.geom_bodyid] == model.body("trunk").id)
        )
        com0, vcom0 = robot_com_and_velocity(sim)
        flying, flight_s = True, 0.0
        for _ in range(4000):
            sim.step_passive()
            if not flying:
                continue
            sim.forward()
            touching = any(
                c.geom1 in robot_geoms or c.geom2 in robot_geoms for c in data.contact[: data.ncon]
            )
            if touching or sim.time_s >= kick.start_s:
                flying = False
                continue
            flight_s = t = sim.time_s
            com, _ = robot_com_and_velocity(sim)
            parabola = com0 + vcom0 * t - 0.5 * np.array([0.0, 0.0, GRAVITY_MPS2]) * t * t
            bound = GRAVITY_MPS2 * sim.dt_s * t
            assert np.abs(com - parabola).max() <= bound, (arena, seed, t)
        assert flight_s >= 0.1, (arena, seed)  # at least 0.1 s of free flight was checked
        assert sim.mujoco_warnings == 0, (arena, seed)
        assert np.all(np.isfinite(data.qpos)), (arena, seed)
        sim.forward()
        mass_kg = model.body_subtreemass[model.body("trunk").id]
        kinetic_j = data.energy[1]
        assert kinetic_j < 1e-3 * mass_kg * GRAVITY_MPS2 * LOWEST_TOSS_M, (arena, seed)
        if arena != "ledge":
            assert np.abs(sim.v).max() < 0.05, (arena, seed)

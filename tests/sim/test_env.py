"""QuadrupedEnv is a conforming dm_env.Environment over the same simulator."""

from __future__ import annotations

import dm_env
import numpy as np
import pytest
from absl.testing import absltest
from dm_env import test_utils

from mp_ompl.errors import OutOfRangeError
from sim import QuadrupedEnv, TrunkKick


class A1EnvConformanceTest(test_utils.EnvironmentTestMixin, absltest.TestCase):
    """dm_env's own conformance checks (specs, FIRST/MID/LAST sequencing)."""

    def make_object_under_test(self) -> QuadrupedEnv:
        return QuadrupedEnv("stones", 0, control_timestep_s=0.002, time_limit_s=0.02)


def test_specs() -> None:
    env = QuadrupedEnv("flat", 0)
    action = env.action_spec()
    assert action.shape == (12,) and action.dtype == np.float64
    np.testing.assert_array_equal(action.maximum, np.full(12, 33.5))
    np.testing.assert_array_equal(action.minimum, np.full(12, -33.5))
    obs = env.observation_spec()
    assert {k: s.shape for k, s in obs.items()} == {"q": (19,), "v": (18,), "foot_contacts": (4,)}
    assert env.control_timestep() == pytest.approx(0.001)


def test_episode_is_deterministic_and_matches_a1sim() -> None:
    def run(seed: int) -> list[np.ndarray]:
        env = QuadrupedEnv("stones", seed, control_timestep_s=0.005, time_limit_s=0.2)
        rng = np.random.default_rng(seed)
        timestep = env.reset()
        observations = [timestep.observation["q"]]
        while not timestep.last():
            timestep = env.step(rng.uniform(-10.0, 10.0, 12))
            observations.append(timestep.observation["q"])
        assert len(observations) == 41  # FIRST + 40 steps of 5 ms
        assert env.sim.time_s == pytest.approx(0.2)
        return observations

    a, b = run(3), run(3)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not np.array_equal(a[-1], run(4)[-1])


def test_observations_are_copies_and_reward_tracks_falls() -> None:
    env = QuadrupedEnv("flat", 0, initial_state="lying")
    first = env.reset()
    second = env.step(np.zeros(12))
    assert first.observation["q"] is not second.observation["q"]
    assert second.reward == 0.0  # lying: the trunk touches the ground
    standing = QuadrupedEnv("flat", 0)
    standing.reset()
    step = standing.step(np.zeros(12))
    assert step.reward == 1.0 and step.step_type == dm_env.StepType.MID
    np.testing.assert_array_equal(step.observation["foot_contacts"], np.ones(4))


def test_invalid_action_raises_instead_of_clipping() -> None:
    env = QuadrupedEnv("flat", 0)
    env.reset()
    action = np.zeros(12)
    action[4] = 40.0
    with pytest.raises(OutOfRangeError, match=r"^tau_nm\[FR_thigh_joint\]=40\.0"):
        env.step(action)


def test_disturbances_apply_in_every_substep() -> None:
    kick = TrunkKick(impulse_ns=np.array([0.0, 0.0, 30.0]), start_s=0.0, duration_s=0.01)
    env = QuadrupedEnv(
        "flat", 0, initial_state="airborne", disturbances=[kick], control_timestep_s=0.01
    )
    env.reset()
    env.step(np.zeros(12))
    # 30 N·s up minus 10 ms of gravity on 13.741 kg: the CoM rises instead of falling.
    assert env.sim.data.qvel[2] > 1.0


def test_bad_control_timestep_is_rejected() -> None:
    with pytest.raises(OutOfRangeError, match=r"^control_timestep_s=0\.0015 not in "):
        QuadrupedEnv("flat", 0, control_timestep_s=0.0015)

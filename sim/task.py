"""The dm_control Task behind :class:`~sim.QuadrupedEnv`: torques in, pinocchio-convention
state out."""

from __future__ import annotations

import collections
from typing import TYPE_CHECKING

import numpy as np
from dm_control.suite import base
from dm_env import specs

if TYPE_CHECKING:
    from sim.physics import QuadrupedPhysics
    from sim.quadruped_sim import QuadrupedSim


class QuadrupedTask(base.Task):
    """Delegates to an :class:`~sim.QuadrupedSim` sharing the environment's physics.

    Observations (float64): ``q`` (19,), ``v`` (18,) in pinocchio's convention,
    ``foot_contacts`` (4,) as 0/1. Action: joint torques (12,), N·m, JOINT_NAMES order,
    bounded by the actuator limits; an out-of-bounds or NaN action raises
    :class:`~sim.errors.InvalidTorqueError` (dm_control would clip silently).
    Reward: 1 while no trunk, hip or thigh touches the environment, else 0 (this task
    hosts controllers; it is not a learning benchmark). No early termination.

    Args:
        host: the simulator whose physics the environment steps.
        random: the random state episodes draw the arena layout from (dm-control style).
    """

    def __init__(self, host: QuadrupedSim, random: np.random.RandomState) -> None:
        super().__init__(random=random)
        self._host = host

    def initialize_episode(self, physics: QuadrupedPhysics) -> None:
        del physics
        self._host.reset(random_state=self.random)

    def before_step(self, action: np.ndarray, physics: QuadrupedPhysics) -> None:
        del physics
        self._host.set_torque(np.asarray(action, dtype=np.float64))

    def action_spec(self, physics: QuadrupedPhysics) -> specs.BoundedArray:
        del physics
        limit = np.array(self._host.torque_limit_nm)
        return specs.BoundedArray((12,), np.float64, -limit, limit, name="joint_torques_nm")

    def observation_spec(self, physics: QuadrupedPhysics) -> collections.OrderedDict:
        del physics
        return collections.OrderedDict(
            q=specs.Array((self._host.robot.nq,), np.float64, name="q"),
            v=specs.Array((self._host.robot.nv,), np.float64, name="v"),
            foot_contacts=specs.Array((4,), np.float64, name="foot_contacts"),
        )

    def get_observation(self, physics: QuadrupedPhysics) -> collections.OrderedDict:
        del physics
        host = self._host
        return collections.OrderedDict(
            q=host.q.copy(),
            v=host.v.copy(),
            foot_contacts=host.foot_contacts.astype(np.float64),
        )

    def get_reward(self, physics: QuadrupedPhysics) -> float:
        del physics
        return 0.0 if self._host.fell else 1.0

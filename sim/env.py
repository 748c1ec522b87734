"""The A1 as a dm_env environment (dm_control ``control.Environment``)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from dm_control.rl import control

from mp_ompl.errors import OutOfRangeError
from robots import A1, QuadrupedDescription
from sim.arenas import Arena
from sim.disturbances import Disturbance
from sim.initial_states import InitialState
from sim.model import SimParams
from sim.quadruped_sim import QuadrupedSim, as_random_state
from sim.task import QuadrupedTask


class QuadrupedEnv(control.Environment):
    """dm_env ``Environment`` over the same model and simulator as :class:`~sim.QuadrupedSim`.

    ``reset()`` starts an episode (arena layout drawn from ``random_state``), ``step(tau)``
    holds the torques for ``control_timestep_s`` (an integer number of 1 ms physics steps,
    disturbances applied in each). Specs: see :class:`~sim.task.QuadrupedTask`. The simulator is
    available as :attr:`sim` for anything beyond the dm_env interface.

    Args:
        arena: ``"flat"``, ``"stones"``, ``"ledge"`` or an Arena.
        random_state: int seed or ``np.random.RandomState`` (required).
        initial_state: as for :class:`~sim.QuadrupedSim`.
        disturbances: scheduled forces (times after each reset).
        control_timestep_s: time between actions, s (multiple of the 1 ms physics step).
        time_limit_s: episode length, s.
        params: model parameters.
        robot: the robot's description (the A1's by default).

    Raises:
        OutOfRangeError: bad timestep or time limit, or any QuadrupedSim argument error.
    """

    def __init__(
        self,
        arena: str | Arena = "flat",
        random_state: np.random.RandomState | int | None = None,
        *,
        initial_state: str | InitialState | tuple[np.ndarray, np.ndarray] = "standing",
        disturbances: Sequence[Disturbance] = (),
        control_timestep_s: float = 0.001,
        time_limit_s: float = float("inf"),
        params: SimParams | None = None,
        robot: QuadrupedDescription = A1,
    ) -> None:
        random = as_random_state(random_state)  # type: ignore[arg-type]
        sim = QuadrupedSim(
            arena,
            random,
            initial_state=initial_state,
            disturbances=disturbances,
            params=params,
            robot=robot,
        )
        ratio = control_timestep_s / sim.dt_s
        if not (np.isfinite(ratio) and ratio >= 1.0 - 1e-9 and abs(ratio - round(ratio)) < 1e-9):
            raise OutOfRangeError(
                "control_timestep_s", control_timestep_s, f"multiples of {sim.dt_s} s"
            )
        if not time_limit_s > 0.0:
            raise OutOfRangeError("time_limit_s", time_limit_s, "(0, inf] s")
        self._sim = sim
        super().__init__(
            sim.physics,
            QuadrupedTask(sim, random),
            time_limit=time_limit_s,
            n_sub_steps=round(ratio),
        )

    @property
    def sim(self) -> QuadrupedSim:
        """The simulator stepping this environment's physics."""
        return self._sim

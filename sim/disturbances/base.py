"""The disturbance interface: a force on one robot body, held over a window of sim time."""

from __future__ import annotations

import abc
from typing import NamedTuple

import numpy as np

from mp_ompl.errors import OutOfRangeError
from robots import QuadrupedDescription

#: Longest disturbance window accepted, s.
MAX_DURATION_S = 600.0


class ForceSchedule(NamedTuple):
    """A disturbance resolved against a physics time step (what the simulator applies).

    Attributes:
        first_step: index of the first physics step (from reset) the force acts in.
        end_step: one past the last such step.
        body: MuJoCo body name the force acts on, or ``None`` for the simulated robot's
            trunk (its description's ``trunk_body``).
        site: MuJoCo site name where it acts, or ``None`` for the body's centre of mass.
        force_world_n: constant force (3,), world frame, N.
    """

    first_step: int
    end_step: int
    body: str | None
    site: str | None
    force_world_n: np.ndarray


class Disturbance(abc.ABC):
    """An external force on the robot, scheduled in simulation time.

    Subclasses are frozen dataclasses with ``start_s`` and ``duration_s`` fields. Times are
    rounded to the nearest physics step; the force acts in every step whose start time lies
    in ``[start_s, start_s + duration_s)``.
    """

    start_s: float
    duration_s: float

    @abc.abstractmethod
    def schedule(self, timestep_s: float) -> ForceSchedule:
        """Resolve against the physics step ``timestep_s`` (s)."""

    @abc.abstractmethod
    def impulse_world_ns(self, timestep_s: float) -> np.ndarray:
        """Linear impulse (3,) the disturbance delivers once applied in full, world, N·s."""

    @abc.abstractmethod
    def describe(self) -> dict[str, object]:
        """JSON-friendly summary."""

    def check_robot(self, robot: QuadrupedDescription) -> None:
        """Check that the disturbance can act on ``robot`` (the simulator calls it when
        the disturbance is given); nothing to check by default.

        Raises:
            OutOfRangeError: it names a part ``robot`` does not have.
        """
        del robot

    def _step_window(self, timestep_s: float) -> tuple[int, int]:
        first = round(self.start_s / timestep_s)
        count = round(self.duration_s / timestep_s)
        return first, first + count


def check_window(start_s: float, duration_s: float) -> None:
    """Validate a disturbance's timing.

    Raises:
        OutOfRangeError: negative or non-finite start, or a duration outside
            [0.001, 600] s (at least one 1 ms physics step).
    """
    if not (np.isfinite(start_s) and start_s >= 0.0):
        raise OutOfRangeError("start_s", start_s, "[0, inf) s")
    if not (np.isfinite(duration_s) and 0.001 <= duration_s <= MAX_DURATION_S):
        raise OutOfRangeError("duration_s", duration_s, f"[0.001, {MAX_DURATION_S}] s")


def check_vector(field: str, value: object, limit: float, unit: str) -> np.ndarray:
    """A finite 3-vector with norm at most ``limit``, as a read-only float64 array.

    Raises:
        OutOfRangeError: wrong length, non-finite, or too large.
    """
    vector = np.array(value, dtype=np.float64).reshape(-1)
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise OutOfRangeError(field, value, f"3 finite values, {unit}")
    norm = float(np.linalg.norm(vector))
    if norm > limit:
        raise OutOfRangeError(f"|{field}|", norm, f"[0, {limit}] {unit}")
    vector.setflags(write=False)
    return vector

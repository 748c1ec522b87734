"""An impulsive kick on the trunk."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mp_ompl.errors import OutOfRangeError
from sim.disturbances.base import Disturbance, ForceSchedule, check_vector, check_window

#: Largest kick accepted, N·s (the A1 weighs 13.7 kg: 50 N·s is 3.6 m/s).
MAX_IMPULSE_NS = 50.0


@dataclass(frozen=True, eq=False)
class TrunkKick(Disturbance):
    """A linear impulse on the trunk's centre of mass, spread evenly over ``duration_s``.

    The force is ``impulse_ns / (n dt)`` over the ``n`` physics steps of the window, so the
    delivered impulse equals ``impulse_ns`` exactly, whatever the rounding of the window.

    Attributes:
        impulse_ns: impulse (3,), world frame, N·s (norm at most 50).
        start_s: when the kick starts, s of sim time after reset.
        duration_s: contact time of the kick, s (default 10 ms).

    Raises:
        OutOfRangeError: bad impulse or timing.
    """

    impulse_ns: np.ndarray = field(default_factory=lambda: np.zeros(3))
    start_s: float = 0.5
    duration_s: float = 0.01

    def __post_init__(self) -> None:
        check_window(self.start_s, self.duration_s)
        vector = check_vector("impulse_ns", self.impulse_ns, MAX_IMPULSE_NS, "N·s")
        object.__setattr__(self, "impulse_ns", vector)

    @classmethod
    def random(
        cls,
        random_state: np.random.RandomState,
        *,
        impulse_range_ns: tuple[float, float] = (5.0, 20.0),
        start_range_s: tuple[float, float] = (0.5, 1.0),
        duration_s: float = 0.01,
    ) -> TrunkKick:
        """A horizontal kick of random direction, magnitude and start, drawn from
        ``random_state``.

        Raises:
            OutOfRangeError: a range with lo > hi or outside the accepted values.
        """
        for name, (lo, hi) in (
            ("impulse_range_ns", impulse_range_ns),
            ("start_range_s", start_range_s),
        ):
            if not 0.0 <= lo <= hi:
                raise OutOfRangeError(name, (lo, hi), "0 <= lo <= hi")
        magnitude = random_state.uniform(*impulse_range_ns)
        heading = random_state.uniform(-np.pi, np.pi)
        start = random_state.uniform(*start_range_s)
        impulse = magnitude * np.array([np.cos(heading), np.sin(heading), 0.0])
        return cls(impulse_ns=impulse, start_s=float(start), duration_s=duration_s)

    def schedule(self, timestep_s: float) -> ForceSchedule:
        first, end = self._step_window(timestep_s)
        force = self.impulse_ns / ((end - first) * timestep_s)
        return ForceSchedule(first, end, None, None, force)  # None: the robot's trunk

    def impulse_world_ns(self, timestep_s: float) -> np.ndarray:
        del timestep_s
        return self.impulse_ns.copy()

    def describe(self) -> dict[str, object]:
        return {
            "type": "trunk_kick",
            "impulse_ns": self.impulse_ns.tolist(),
            "start_s": self.start_s,
            "duration_s": self.duration_s,
        }

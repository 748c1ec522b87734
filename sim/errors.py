"""The one error ``sim`` adds to :mod:`mp_ompl.errors` (it carries MuJoCo's data).

Everything else ``sim`` raises is one of :mod:`mp_ompl.errors`' classes:
``OutOfRangeError`` (a value or a torque beyond its range), ``UnknownNameError`` (arena,
scenario, controller, initial state), ``MalformedArrayError`` (a state of the wrong shape,
non-finite or with a bad quaternion), ``SolverError`` (MuJoCo rejects the model),
``UnavailableError`` (no rendering or video encoder).
"""

from __future__ import annotations

from collections.abc import Iterable

from mp_ompl.errors import SolverError


class PhysicsDivergedError(SolverError):
    """MuJoCo flagged the state as invalid (NaN/huge position, velocity or acceleration).

    MuJoCo's automatic reset is disabled in our models, so the diverged state stays in
    ``physics.data`` for inspection instead of being silently replaced by the initial one.

    Attributes:
        time_s: simulation time at which it was detected, s.
        warnings: names of the MuJoCo warnings raised (``("mjWARN_BADQACC",)``).
    """

    def __init__(self, time_s: float, warnings: Iterable[str]) -> None:
        self.time_s = float(time_s)
        self.warnings = tuple(warnings)
        super().__init__(
            "mujoco",
            f"simulation diverged at t={self.time_s:.4f} s ({', '.join(self.warnings)})",
        )

"""dm_control's Physics for a quadruped, stepping through the simulator that owns it."""

from __future__ import annotations

from typing import Protocol

from dm_control import mujoco as dm_mujoco


class PhysicsHost(Protocol):
    """The simulator that owns a :class:`QuadrupedPhysics` (:class:`~sim.QuadrupedSim`)."""

    def _advance(self) -> None:
        """One physics step with the current controls, disturbances and checks."""
        ...


class QuadrupedPhysics(dm_mujoco.Physics):
    """A dm_control ``Physics`` whose :meth:`step` is the owning :class:`~sim.QuadrupedSim`'s.

    Every physics step then applies the scheduled disturbances, keeps MuJoCo's derived
    quantities (kinematics, contacts, sensors) in sync with the new state, counts warnings
    and raises :class:`~sim.errors.PhysicsDivergedError` on a diverged state — whether it
    is driven by :class:`~sim.QuadrupedSim` or by a dm_control ``Environment``
    (:class:`~sim.QuadrupedEnv`).
    """

    _host: PhysicsHost | None = None

    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` physics steps holding the current controls."""
        host = self._host
        if host is None:
            super().step(nstep)
            return
        for _ in range(nstep):
            host._advance()

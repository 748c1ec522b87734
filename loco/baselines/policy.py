"""The baselines behind the executive's interface, so one experiment loop runs all methods.

``single`` runs the commanded primitive's controller alone for the whole run, whatever
happens (what the primitives do without planning); ``fsm`` runs
:class:`loco.baselines.fsm.RecoveryStateMachine`. Both expose what
:func:`loco.run.run_experiment` reads from an :class:`loco.executive.Executive`: ``tick``,
``events`` (the same "switch" records), ``active_index``, ``commanded_active``,
``active_since_s``, ``ground``, ``command``, ``config``, ``requests`` (0: they never plan),
``replan_requested`` and ``primitives_at``.
"""

from __future__ import annotations

import numpy as np

from control.model import Robot, default_robot
from control.primitives import PRIMITIVES, quadruped_primitives
from loco.baselines.fsm import RecoveryStateMachine
from loco.executive import DAMPING, PRIMITIVE_INDEX, Command, ExecutiveConfig
from loco.ground import GroundEstimate
from mp_ompl.errors import UnknownNameError

#: The methods of :func:`make_baseline`.
BASELINES = ("single", "fsm")


class BaselinePolicy:
    """A baseline as an executive-shaped policy (see the module text).

    Args:
        method: ``"single"`` or ``"fsm"``.
        command: the commanded primitive and ξ.
        ground_z_m: the ground height the primitives assume at the start (m).
        config: only ``dt_s`` is used.
        robot: the robot (the A1 by default).
        stand_up_xi: Stand's ξ of the state machine's stand-up (None: the A1's, see
            :class:`loco.baselines.fsm.RecoveryStateMachine`).

    Raises:
        UnknownNameError: another method.
    """

    def __init__(
        self,
        method: str,
        command: Command,
        *,
        ground_z_m: float = 0.0,
        config: ExecutiveConfig | None = None,
        robot: Robot | None = None,
        stand_up_xi: tuple[float, ...] | None = None,
    ) -> None:
        if method not in BASELINES:
            raise UnknownNameError("baseline", method, BASELINES)
        self.method = method
        self.robot = robot or default_robot()
        self._stand_up_xi = stand_up_xi
        self.config = config or ExecutiveConfig()
        self.command = Command(command[0], tuple(float(a) for a in command[1]))
        self.ground = GroundEstimate(ground_z_m, self.robot.foot_radius_m)
        self.events: list[dict] = []
        self.requests = 0
        self.replan_requested = False
        self.active = DAMPING
        self.active_xi: tuple[float, ...] = ()
        self.active_since_s = 0.0
        self._prim_cache: dict[float, dict[str, object]] = {}
        self._fsm: RecoveryStateMachine | None = None
        self._controller = None
        self._started = False

    @property
    def active_index(self) -> int:
        return PRIMITIVE_INDEX.get(self.active, -1)

    @property
    def commanded_active(self) -> bool:
        return self.active == self.command.primitive and np.allclose(
            self.active_xi, self.command.args
        )

    def primitives_at(self, ground_z_m: float) -> dict[str, object]:
        """The identified primitives over flat ground at ``ground_z_m`` (cached)."""
        prims = self._prim_cache.get(ground_z_m)
        if prims is None:
            prims = {p.name: p for p in quadruped_primitives(ground_z_m, self.robot)}
            self._prim_cache[ground_z_m] = prims
        return prims

    def _note(self, t: float, name: str, xi: tuple[float, ...], reason: str) -> None:
        if name == self.active and xi == self.active_xi:
            return
        self.events.append(
            {
                "t_s": round(float(t), 6),
                "type": "switch",
                "primitive": name,
                "args": list(xi),
                "previous": self.active,
                "reason": reason,
            }
        )
        self.active, self.active_xi, self.active_since_s = name, xi, float(t)

    def _start(self, q: np.ndarray, v: np.ndarray, t: float) -> None:
        self._started = True
        cmd = self.command
        if self.method == "single":
            prim = PRIMITIVES[cmd.primitive](robot=self.robot, identified=False)
            self._controller = prim.make_controller()
            self._controller.reset(np.concatenate([q, v]), cmd.args, t)
            self._note(t, cmd.primitive, cmd.args, "single: the command alone")
        else:
            self._fsm = RecoveryStateMachine(cmd.primitive, cmd.args, self.robot, self._stand_up_xi)
            self._fsm.reset(q, v, t)

    def tick(
        self,
        q: np.ndarray,
        v: np.ndarray,
        contacts: np.ndarray,
        foot_pos_world: np.ndarray,
        t_s: float,
    ) -> np.ndarray:
        """Joint torques (12,) (N·m); a non-finite state gets zero torque (there is no
        finite velocity to damp)."""
        self.ground.update(contacts, foot_pos_world)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            return np.zeros(self.robot.nj)
        if not self._started:
            self._start(q, v, t_s)
        if self._controller is not None:
            return self._controller.compute(q, v, contacts, t_s)
        fsm = self._fsm
        tau = fsm.compute(q, v, contacts, t_s)
        name = fsm.active
        xi = self.command.args if name == self.command.primitive else ()
        if name == "stand" and fsm.mode.value == "stand-up":
            xi = fsm.stand_up_xi
        reason = fsm.transitions[-1].reason if fsm.transitions else "start"
        self._note(t_s, DAMPING if name == "passive" else name, tuple(xi), f"fsm: {reason}")
        return tau

"""What the executive talks to, as typed protocols (structural: nothing need subclass them).

- :class:`PlannerHost`: the planning host the executive sends requests to and polls for
  replies (:class:`loco.planning_worker.AsyncPlanner`, ``LockstepPlanner``, a test's
  scripted planner).
- :class:`Plant`: the robot the 1 kHz loop measures and drives (:class:`sim.QuadrupedSim`);
  :meth:`loco.executive.Executive.tick_plant` reads one.
- :class:`Primitive`, :class:`Controller`, :class:`StateSet`, :class:`Convergence`: what
  the executive reads from the robot's primitives and their controllers.
- :class:`ExecutiveHost`: what the executive's parts (path follower, replanning triggers,
  fallback rules) use of the executive that holds them; a new fallback rule is written
  against it.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from control.model import Robot
    from loco.executive.common import Command
    from loco.ground import GroundEstimate
    from loco.planning_worker import PlanReply, PlanRequest
    from loco.switches import SwitchKind


class PlannerEvent(Protocol):
    """A planner host's health event (worker died, hung, restarted, ...)."""

    @property
    def kind(self) -> str: ...

    @property
    def detail(self) -> str: ...


@runtime_checkable
class PlannerHost(Protocol):
    """The planning host, as the executive uses it (started and closed by its owner)."""

    def submit(self, request: PlanRequest, tick: int) -> None:
        """Send a request (tick: the executive's tick count, for lockstep latency)."""
        ...

    def poll(self, tick: int) -> PlanReply | None:
        """A reply ready by this tick, or None; never blocks."""
        ...

    def check_health(self, t_s: float) -> None:
        """Check the worker (restart a dead or hung one); findings go to :meth:`events`."""
        ...

    def events(self) -> Iterable[PlannerEvent]:
        """The health events since the last call."""
        ...


@runtime_checkable
class Plant(Protocol):
    """The robot under control: its measured state and the torques it takes.

    Shapes for the A1: q (19,) with the base quaternion xyzw at q[3:7], v (18,) with the
    base's linear velocity in the body frame at v[:3], foot_contacts (4,) bool,
    foot_pos_world (4, 3) (m).
    """

    @property
    def q(self) -> np.ndarray: ...

    @property
    def v(self) -> np.ndarray: ...

    @property
    def foot_contacts(self) -> np.ndarray: ...

    @property
    def foot_pos_world(self) -> np.ndarray: ...

    @property
    def time_s(self) -> float: ...

    @property
    def dt_s(self) -> float: ...

    def step(self, tau_nm: np.ndarray) -> None:
        """Apply joint torques (12,) (N·m) for one tick."""
        ...


class StateSet(Protocol):
    """A set of states for arguments ξ (S, C)."""

    def contains(self, x: np.ndarray, xi: np.ndarray) -> bool: ...


class Convergence(Protocol):
    """The closed loop's exponential convergence ``M e^{-α τ} d0 + ε``."""

    @property
    def m(self) -> float: ...

    @property
    def alpha_per_s(self) -> float: ...

    @property
    def epsilon(self) -> float: ...


class Controller(Protocol):
    """A primitive's control law (Roll's too)."""

    tau_max: np.ndarray | float

    def reset(self, x0: np.ndarray, xi: tuple[float, ...], t0_s: float) -> None: ...

    def compute(
        self, q: np.ndarray, v: np.ndarray, contacts: np.ndarray, t_s: float
    ) -> np.ndarray: ...


class Primitive(Protocol):
    """What the executive reads from a motion primitive
    (:class:`mp_ompl.primitive.MotionPrimitive`)."""

    name: str
    args: object  # the argument box: ``low``, ``high`` (n_args,)
    safe_roa: StateSet
    safe_set: StateSet
    convergence: Convergence
    deviation_weights: np.ndarray

    def setpoint_batch(self, x0: np.ndarray, xi: np.ndarray, t: np.ndarray) -> np.ndarray: ...

    def dt_min(self, x0: np.ndarray, xi: np.ndarray, t0: float) -> float: ...

    def deviation_sq(self, x0: np.ndarray, xi: np.ndarray, t0: float) -> float: ...

    def dead_time_s(self, x0: np.ndarray, xi: np.ndarray, t0: float) -> float: ...

    def make_controller(self, **options: object) -> Controller: ...


class ExecutiveHost(Protocol):
    """The executive as its parts see it: the running primitive, the one way to switch, the
    path, the replanning trigger, the log."""

    robot: Robot
    command: Command
    ground: GroundEstimate
    active: str
    active_xi: tuple[float, ...]
    active_since_s: float
    tick_count: int
    controllers: Mapping[str, Controller]
    planner: PlannerHost

    @property
    def commanded_active(self) -> bool: ...

    @property
    def in_c(self) -> bool:
        """Whether the state is in the active primitive's C (debounced)."""
        ...

    @property
    def path(self) -> object | None:
        """The path being followed (None: none)."""
        ...

    def primitives_at(self, ground_z_m: float) -> dict[str, Primitive]: ...

    def batches(self, p: Primitive) -> bool:
        """Whether primitive ``p``'s setpoint runs on columns (False once any instance of
        it found that it does not)."""
        ...

    def switch(
        self,
        name: str,
        xi: tuple[float, ...],
        x: np.ndarray,
        t: float,
        reason: str,
        kind: SwitchKind,
    ) -> None: ...

    def enter_damping(self, t: float, reason: str, kind: SwitchKind) -> None: ...

    def drop_path(self, t: float, reason: str) -> None: ...

    def request_plan(self, t: float, trigger: str, urgent: bool = False, **info) -> None: ...

    def log(self, t: float, event_type: str, /, **data) -> None: ...

    def fault(self, t: float, kind: str, detail: str) -> None: ...

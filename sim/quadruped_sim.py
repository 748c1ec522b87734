"""The fast A1 host for a 1 kHz control loop: one call, one 1 ms MuJoCo step."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
from dm_control.mujoco import wrapper

from mp_ompl.errors import MalformedArrayError, OutOfRangeError, SolverError
from robots import A1, QuadrupedDescription
from sim.arenas import Arena, make_arena
from sim.disturbances import Disturbance
from sim.errors import PhysicsDivergedError
from sim.initial_states import InitialState, initial_state
from sim.model import (
    ROOT_JOINT,
    SimParams,
    build_spec,
    fall_contact_sensors,
    foot_contact_sensors,
)
from sim.physics import QuadrupedPhysics
from sim.state import q_to_qpos, rotation_from_q, v_to_qvel
from sim.state import validate_state as _validate_state

#: Largest passive joint damping accepted, N·m·s/rad.
MAX_PASSIVE_DAMPING_NMS = 50.0
_BADQPOS = int(mujoco.mjtWarning.mjWARN_BADQPOS)
_BADQVEL = int(mujoco.mjtWarning.mjWARN_BADQVEL)
_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)
_DIVERGENCE_WARNINGS = (_BADQPOS, _BADQVEL, _BADQACC)


def as_random_state(random_state: np.random.RandomState | int) -> np.random.RandomState:
    """A ``np.random.RandomState`` from one or from an int seed in [0, 2**32).

    Raises:
        OutOfRangeError: anything else (``None`` included: seeds are explicit).
    """
    if isinstance(random_state, np.random.RandomState):
        return random_state
    if isinstance(random_state, (int, np.integer)) and not isinstance(random_state, bool):
        if not 0 <= int(random_state) < 2**32:
            raise OutOfRangeError("random_state", random_state, "[0, 2**32) (int seed)")
        return np.random.RandomState(int(random_state))
    raise OutOfRangeError(
        "random_state", random_state, "an int seed or np.random.RandomState (explicit)"
    )


def _consecutive_slice(ids: Sequence[int], kind: str, arena: str) -> slice:
    start = int(ids[0])
    if list(ids) != list(range(start, start + len(ids))):
        raise SolverError("mujoco", f"arena {arena!r}: {kind} are not consecutive: {list(ids)}")
    return slice(start, start + len(ids))


class QuadrupedSim:
    """The Unitree A1 in an arena, stepped 1 ms at a time with 12 joint torques.

    State is read in pinocchio's free-flyer convention (:mod:`sim.state`): ``q`` (19,) =
    base position (world, m), base quaternion (x, y, z, w), 12 joint angles (rad);
    ``v`` (18,) = base linear velocity (base frame, m/s), base angular velocity (base
    frame, rad/s), 12 joint velocities (rad/s). Joints are in
    ``robot.joint_names`` order in ``q``, ``v``, torques and MuJoCo alike.

    Cheap reads: :attr:`q`, :attr:`v`, :attr:`foot_contacts` and :attr:`foot_pos_world`
    return preallocated arrays (or views into MuJoCo's data) that the next step
    overwrites; copy them to keep them. Nothing is allocated per step.

    Args:
        arena: ``"flat"``, ``"stones"``, ``"ledge"`` or an :class:`~sim.arenas.Arena`.
        random_state: int seed or ``np.random.RandomState`` (required, dm-control style);
            the arena draws its geometry from it at construction and its episode layout
            at every :meth:`reset`.
        initial_state: a name of :data:`sim.initial_states.INITIAL_STATES` (built on the
            arena's spawn surface) or an :class:`~sim.initial_states.InitialState` /
            ``(q, v)`` pair.
        disturbances: scheduled forces, times in s after each reset.
        params: physical parameters and options of the model.
        robot: the robot's description (the A1's by default).
        passive_damping_nms_per_rad: extra joint damping added in :meth:`step_passive`.

    Raises:
        OutOfRangeError, UnknownNameError, MalformedArrayError: bad arguments.
        SolverError: MuJoCo rejects the model.
    """

    def __init__(
        self,
        arena: str | Arena = "flat",
        random_state: np.random.RandomState | int | None = None,
        *,
        initial_state: str | InitialState | tuple[np.ndarray, np.ndarray] = "standing",
        disturbances: Sequence[Disturbance] = (),
        params: SimParams | None = None,
        robot: QuadrupedDescription = A1,
        passive_damping_nms_per_rad: float = 0.0,
    ) -> None:
        self.robot = robot
        self._random = as_random_state(random_state)  # type: ignore[arg-type]
        self._arena = make_arena(arena)
        self._params = params or SimParams()
        spec = build_spec(self._params, robot)
        self._arena.build(spec, self._random)
        try:
            model = spec.compile()
        except ValueError as exc:
            raise SolverError("mujoco", f"arena {self._arena.name!r}: {exc}") from exc
        self._physics = QuadrupedPhysics.from_model(wrapper.MjModel(model))
        self._physics._host = self
        self._model: mujoco.MjModel = model
        self._data: mujoco.MjData = self._physics.data.ptr
        self._bind(model, self._data)
        self._passive_damping = 0.0
        self.passive_damping_nms_per_rad = passive_damping_nms_per_rad
        self._initial: InitialState = self._resolve_initial(initial_state)
        self._disturbances: tuple[Disturbance, ...] = self._check_disturbances(disturbances)
        self.reset()

    # ------------------------------------------------------------------ construction
    def _bind(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        name = self._arena.name
        root = m.joint(ROOT_JOINT).id
        if m.jnt_qposadr[root] != 0 or m.jnt_dofadr[root] != 0:
            raise SolverError(
                "mujoco", f"arena {name!r}: the robot's free joint is not the first joint"
            )
        robot = self.robot
        NQ, NV = robot.nq, robot.nv
        joint_ids = [m.joint(j).id for j in robot.joint_names]
        if [int(m.jnt_qposadr[j]) for j in joint_ids] != list(range(7, NQ)):
            raise SolverError(
                "mujoco", f"arena {name!r}: leg joints are not qpos[7:] in joint_names order"
            )
        actuated = [int(m.actuator_trnid[a, 0]) for a in range(m.nu)]
        if m.nu != robot.n_joints or actuated != joint_ids:
            raise SolverError(
                "mujoco", f"arena {name!r}: actuators are not the leg joints in order"
            )

        self._trunk_id = m.body(robot.trunk_body).id
        self._robot_qpos = d.qpos[0:NQ]
        self._robot_qvel = d.qvel[0:NV]
        self._base_rot = d.xmat[self._trunk_id].reshape(3, 3)
        self._ctrl = d.ctrl
        self._qfrc_applied = d.qfrc_applied
        adr = m.sensor_adr
        foot = _consecutive_slice(
            [adr[m.sensor(s).id] for s in foot_contact_sensors(robot)], "foot sensors", name
        )
        fall = _consecutive_slice(
            [adr[m.sensor(s).id] for s in fall_contact_sensors(robot)], "fall sensors", name
        )
        self._foot_found = d.sensordata[foot]
        self._fall_found = d.sensordata[fall]
        sites = _consecutive_slice([m.site(s).id for s in robot.foot_frames], "foot sites", name)
        self._foot_pos = d.site_xpos[sites]
        self._warning_counts = d.warning.number
        self._torque_limit = np.ascontiguousarray(m.actuator_ctrlrange[:, 1])
        self._torque_limit.setflags(write=False)
        self._base_damping = m.dof_damping[6:NV].copy()
        self._joint_damping = m.dof_damping[6:NV]

        self._q = np.empty(NQ)
        self._v = np.empty(NV)
        # Preallocated views for the q/v conversion (see sim.state for the convention).
        qp, qv = self._robot_qpos, self._robot_qvel
        self._q_pairs = ((self._q[0:3], qp[0:3]), (self._q[3:6], qp[4:7]), (self._q[7:], qp[7:]))
        self._v_lin, self._v_rest = self._v[0:3], self._v[3:]
        self._qvel_lin, self._qvel_rest = qv[0:3], qv[3:]
        self._base_rot_t = self._base_rot.T
        self._no_fall = np.zeros(len(robot.fall_bodies)).tobytes()
        self._contacts = np.zeros(robot.n_legs, dtype=bool)
        self._limits = self._torque_limit.tolist()
        self._zero3 = np.zeros(3)
        self._q_stamp = -1
        self._v_stamp = -1

    def _resolve_initial(
        self, state: str | InitialState | tuple[np.ndarray, np.ndarray]
    ) -> InitialState:
        if isinstance(state, str):
            return initial_state(state, ground_z_m=self._arena.spawn_height_m, robot=self.robot)
        try:
            q, v = state
        except (TypeError, ValueError):
            raise MalformedArrayError(
                "initial_state", type(state).__name__, "a name or a (q, v) pair"
            ) from None
        q, v = _validate_state(q, v, self.robot)
        return InitialState(q.copy(), v.copy())

    def _check_disturbances(self, disturbances: Sequence[Disturbance]) -> tuple[Disturbance, ...]:
        result = tuple(disturbances)
        for index, item in enumerate(result):
            if not isinstance(item, Disturbance):
                raise OutOfRangeError(
                    f"disturbances[{index}]", item, "sim.disturbances.Disturbance instances"
                )
            item.check_robot(self.robot)
        return result

    def named_state(self, name: str, **kwargs: object) -> InitialState:
        """The named initial state built on this arena's spawn surface.

        Raises:
            UnknownNameError: not a name of :data:`sim.initial_states.INITIAL_STATES`.
        """
        kwargs.setdefault("ground_z_m", self._arena.spawn_height_m)
        kwargs.setdefault("robot", self.robot)
        return initial_state(name, **kwargs)

    # ------------------------------------------------------------------ episode
    def reset(
        self,
        initial_state: str | InitialState | tuple[np.ndarray, np.ndarray] | None = None,
        random_state: np.random.RandomState | int | None = None,
        disturbances: Sequence[Disturbance] | None = None,
    ) -> None:
        """Start a new episode at t = 0.

        Args:
            initial_state: new start (name or (q, v)); ``None`` keeps the current one.
            random_state: replaces the simulator's random state before the arena draws
                this episode's layout; ``None`` keeps drawing from the current one.
            disturbances: new schedule; ``None`` keeps the current one.

        Raises:
            MalformedArrayError, OutOfRangeError, UnknownNameError: bad arguments.
        """
        if random_state is not None:
            self._random = as_random_state(random_state)
        if initial_state is not None:
            self._initial = self._resolve_initial(initial_state)
        if disturbances is not None:
            self._disturbances = self._check_disturbances(disturbances)
        m, d = self._model, self._data
        mujoco.mj_resetData(m, d)
        self._arena.initialize_episode(self._physics, self._random)
        q, v = self._initial
        q_to_qpos(q, out=self._robot_qpos)
        v_to_qvel(v, rotation_from_q(q), out=self._robot_qvel)
        self._joint_damping[:] = self._base_damping
        self._passive_active = False
        dt = float(m.opt.timestep)
        self._schedule = []
        for disturbance in self._disturbances:
            plan = disturbance.schedule(dt)
            body = self._trunk_id if plan.body is None else m.body(plan.body).id
            point = d.xipos[body] if plan.site is None else d.site_xpos[m.site(plan.site).id]
            force = np.array(plan.force_world_n, dtype=np.float64)
            self._schedule.append((plan.first_step, plan.end_step, body, point, force))
        self._qfrc_dirty = False
        self._step_count = 0
        self._q_stamp = self._v_stamp = -1
        mujoco.mj_forward(m, d)
        self._check_divergence()
        self._has_fallen = self.fell
        self._fall_time_s = 0.0 if self._has_fallen else None

    # ------------------------------------------------------------------ stepping
    def step(self, tau_nm: np.ndarray) -> None:
        """Apply 12 joint torques (N·m, ``robot.joint_names`` order) for one physics step (1 ms).

        Raises:
            OutOfRangeError: ``tau_nm`` does not have shape (12,).
            OutOfRangeError: a NaN, infinite or over-limit torque (field ``tau_nm[joint]``);
                nothing is clipped.
            PhysicsDivergedError: MuJoCo flagged the new state as invalid.
        """
        self.set_torque(tau_nm)
        self._advance()

    def set_torque(self, tau_nm: np.ndarray) -> None:
        """Validate 12 joint torques (N·m) and hold them for the next physics steps.

        Raises:
            OutOfRangeError: ``tau_nm`` does not have shape (12,).
            OutOfRangeError: a NaN, infinite or over-limit torque (field ``tau_nm[joint]``).
        """
        if not isinstance(tau_nm, np.ndarray) or tau_nm.shape != (12,):
            tau_nm = np.asarray(tau_nm, dtype=np.float64)
            if tau_nm.shape != (12,):
                raise MalformedArrayError("tau_nm.shape", tau_nm.shape, "(12,)")
        # A Python loop over 12 floats beats numpy's ufunc + reduction overhead here; the
        # chained comparison is False for NaN as well as for out-of-range values.
        for index, (value, limit) in enumerate(zip(tau_nm.tolist(), self._limits, strict=True)):
            if not -limit <= value <= limit:
                raise OutOfRangeError(
                    f"tau_nm[{self.robot.joint_names[index]}]", value, f"[{-limit}, {limit}] N·m"
                )
        if self._passive_active:
            self._joint_damping[:] = self._base_damping
            self._passive_active = False
        self._ctrl[:] = tau_nm

    def step_passive(self) -> None:
        """One physics step with zero motor torque and the passive joint damping on.

        The damping (:attr:`passive_damping_nms_per_rad`, on top of the model's own) is
        MuJoCo joint damping, integrated implicitly, like a motor braking by back-EMF.

        Raises:
            PhysicsDivergedError: MuJoCo flagged the new state as invalid.
        """
        if not self._passive_active:
            self._joint_damping[:] = self._base_damping + self._passive_damping
            self._passive_active = True
        self._ctrl.fill(0.0)
        self._advance()

    def _advance(self) -> None:
        """One physics step with the current controls (mj_step1 has run for this state)."""
        m, d = self._model, self._data
        if self._schedule:
            self._apply_disturbances()
        mujoco.mj_step2(m, d)
        mujoco.mj_step1(m, d)  # kinematics, contacts and sensors of the new state
        self._step_count += 1
        counts = self._warning_counts
        if counts[_BADQPOS] or counts[_BADQVEL] or counts[_BADQACC]:
            self._check_divergence()
        if not self._has_fallen and self._fall_found.tobytes() != self._no_fall:
            self._has_fallen = True
            self._fall_time_s = float(d.time)

    def _apply_disturbances(self) -> None:
        m, d = self._model, self._data
        if self._qfrc_dirty:
            self._qfrc_applied.fill(0.0)
            self._qfrc_dirty = False
        k = self._step_count
        for first, end, body, point, force in self._schedule:
            if first <= k < end:
                mujoco.mj_applyFT(m, d, force, self._zero3, point, body, self._qfrc_applied)
                self._qfrc_dirty = True
        if not self._qfrc_dirty and all(k >= end for _, end, *_ in self._schedule):
            self._schedule = []

    def _check_divergence(self) -> None:
        counts = self._warning_counts
        raised = [mujoco.mjtWarning(i).name for i in _DIVERGENCE_WARNINGS if counts[i] > 0]
        if raised:
            raise PhysicsDivergedError(float(self._data.time), raised)

    def forward(self) -> None:
        """Recompute derived quantities after editing :attr:`physics` data by hand."""
        mujoco.mj_forward(self._model, self._data)
        self._q_stamp = self._v_stamp = -1
        self._check_divergence()

    # ------------------------------------------------------------------ reads
    @property
    def q(self) -> np.ndarray:
        """Configuration (19,), pinocchio convention; a buffer the next step overwrites."""
        if self._q_stamp != self._step_count:
            for target, source in self._q_pairs:
                target[...] = source
            self._q[6] = self._robot_qpos[3]  # quaternion w: MuJoCo first, pinocchio last
            self._q_stamp = self._step_count
        return self._q

    @property
    def v(self) -> np.ndarray:
        """Velocity (18,), pinocchio convention; a buffer the next step overwrites."""
        if self._v_stamp != self._step_count:
            np.dot(self._base_rot_t, self._qvel_lin, out=self._v_lin)  # world -> base frame
            self._v_rest[...] = self._qvel_rest
            self._v_stamp = self._step_count
        return self._v

    def state(self) -> InitialState:
        """Copies of (q, v), safe to keep."""
        return InitialState(self.q.copy(), self.v.copy())

    @property
    def foot_contacts(self) -> np.ndarray:
        """Per-foot contact flags (4,) bool, LEG_NAMES order, from MuJoCo's contacts of the
        foot spheres with the environment; a buffer the next step overwrites."""
        return np.greater(self._foot_found, 0.0, out=self._contacts)

    @property
    def foot_pos_world(self) -> np.ndarray:
        """Foot-frame positions (4, 3), world, m; a view into MuJoCo's data (read-only use)."""
        return self._foot_pos

    @property
    def mujoco_qpos(self) -> np.ndarray:
        """The robot's ``qpos`` (19,) in MuJoCo's convention (wxyz, see sim.state); a view."""
        return self._robot_qpos

    @property
    def mujoco_qvel(self) -> np.ndarray:
        """The robot's ``qvel`` (18,) in MuJoCo's convention (world linear vel.); a view."""
        return self._robot_qvel

    @property
    def base_height_m(self) -> float:
        """Height of the base (trunk) origin above z = 0, m."""
        return float(self._robot_qpos[2])

    @property
    def fell(self) -> bool:
        """Whether the trunk, a hip or a thigh touches the environment now."""
        return self._fall_found.tobytes() != self._no_fall

    @property
    def has_fallen(self) -> bool:
        """Whether :attr:`fell` has been true at any step since the last reset."""
        return self._has_fallen

    @property
    def fall_time_s(self) -> float | None:
        """Sim time of the first fall since reset, s, or ``None``."""
        return self._fall_time_s

    @property
    def mujoco_warnings(self) -> int:
        """Number of MuJoCo warnings (all kinds) since the last reset."""
        return int(self._warning_counts.sum())

    @property
    def time_s(self) -> float:
        """Simulation time since reset, s."""
        return float(self._data.time)

    @property
    def step_count(self) -> int:
        """Physics steps since reset."""
        return self._step_count

    @property
    def dt_s(self) -> float:
        """Physics time step, s."""
        return float(self._model.opt.timestep)

    @property
    def tau_nm(self) -> np.ndarray:
        """Motor torques (12,) applied in the last step, N·m (zeros when passive); a view."""
        return self._ctrl

    @property
    def torque_limit_nm(self) -> np.ndarray:
        """Symmetric torque limits (12,), N·m (read-only)."""
        return self._torque_limit

    @property
    def passive_damping_nms_per_rad(self) -> float:
        """Extra joint damping used by :meth:`step_passive`, N·m·s/rad."""
        return self._passive_damping

    @passive_damping_nms_per_rad.setter
    def passive_damping_nms_per_rad(self, value: float) -> None:
        value = float(value)
        if not 0.0 <= value <= MAX_PASSIVE_DAMPING_NMS:
            raise OutOfRangeError(
                "passive_damping_nms_per_rad", value, f"[0, {MAX_PASSIVE_DAMPING_NMS}] N·m·s/rad"
            )
        self._passive_damping = value
        if getattr(self, "_passive_active", False):
            self._joint_damping[:] = self._base_damping + value

    @property
    def physics(self) -> QuadrupedPhysics:
        """The dm_control Physics (its ``step`` is this simulator's)."""
        return self._physics

    @property
    def model(self) -> mujoco.MjModel:
        """The raw MuJoCo model."""
        return self._model

    @property
    def data(self) -> mujoco.MjData:
        """The raw MuJoCo data."""
        return self._data

    @property
    def arena(self) -> Arena:
        return self._arena

    @property
    def params(self) -> SimParams:
        return self._params

    @property
    def disturbances(self) -> tuple[Disturbance, ...]:
        return self._disturbances

    @property
    def random_state(self) -> np.random.RandomState:
        """The random state the arena draws episode layouts from."""
        return self._random

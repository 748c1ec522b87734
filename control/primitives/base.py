"""The A1's motion primitives over x = (q, v) (37,): shared sets and state builders.

Everything here is written against ``ops`` (see :mod:`mp_ompl.ops`) so that the
planner's NumPy path and the refinement NLP's CasADi path share it. Contact flags are
not part of x, so contact enters the sets as smooth margins on the feet's heights above
the ground plane (``ground_z_m``), computed with the analytic kinematics; at run time
the controllers use the simulator's real contact flags instead.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import ClassVar

import numpy as np

from control.controllers.base import Controller
from control.kinematics import (
    feet_world,
    leg_inverse,
    mat_t_vec,
    rpy_rates_to_body_omega,
    rpy_to_matrix,
    rpy_to_quat,
)
from control.model import Robot
from control.roa_features import LEG_FOLD_NAME, REST_FLOOR_FEATURES, QuadrupedRoaFeatures
from mp_ompl.convergence import ExponentialConvergence
from mp_ompl.errors import OutOfRangeError, UnavailableError, UnknownNameError
from mp_ompl.identify.result import IdentifiedRoa
from mp_ompl.ops import Ops, Scalar, Vector
from mp_ompl.primitive import MotionPrimitive
from mp_ompl.sets import Box, FunctionSet, Intersection, StateSet

#: A foot counts as in contact when its sphere is within this of the ground (m).
CONTACT_TOL_M = 0.01
#: Sharpness of the smooth min/max over feet (1/m): error of the soft min <= log(4)/k.
SOFT_K_PER_M = 400.0


def rms(e: np.ndarray) -> float:
    """Root mean square of e (any shape)."""
    return float(np.sqrt(np.mean(np.square(e))))


def soft_min(values: Sequence[Scalar], ops: Ops, k: float = SOFT_K_PER_M) -> Scalar:
    """Smooth lower bound of min(values): -log Σ exp(-k v) / k (within log(n)/k below)."""
    m = values[0]
    for v in values[1:]:
        m = ops.fmin(m, v)  # shift for numerical safety; the result stays smooth
    s = 0.0
    for v in values:
        s = s + ops.exp(-k * (v - m))
    return m - ops.log(s) / k


def soft_max(values: Sequence[Scalar], ops: Ops, k: float = SOFT_K_PER_M) -> Scalar:
    """Smooth upper bound of max(values)."""
    return -soft_min([-v for v in values], ops, k)


def foot_clearances(robot: Robot, x: Vector, ground_z_m: float, ops: Ops) -> list[Scalar]:
    """Height (m) of each foot sphere's bottom above the ground plane, leg order."""
    geom = robot.geometry
    return [f[2] - geom.foot_radius_m - ground_z_m for f in feet_world(x, geom, ops)]


#: How far past a joint's URDF range C still holds it (rad). The simulator's joint stops
#: are soft: a robot resting against one sits a few mrad beyond it, which is a robot at its
#: stop, not one in danger.
JOINT_STOP_TOL_RAD = 0.02


def limits_set(robot: Robot) -> Box:
    """C_{q,q̇}: joint positions within the URDF's range (give or take
    :data:`JOINT_STOP_TOL_RAD`), joint speeds within its limits."""
    low = np.concatenate([robot.q_min - JOINT_STOP_TOL_RAD, -robot.dq_max])
    high = np.concatenate([robot.q_max + JOINT_STOP_TOL_RAD, robot.dq_max])
    dims = list(range(7, robot.nq)) + list(range(robot.nq + 6, robot.nx))
    return Box(low, high, dims)


def contact_set(
    robot: Robot, feet: str, ground_z_m: float, tol_m: float = CONTACT_TOL_M
) -> FunctionSet:
    """Feet in contact, as smooth margins tol - clearance (m).

    ``feet``: ``"all"`` (4 margins, Stand), ``"any"`` (1 margin, at least one foot: Lie),
    ``"pair"`` (1 margin, both feet of one diagonal pair: Walk's stance pair, whichever
    it is; the schedule's time is not part of x).
    """

    def margins(x: Vector, xi: Vector, ops: Ops) -> Vector:
        m = [tol_m - c for c in foot_clearances(robot, x, ground_z_m, ops)]
        if feet == "all":
            return ops.vector(m)
        if feet == "any":
            return ops.vector([soft_max(m, ops)])
        pair_a = soft_min([m[0], m[3]], ops)
        pair_b = soft_min([m[1], m[2]], ops)
        return ops.vector([soft_max([pair_a, pair_b], ops)])

    n = {"all": 4, "any": 1, "pair": 1}[feet]
    return FunctionSet(margins, n, args_independent=True)


def full_state(
    pos: Sequence[Scalar],
    vel_world: Sequence[Scalar],
    rpy: Sequence[Scalar],
    rpy_rate: Sequence[Scalar],
    joints: Sequence[Scalar],
    joint_vel: Sequence[Scalar],
    ops: Ops,
    quat_sign: Scalar = 1.0,
) -> Vector:
    """x (37,) from a trunk pose and rates (world, roll-pitch-yaw) and the joints.

    ``quat_sign`` (±1) picks the quaternion's sign (q and -q are the same attitude): pass
    :func:`quat_sign_of` x0 so that x* starts on x0's side and e = x - x* measures attitude.
    """
    R = rpy_to_matrix(rpy[0], rpy[1], rpy[2], ops)
    quat = [quat_sign * c for c in rpy_to_quat(rpy[0], rpy[1], rpy[2], ops)]
    v_lin = mat_t_vec(R, vel_world)
    omega = rpy_rates_to_body_omega(rpy, rpy_rate, ops)
    return ops.vector([*pos, *quat, *joints, *v_lin, *omega, *joint_vel])


def quat_sign_of(x0: Vector, rpy0: Sequence[Scalar], ops: Ops) -> Scalar:
    """-1 when x0's quaternion is the negative of rpy_to_quat(rpy0) (x0's own roll-pitch-yaw),
    else 1: the simulator integrates the quaternion continuously and may hold either sign."""
    qr = rpy_to_quat(rpy0[0], rpy0[1], rpy0[2], ops)
    dot = qr[0] * x0[3] + qr[1] * x0[4] + qr[2] * x0[5] + qr[3] * x0[6]
    return ops.if_else(dot < 0.0, -1.0, 1.0)


def joints_for_feet(
    robot: Robot,
    pos: Sequence[Scalar],
    rpy: Sequence[Scalar],
    feet: Sequence[Sequence[Scalar]],
    ops: Ops,
) -> list[Scalar]:
    """Joint angles (12,) placing the feet (4 × 3, world) from the trunk pose."""
    geom = robot.geometry
    R = rpy_to_matrix(rpy[0], rpy[1], rpy[2], ops)
    out: list[Scalar] = []
    for i in range(4):
        rel = (feet[i][0] - pos[0], feet[i][1] - pos[1], feet[i][2] - pos[2])
        out.extend(leg_inverse(i, mat_t_vec(R, rel), geom, ops))
    return out


#: Where the identified safe RoAs live: ``<robot>/<primitive>.json``.
ROA_DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "roa"


def roa_data_dir(robot: Robot) -> Path:
    """The folder of ``robot``'s identified safe RoAs: its params' ``roa_data_dir``, or
    :data:`ROA_DATA_DIR` / its description's name."""
    folder = robot.params.roa_data_dir
    return Path(folder) if folder is not None else ROA_DATA_DIR / robot.description.name


def roa_data_path(robot: Robot, primitive: str) -> Path:
    """The data file of ``primitive``'s identified safe RoA and convergence for ``robot``."""
    return roa_data_dir(robot) / f"{primitive}.json"


def rest_floor(result: IdentifiedRoa) -> IdentifiedRoa:
    """``result`` with S's lower faces on the tilt and the speeds moved down to 0.

    The samplers never start a robot exactly upright and at rest (the slowest sampled
    starts move at ~0.01 m/s), so even a box whose lower faces on these features sit at
    the lowest sampled value (a grown box at scale 1, or ``FitConfig.floor_features``)
    stays a hair above 0 — and a planned transfer's predicted state, which ends at rest,
    would lie outside every S. We assume what the data shows near those faces (the
    slowest sampled starts succeed): a start slower or more upright than all sampled ones
    is no harder for the closed loop. This extension is an assumption, not part of the
    certificate.
    """
    return replace(result, region=result.region.floored(dict.fromkeys(REST_FLOOR_FEATURES, 0.0)))


class QuadrupedPrimitive(MotionPrimitive):
    """A motion primitive of a quadruped over x = (q, v) (nx,), with its 1 kHz controller.

    Its safe RoA S and convergence (M, α, ε) are data: identified in the simulator
    (``mp-ompl roa estimate``) and read from :func:`roa_data_path`, with S = C ∩ the
    identified region of :class:`control.roa_features.QuadrupedRoaFeatures`.

    Args:
        robot: the robot (its model, limits, parameters); the sets are built for it.
        ground_z_m: height of the (flat) ground the sets and setpoints assume (m).
        identified: True reads the shipped data file; an
            :class:`mp_ompl.identify.IdentifiedRoa` uses that one; False gives an
            *unidentified* primitive, S = C and placeholder convergence, which only
            identification itself should use (its labels depend on C, x* and W alone).
        Everything else: see :class:`mp_ompl.primitive.MotionPrimitive`.

    Raises:
        UnavailableError: ``identified=True`` and no data file for this robot and primitive.
        UnknownNameError: the data was fitted over another feature map.
    """

    #: The controller class that runs this primitive.
    controller_class: ClassVar[type[Controller]]

    def __init__(
        self,
        name: str,
        *,
        robot: Robot,
        ground_z_m: float = 0.0,
        safe_set: StateSet,
        identified: bool | IdentifiedRoa = True,
        deviation_weights: Sequence[float] | None = None,
        t0_range_s: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        self.ground_z_m = float(ground_z_m)
        self.robot = robot
        if identified is True:
            identified = IdentifiedRoa.load(self._data_file(robot, name))
        self.identification: IdentifiedRoa | None = identified or None
        fitted_dead = self.identification is not None and self.identification.dead_time
        if fitted_dead and not self.has_dead_time:  # Δt_min would end before the envelope
            raise OutOfRangeError(
                f"{name} data file dead_time", True, "False (the primitive has none)"
            )
        if self.identification is None:
            safe_roa, convergence = safe_set, ExponentialConvergence()
        else:
            features = self._feature_map(name, None)
            region = rest_floor(self.identification).state_set(features)
            safe_roa, convergence = Intersection(safe_set, region), identified.convergence()
        super().__init__(
            name,
            robot.nx,
            self.controller_class.argument_box(robot),
            safe_set=safe_set,
            safe_roa=safe_roa,
            convergence=convergence,
            t0_range_s=t0_range_s,
            deviation_weights=deviation_weights,
            exit_tube=None if self.identification is None else self.identification.exit_tube,
        )

    def roa_features(self, leg_fold: bool | None = None) -> QuadrupedRoaFeatures:
        """The feature map S is fitted over (Walk's speed is measured about its command):
        with the leg fold (:mod:`control.roa_features`) if ``leg_fold``; None: as the
        loaded data file has it (without, for an unidentified primitive)."""
        return self._feature_map(self.name, leg_fold)

    def _feature_map(self, name: str, leg_fold: bool | None) -> QuadrupedRoaFeatures:
        # ``name`` is passed: __init__ builds S's map before the base class sets self.name.
        if leg_fold is None:
            names = () if self.identification is None else self.identification.feature_names
            leg_fold = LEG_FOLD_NAME in names
        return QuadrupedRoaFeatures(self.robot, name, self.ground_z_m, name == "walk", leg_fold)

    @staticmethod
    def _data_file(robot: Robot, name: str) -> Path:
        path = roa_data_path(robot, name)
        if not path.is_file():
            raise UnavailableError(
                f"{name} safe RoA data", f"{path} missing: run `mp-ompl roa estimate {name}`"
            )
        return path

    #: Constructor options of the controller a caller may set (``"solver"``: the ID-QP's).
    controller_options: ClassVar[tuple[str, ...]] = ()

    def make_controller(self, **options: object) -> Controller:
        """A fresh controller on this primitive's robot: its control law k(x, ξ, t).

        Raises:
            UnknownNameError: an option not in :attr:`controller_options`.
        """
        for key in options:
            if key not in self.controller_options:
                kind = f"{self.name} controller option"
                raise UnknownNameError(kind, key, self.controller_options)
        return self.controller_class(robot=self.robot, **options)

"""The practitioners' baseline: a fixed recovery state machine on the same controllers.

In the style of unitree_guide's FSM and MIT Cheetah-Software's ControlFSM: Passive (joint
damping), FixedStand (stand up), Trot (Walk) and a recovery sequence (fold the legs with
Lie, then stand up with Stand, then resume the command), entered on tilt and contact
thresholds. The thresholds and where they come from:

==========================  =========  ==================================================
threshold                   value      source
==========================  =========  ==================================================
``RECOVER_ROLL_PITCH_RAD``  0.5 rad    Cheetah-Software ``SafetyChecker::checkSafeOrientation``:
                            (28.6°)    |roll| or |pitch| ≥ 0.5 rad fails the check
``RECOVER_TILT_RAD``        40°        Cheetah-Software ``FSM_State_Locomotion::locomotionSafe``
                                       (``max_roll = max_pitch = 40``): leave locomotion for
                                       RecoveryStand
``PASSIVE_TILT_RAD``        60°        unitree_guide ``FSM::checkSafty``: ``R(2,2) < 0.5``
                                       (tilt > 60°) sends the robot to Passive
``UPSIDE_DOWN_TILT_RAD``    90°        Cheetah-Software ``FSM_State_RecoveryStand::_UpsideDown``
                                       (``R(2,2) < 0``): RecoveryStand rolls over first
                                       (``kRollOver``), then folds and stands up
==========================  =========  ==================================================

Contact: with no foot on the ground for ``AIRBORNE_S`` the machine goes Passive (damping,
the classic response to being lifted or tossed) and starts the recovery once at least
``SETTLED_FEET`` feet are down and the body is slow. A robot at rest past
``UPSIDE_DOWN_TILT_RAD`` (its feet in the air) rolls over first, as Cheetah's
RecoveryStand does, with the same Roll controller the executive falls back on
(:class:`control.controllers.roll.RollController`), until its profile has ended.
Recovery timing follows the controllers: Lie runs until its spline has ended
(``LieController.duration_s``) plus ``FOLD_HOLD_S``, Stand for ``STAND_UP_S`` (MIT's
RecoveryStand takes about 3.2–3.8 s in all).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from enum import Enum
from typing import NamedTuple

import numpy as np

from control.controllers.roll import RollController
from control.kinematics import quat_to_rpy
from control.model import Robot, default_robot
from control.primitives import PRIMITIVES

RECOVER_ROLL_PITCH_RAD = 0.5
RECOVER_TILT_RAD = math.radians(40.0)
PASSIVE_TILT_RAD = math.radians(60.0)
UPSIDE_DOWN_TILT_RAD = math.radians(90.0)
#: No foot in contact for this long (s) means airborne.
AIRBORNE_S = 0.05
#: Feet on the ground, body speed (m/s) and angular speed (rad/s) under which a passive
#: robot counts as settled, held for SETTLE_S (s).
SETTLED_FEET = 2
SETTLED_SPEED_MPS = 0.3
SETTLED_OMEGA_RADPS = 1.0
SETTLE_S = 0.3
#: Recovery: hold the folded pose this long after Lie's spline (s); stand up for (s).
FOLD_HOLD_S = 0.3
STAND_UP_S = 1.5
#: Passive joint damping (N·m·s/rad).
PASSIVE_DAMPING_NMS = 2.0
#: The A1's stand height of the recovery's stand-up (m): the default of ``stand_up_xi``.
STAND_UP_HEIGHT_M = 0.25


class Mode(Enum):
    """The machine's states."""

    PASSIVE = "passive"
    ROLL_OVER = "roll-over"  # recovery, part 0 for a robot on its back: Roll
    FOLD = "fold"  # recovery, part 1: Lie
    STAND_UP = "stand-up"  # recovery, part 2: Stand (unitree_guide's FixedStand)
    COMMAND = "command"  # the commanded primitive: Trot (Walk) or Stand


class Transition(NamedTuple):
    """One switch of the machine: when (s), from, to, why."""

    t_s: float
    source: Mode
    target: Mode
    reason: str


def tilt_rad(q: np.ndarray) -> float:
    """Angle between the trunk's z axis and the world's (rad), from q's quaternion."""
    x, y = q[3], q[4]
    return math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (x * x + y * y))))


def roll_pitch_rad(q: np.ndarray) -> tuple[float, float]:
    """Roll and pitch (rad) of q's quaternion (x, y, z, w)."""
    roll, pitch, _ = quat_to_rpy(q[3], q[4], q[5], q[6])
    return float(roll), float(pitch)


class RecoveryStateMachine:
    """The baseline policy: ``reset(q, v, t_s)`` once, then ``compute(q, v, contacts, t_s)``
    per 1 kHz tick returns joint torques (12,) (N·m).

    Args:
        command: the commanded primitive, ``"walk"`` or ``"stand"``.
        command_xi: its arguments ξ.
        robot: the robot (the A1 by default).
        stand_up_xi: Stand's ξ of the stand-up (the robot's nominal Stand command; None:
            the A1's, h = :data:`STAND_UP_HEIGHT_M`, level).

    Attributes:
        mode: the current :class:`Mode`; ``active`` the primitive running (or "passive").
        transitions: every switch so far.
    """

    def __init__(
        self,
        command: str,
        command_xi: Sequence[float],
        robot: Robot | None = None,
        stand_up_xi: Sequence[float] | None = None,
    ) -> None:
        self.robot = robot or default_robot()
        if stand_up_xi is None:
            stand_up_xi = (STAND_UP_HEIGHT_M, 0.0, 0.0, 0.0)
        self.stand_up_xi = tuple(float(a) for a in stand_up_xi)
        self.command = command
        self.command_xi = np.asarray(command_xi, dtype=float)
        self._controllers = {
            name: PRIMITIVES[name](robot=self.robot, identified=False).make_controller()
            for name in ("lie", "stand", command)
        }
        self._controllers["roll"] = RollController(robot=self.robot)
        self.mode = Mode.PASSIVE
        self.transitions: list[Transition] = []
        self._entered_s = 0.0
        self._airborne_since: float | None = None
        self._settled_since: float | None = None
        self._x = np.zeros(self.robot.nx)
        self._tau = np.zeros(self.robot.nj)

    @property
    def active(self) -> str:
        """The primitive whose controller runs now (``"passive"`` for damping)."""
        return {
            Mode.PASSIVE: "passive",
            Mode.ROLL_OVER: "roll",
            Mode.FOLD: "lie",
            Mode.STAND_UP: "stand",
            Mode.COMMAND: self.command,
        }[self.mode]

    def reset(self, q: np.ndarray, v: np.ndarray, t_s: float) -> None:
        """Start from the measured state: the command if the robot stands upright on its
        feet, else the recovery (or Passive when airborne or past the passive tilt)."""
        self.transitions.clear()
        self.mode = Mode.PASSIVE
        self._airborne_since = self._settled_since = None
        upright = tilt_rad(q) < RECOVER_ROLL_PITCH_RAD and q[2] > 0.2
        self._switch(Mode.COMMAND if upright else Mode.PASSIVE, q, v, t_s, "start")

    def _switch(self, mode: Mode, q: np.ndarray, v: np.ndarray, t_s: float, why: str) -> None:
        if mode is not self.mode or not self.transitions:
            self.transitions.append(Transition(t_s, self.mode, mode, why))
        self.mode = mode
        self._entered_s = t_s
        self._x[: q.size] = q
        self._x[q.size :] = v
        if mode is Mode.ROLL_OVER:
            self._controllers["roll"].reset(self._x, (), t_s)
        elif mode is Mode.FOLD:
            self._controllers["lie"].reset(self._x, (), t_s)
        elif mode is Mode.STAND_UP:
            self._controllers["stand"].reset(self._x, self.stand_up_xi, t_s)
        elif mode is Mode.COMMAND:
            self._controllers[self.command].reset(self._x, self.command_xi, t_s)

    def _next(self, q: np.ndarray, v: np.ndarray, contacts: np.ndarray, t_s: float) -> None:
        tilt = tilt_rad(q)
        roll, pitch = roll_pitch_rad(q)
        n_feet = int(np.count_nonzero(contacts))
        if n_feet == 0:
            self._airborne_since = t_s if self._airborne_since is None else self._airborne_since
        else:
            self._airborne_since = None
        airborne = self._airborne_since is not None and t_s - self._airborne_since >= AIRBORNE_S
        if self.mode is Mode.ROLL_OVER:
            # Upside down the feet are in the air and the tilt is past Passive's: neither
            # check applies until the roll is done.
            if t_s >= self._controllers["roll"].done_s:
                self._switch(Mode.FOLD, q, v, t_s, "rolled over (Cheetah kRollOver)")
            return
        if self.mode is not Mode.PASSIVE:
            if tilt >= PASSIVE_TILT_RAD:
                self._switch(Mode.PASSIVE, q, v, t_s, "tilt >= 60 deg (unitree_guide)")
                return
            if airborne:
                self._switch(Mode.PASSIVE, q, v, t_s, "no foot in contact")
                return
        in_time = t_s - self._entered_s
        if self.mode in (Mode.COMMAND, Mode.STAND_UP):
            if abs(roll) >= RECOVER_ROLL_PITCH_RAD or abs(pitch) >= RECOVER_ROLL_PITCH_RAD:
                self._switch(Mode.FOLD, q, v, t_s, "|roll| or |pitch| >= 0.5 rad (Cheetah)")
            elif tilt >= RECOVER_TILT_RAD:
                self._switch(Mode.FOLD, q, v, t_s, "tilt >= 40 deg (Cheetah locomotion)")
            elif self.mode is Mode.STAND_UP and in_time >= STAND_UP_S:
                self._switch(Mode.COMMAND, q, v, t_s, "stood up")
        elif self.mode is Mode.FOLD:
            if in_time >= self._controllers["lie"].duration_s + FOLD_HOLD_S:
                self._switch(Mode.STAND_UP, q, v, t_s, "folded")
        else:  # PASSIVE: wait until settled on the ground, right side up
            speed = float(np.linalg.norm(v[0:3]))
            omega = float(np.linalg.norm(v[3:6]))
            slow = speed < SETTLED_SPEED_MPS and omega < SETTLED_OMEGA_RADPS
            upside_down = tilt >= UPSIDE_DOWN_TILT_RAD
            settled = slow and (upside_down or (n_feet >= SETTLED_FEET and tilt < PASSIVE_TILT_RAD))
            if not settled:
                self._settled_since = None
            elif self._settled_since is None:
                self._settled_since = t_s
            elif t_s - self._settled_since >= SETTLE_S:
                self._settled_since = None
                if upside_down:
                    self._switch(Mode.ROLL_OVER, q, v, t_s, "settled upside down (Cheetah)")
                else:
                    self._switch(Mode.FOLD, q, v, t_s, "settled")

    def compute(self, q: np.ndarray, v: np.ndarray, contacts: np.ndarray, t_s: float):
        """Joint torques (12,) (N·m) for this tick; may switch mode first."""
        self._next(q, v, contacts, t_s)
        if self.mode is Mode.PASSIVE:
            np.multiply(v[6:], -PASSIVE_DAMPING_NMS, out=self._tau)
            np.clip(self._tau, -self.robot.tau_max, self.robot.tau_max, out=self._tau)
            return self._tau.copy()
        return self._controllers[self.active].compute(q, v, contacts, t_s)

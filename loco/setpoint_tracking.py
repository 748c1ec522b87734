"""How far a closed-loop run is from its primitive's setpoint x*(x0, ξ, t), tick by tick.

The weighted error e(t) = ||W (x(t) - x*(x0, ξ, t))|| is the quantity Proposition 1 bounds;
the physical components (height, velocity, yaw, tilt, joints) say which part of the
state a large e(t) comes from, in their own units.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from control.kinematics import rpy_rows, world_velocity_rows
from mp_ompl.errors import MalformedArrayError
from mp_ompl.primitive import MotionPrimitive

#: A setpoint x*(x0, ξ, t) (NumPy), e.g. a primitive's bound ``setpoint`` or a wrong one.
Setpoint = Callable[[np.ndarray, np.ndarray, float], np.ndarray]


class TrackingTrace(NamedTuple):
    """Errors of a run against a setpoint at the sampled ticks (n,) each.

    Attributes:
        t_s: primitive time of each sample (s, 0 at the run's first tick).
        weighted: ||W (x - x*)|| (the primitive's deviation weights W).
        height_m: z - z* of the base origin (m).
        velocity_heading_mps: (n, 3) base linear velocity error in the setpoint's heading
            frame (world velocity rotated by -yaw*: forward, left, up; m/s).
        yaw_rad: yaw - yaw*, wrapped to (-π, π] (rad).
        tilt_rad: ||(roll - roll*, pitch - pitch*)|| (rad).
        yaw_rate_radps: yaw rate error, world z component of ω - ω* (rad/s).
        joints_rad: largest |q_j - q_j*| over the 12 joints (rad).
    """

    t_s: np.ndarray
    weighted: np.ndarray
    height_m: np.ndarray
    velocity_heading_mps: np.ndarray
    yaw_rad: np.ndarray
    tilt_rad: np.ndarray
    yaw_rate_radps: np.ndarray
    joints_rad: np.ndarray

    def after(self, t_s: float) -> TrackingTrace:
        """The samples at primitive time >= t_s."""
        keep = self.t_s >= t_s - 1e-9
        return TrackingTrace(*(a[keep] for a in self))


def _world_omega_z(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """World z component of the base angular velocity (n,) from base-frame ω (rad/s)."""
    x, y, z, w = q[:, 3], q[:, 4], q[:, 5], q[:, 6]
    # third row of the rotation matrix R (base → world)
    r20 = 2.0 * (x * z - w * y)
    r21 = 2.0 * (y * z + w * x)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    return r20 * v[:, 3] + r21 * v[:, 4] + r22 * v[:, 5]


def tracking_trace(
    primitive: MotionPrimitive,
    xi: np.ndarray,
    t_s: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    *,
    setpoint: Setpoint | None = None,
    stride: int = 10,
) -> TrackingTrace:
    """Errors of the logged run (t_s (n,), q (n, 19), v (n, 18)) against x*(x0, ξ, t), with
    x0 the first tick's state and t the time since it, every ``stride``-th tick.

    ``setpoint`` replaces the primitive's (a deliberately wrong one, for a negative
    control); W stays the primitive's.

    Raises:
        MalformedArrayError: the log's shapes disagree or it is empty.
    """
    n = len(t_s)
    if n == 0 or q.shape[0] != n or v.shape[0] != n:
        raise MalformedArrayError("log shapes (t_s, q, v)", (n, q.shape, v.shape), "equal n >= 1")
    if not (isinstance(stride, int) and stride >= 1):
        raise MalformedArrayError("stride", stride, "an int >= 1")
    sp = setpoint or primitive.setpoint
    nq = q.shape[1]
    x = np.concatenate([q, v], axis=1)[::stride]
    ts = (t_s - t_s[0])[::stride]
    x0 = np.concatenate([q[0], v[0]])
    xs = np.stack([np.asarray(sp(x0, xi, float(t)), dtype=float) for t in ts])
    W = np.asarray(primitive.deviation_weights)
    weighted = np.linalg.norm(W * (x - xs), axis=1)
    qm, vm = x[:, :nq], x[:, nq:]
    qs, vs = xs[:, :nq], xs[:, nq:]
    rpy_m, rpy_s = rpy_rows(qm), rpy_rows(qs)
    vw_err = world_velocity_rows(qm, vm) - world_velocity_rows(qs, vs)
    cy, sy = np.cos(rpy_s[:, 2]), np.sin(rpy_s[:, 2])
    ex, ey = vw_err[:, 0], vw_err[:, 1]
    v_head = np.stack([cy * ex + sy * ey, -sy * ex + cy * ey, vw_err[:, 2]], axis=1)
    dyaw = np.angle(np.exp(1j * (rpy_m[:, 2] - rpy_s[:, 2])))
    return TrackingTrace(
        t_s=ts,
        weighted=weighted,
        height_m=qm[:, 2] - qs[:, 2],
        velocity_heading_mps=v_head,
        yaw_rad=dyaw,
        tilt_rad=np.linalg.norm(rpy_m[:, :2] - rpy_s[:, :2], axis=1),
        yaw_rate_radps=_world_omega_z(qm, vm) - _world_omega_z(qs, vs),
        joints_rad=np.abs(qm[:, 7:] - qs[:, 7:]).max(axis=1),
    )

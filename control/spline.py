"""Cubic (Hermite) motion profiles, written against ``ops`` like the kinematics."""

from __future__ import annotations

from typing import NamedTuple

from mp_ompl.ops import NUMPY, Ops, Scalar


class SplineSample(NamedTuple):
    """Position, velocity and acceleration of a profile at one time (units of the profile)."""

    pos: Scalar
    vel: Scalar
    acc: Scalar


def cubic_hermite(
    p0: Scalar,
    v0: Scalar,
    p1: Scalar,
    v1: Scalar,
    duration_s: Scalar,
    t_s: Scalar,
    ops: Ops = NUMPY,
) -> SplineSample:
    """The cubic from (p0, v0) at t=0 to (p1, v1) at t=duration_s, held at p1 + v1 (t - T)
    afterwards and at p0 before 0.

    ``v0``/``v1`` are in units per second. Acceleration is zero outside [0, T]. C¹ in t.
    """
    T = duration_s
    tau = ops.fmin(ops.fmax(t_s / T, 0.0), 1.0)
    tau2 = tau * tau
    tau3 = tau2 * tau
    h00 = 2.0 * tau3 - 3.0 * tau2 + 1.0
    h10 = tau3 - 2.0 * tau2 + tau
    h01 = -2.0 * tau3 + 3.0 * tau2
    h11 = tau3 - tau2
    pos = h00 * p0 + h10 * T * v0 + h01 * p1 + h11 * T * v1
    d00 = 6.0 * tau2 - 6.0 * tau
    d10 = 3.0 * tau2 - 4.0 * tau + 1.0
    d01 = -d00
    d11 = 3.0 * tau2 - 2.0 * tau
    vel = (d00 * p0 + d01 * p1) / T + d10 * v0 + d11 * v1
    inside = ops.if_else(t_s < T, 1.0, 0.0) * ops.if_else(t_s > 0.0, 1.0, 0.0)
    dd00 = 12.0 * tau - 6.0
    dd10 = 6.0 * tau - 4.0
    dd11 = 6.0 * tau - 2.0
    acc = inside * ((dd00 * (p0 - p1)) / (T * T) + (dd10 * v0 + dd11 * v1) / T)
    extra = ops.fmax(t_s - T, 0.0)
    pos = pos + v1 * extra
    vel = ops.if_else(t_s > 0.0, vel, v0 + 0.0 * vel)
    return SplineSample(pos, vel, acc)


def cubic_basis(duration_s: float, t_s: float) -> tuple[float, float, float]:
    """(s, ṡ, s̈) of the rest-to-rest cubic s = 3τ² - 2τ³, τ = t/T clamped to [0, 1]."""
    if t_s <= 0.0:
        return 0.0, 0.0, 0.0
    if t_s >= duration_s:
        return 1.0, 0.0, 0.0
    tau = t_s / duration_s
    return (
        tau * tau * (3.0 - 2.0 * tau),
        6.0 * tau * (1.0 - tau) / duration_s,
        (6.0 - 12.0 * tau) / (duration_s * duration_s),
    )

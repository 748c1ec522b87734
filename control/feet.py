"""The feet's positions, Jacobians and drift accelerations as CasADi SX expressions.

The controllers' compiled functions (the ID-QP, Lie's and Land's laws) compute these from
(q, v) themselves, with the analytic leg kinematics of :mod:`control.kinematics`, instead
of receiving pinocchio's frame Jacobians: a pinocchio frame query costs ~2 µs of Python
per call here and a tick needs twelve, while the SX version costs ~3 µs for all four
feet. tests/control/test_feet.py checks every output against pinocchio.

Velocities follow pinocchio's free-flyer convention: v = (v_lin, ω) of the base in the
base frame, then the joint rates. For a foot at r = R r_b(q_leg) from the base origin:

* velocity (world)   ṗ = R (v_lin + ω × r_b + J_l q̇_l), J_l = ∂r_b/∂q_l (base frame);
* drift (v̇ = 0)      p̈ = R (ω × v_lin + ω × (ω × r_b) + 2 ω × (J_l q̇_l) + (∂(J_l q̇_l)/∂q_l) q̇_l)

(the free-flyer's v̇ = 0 leaves the base origin the classical acceleration R (ω × v_lin)).
"""

from __future__ import annotations

from typing import NamedTuple

import casadi as ca

from control.kinematics import LegGeometry, leg_forward
from mp_ompl.ops import CASADI


class FootTerms(NamedTuple):
    """SX expressions of the four feet (world frame, LEG_NAMES order).

    Attributes:
        pos: (12,) foot sphere centres (m).
        J: (12, 18) linear Jacobians w.r.t. v (structurally sparse: base and own leg).
        vel: (12,) velocities J v (m/s).
        drift: (12,) accelerations at v̇ = 0, J̇ v (m/s²).
        R: (3, 3) base orientation.
    """

    pos: ca.SX
    J: ca.SX
    vel: ca.SX
    drift: ca.SX
    R: ca.SX


def _skew(a: ca.SX) -> ca.SX:
    return ca.vertcat(
        ca.horzcat(0, -a[2], a[1]), ca.horzcat(a[2], 0, -a[0]), ca.horzcat(-a[1], a[0], 0)
    )


def quat_matrix_sx(quat: ca.SX) -> ca.SX:
    """Rotation (3, 3) of the unit quaternion (x, y, z, w)."""
    x, y, z, w = quat[0], quat[1], quat[2], quat[3]
    return ca.vertcat(
        ca.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        ca.horzcat(2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        ca.horzcat(2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def foot_terms(q: ca.SX, v: ca.SX, geom: LegGeometry) -> FootTerms:
    """The feet's terms for configuration q (19,) and velocity v (18,) (SX symbols)."""
    R = quat_matrix_sx(q[3:7])
    v_lin, w = v[0:3], v[3:6]
    pos, vel, drift, J_rows = [], [], [], []
    for i in range(4):
        q_l = q[7 + 3 * i : 10 + 3 * i]
        dq_l = v[6 + 3 * i : 9 + 3 * i]
        r_b = ca.vertcat(*leg_forward(i, [q_l[0], q_l[1], q_l[2]], geom, CASADI))
        J_l = ca.jacobian(r_b, q_l)  # (3, 3), base frame
        rdot_b = ca.mtimes(J_l, dq_l)
        jdot_qd = ca.mtimes(ca.jacobian(rdot_b, q_l), dq_l)
        pos.append(q[0:3] + ca.mtimes(R, r_b))
        vel.append(ca.mtimes(R, v_lin + ca.cross(w, r_b) + rdot_b))
        acc_b = (
            ca.cross(w, v_lin) + ca.cross(w, ca.cross(w, r_b)) + 2 * ca.cross(w, rdot_b) + jdot_qd
        )
        drift.append(ca.mtimes(R, acc_b))
        # J rows: [R | -R [r_b]× | R J_l on the leg's columns]
        row = ca.SX(3, 18)
        row[:, 0:3] = R
        row[:, 3:6] = -ca.mtimes(R, _skew(r_b))
        row[:, 6 + 3 * i : 9 + 3 * i] = ca.mtimes(R, J_l)
        J_rows.append(row)
    return FootTerms(ca.vertcat(*pos), ca.vertcat(*J_rows), ca.vertcat(*vel), ca.vertcat(*drift), R)


def foot_terms_function(geom: LegGeometry) -> ca.Function:
    """``feet(q (19,), v (18,)) -> (pos (12,), J (12, 18), vel (12,), drift (12,))``."""
    q = ca.SX.sym("q", 19)
    v = ca.SX.sym("v", 18)
    t = foot_terms(q, v, geom)
    return ca.Function(
        "feet", [q, v], [t.pos, t.J, t.vel, t.drift], ["q", "v"], ["pos", "J", "vel", "drift"]
    )

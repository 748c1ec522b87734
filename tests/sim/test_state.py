"""Conversions between MuJoCo's and pinocchio's state conventions, and state validation."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mp_ompl.errors import MalformedArrayError, OutOfRangeError
from sim.state import (
    q_to_qpos,
    qpos_to_q,
    qpos_to_q_batch,
    qvel_to_v,
    qvel_to_v_batch,
    rotation_from_q,
    v_to_qvel,
    validate_state,
)


def random_q(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=19)
    q[3:7] /= np.linalg.norm(q[3:7])
    return q


def test_quaternion_order_is_swapped() -> None:
    q = np.arange(19, dtype=float)
    qpos = q_to_qpos(q)
    assert qpos[3] == q[6]  # w first in MuJoCo, last in pinocchio
    np.testing.assert_array_equal(qpos[4:7], q[3:6])
    np.testing.assert_array_equal(qpos[7:], q[7:])
    np.testing.assert_array_equal(qpos_to_q(qpos), q)


def test_linear_velocity_is_rotated_into_the_base_frame() -> None:
    # Base yawed by +90 degrees: moving along world +x is moving along base -y.
    q = np.zeros(19)
    q[3:7] = [0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]
    rot = rotation_from_q(q)
    qvel = np.zeros(18)
    qvel[0] = 1.0
    v = qvel_to_v(qvel, rot)
    np.testing.assert_allclose(v[0:3], [0.0, -1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(v_to_qvel(v, rot), qvel, atol=1e-15)


def test_round_trips_and_batches_agree() -> None:
    rng = np.random.default_rng(0)
    qs = np.array([random_q(rng) for _ in range(50)])  # (50, 19)
    vs = rng.normal(size=(50, 18))
    qposs = np.array([q_to_qpos(q) for q in qs])
    qvels = np.array([v_to_qvel(v, rotation_from_q(q)) for q, v in zip(qs, vs, strict=True)])
    np.testing.assert_array_equal(qpos_to_q_batch(qposs), qs)
    np.testing.assert_allclose(qvel_to_v_batch(qposs, qvels), vs, atol=1e-12)
    for qpos, qvel, v in zip(qposs, qvels, vs, strict=True):
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, qpos[3:7])
        np.testing.assert_allclose(qvel_to_v(qvel, rot.reshape(3, 3)), v, atol=1e-12)


def test_out_buffers_are_filled_in_place() -> None:
    q = random_q(np.random.default_rng(1))
    out = np.empty(19)
    assert q_to_qpos(q, out=out) is out


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda q, v: (q[:18], v), r"^q\.shape=\(18,\) not in \(19,\)$"),
        (lambda q, v: (q, v[:17]), r"^v\.shape=\(17,\) not in \(18,\)$"),
        (lambda q, v: (q, np.r_[v[:5], np.nan, v[6:]]), r"^v\[5\]=nan not in finite values$"),
        (lambda q, v: (np.r_[q[:3], 2 * q[3:7], q[7:]], v), r"^quaternion norm"),
        (
            lambda q, v: (np.r_[q[:9], -3.0, q[10:]], v),
            r"^q\[FL_calf_joint\]=-3\.0 not in \[-2\.696534, -0\.916298\] rad$",
        ),
    ],
)
def test_validate_state_names_the_bad_entry(edit, message: str) -> None:
    q = np.zeros(19)
    q[6] = 1.0
    q[7:] = np.tile([0.0, 0.9, -1.8], 4)
    error = OutOfRangeError if message.startswith(r"^q\[FL") else MalformedArrayError
    with pytest.raises(error, match=message):
        validate_state(*edit(q, np.zeros(18)))

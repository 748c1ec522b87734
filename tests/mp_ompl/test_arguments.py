"""ArgumentBox (Ξ): construction checks and membership, with pinned messages."""

import numpy as np
import pytest

from mp_ompl import ArgumentBox
from mp_ompl.errors import (
    ArgumentOutOfRangeError,
    DuplicateNameError,
    MalformedArrayError,
    UnknownNameError,
)

BOX = ArgumentBox(("h", "vx"), (0.15, -0.5), (0.35, 0.5), ("m", "m/s"))


def test_value_outside_box_names_field_value_and_range():
    with pytest.raises(ArgumentOutOfRangeError, match=r"^walk.h=0.42 not in \[0.15, 0.35\] m$"):
        BOX.check([0.42, 0.0], "walk")


def test_error_carries_the_offending_data():
    with pytest.raises(ArgumentOutOfRangeError) as info:
        BOX.check([0.2, 0.7], "walk")
    assert (info.value.name, info.value.value, info.value.low, info.value.high) == (
        "vx",
        0.7,
        -0.5,
        0.5,
    )


def test_inside_box_returns_array():
    xi = BOX.check((0.25, 0.1), "walk")
    np.testing.assert_array_equal(xi, [0.25, 0.1])


def test_nan_argument_rejected():
    with pytest.raises(MalformedArrayError, match=r"^walk\.h=nan not in finite values$"):
        BOX.check([float("nan"), 0.0], "walk")


def test_wrong_count():
    with pytest.raises(
        MalformedArrayError, match=r"^walk argument count=1 not in \{2\} \(h, vx\)$"
    ):
        BOX.check([0.2], "walk")


def test_empty_box_accepts_empty_only():
    empty = ArgumentBox()
    assert empty.dim == 0
    assert empty.check([], "lie").shape == (0,)
    with pytest.raises(MalformedArrayError, match=r"^lie argument count=1 not in \{0\} \(\)$"):
        empty.check([1.0], "lie")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            dict(names=("h",), low=(0.3,), high=(0.2,)),
            r"^h bounds=\(0\.3, 0\.2\) not in low <= high$",
        ),
        (dict(names=("h",), low=(0.1, 0.2), high=(0.3,)), r"lengths=\(1, 2, 1, 1\) not in equal"),
        (
            dict(names=("h",), low=(float("nan"),), high=(1.0,)),
            r"^h bounds=\(nan, 1\.0\) not in finite",
        ),
        (
            dict(names=("2x",), low=(0,), high=(1,)),
            r"^argument names\[0\]='2x' not in Python identifiers$",
        ),
    ],
)
def test_malformed_boxes(kwargs, message):
    with pytest.raises(MalformedArrayError, match=message):
        ArgumentBox(**kwargs)


def test_repeated_argument_names():
    with pytest.raises(DuplicateNameError, match=r"^argument='h' not in unused names"):
        ArgumentBox(names=("h", "h"), low=(0, 0), high=(1, 1))


def test_from_mapping_rejects_unknown_key():
    with pytest.raises(UnknownNameError, match="argument of walk='vz' not in"):
        BOX.from_mapping({"vz": 0.1}, "walk")


def test_normalize_roundtrip():
    xi = np.array([0.3, -0.2])
    np.testing.assert_allclose(BOX.denormalize(BOX.normalize(xi)), xi)

"""Names and small helpers the executive's parts share: the command, the pseudo-primitives
(damping, Roll), the per-tick log's primitive index and the state tests on the base."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from control.controllers.roll import RollController
from control.primitives import PRIMITIVES

#: The self-righting fallback's controller name (no graph primitive: no S, no C).
ROLL = RollController.name
#: Index of each primitive (and of Roll, last) in the per-tick log (-1: joint damping).
PRIMITIVE_INDEX: dict[str, int] = {name: i for i, name in enumerate((*PRIMITIVES, ROLL))}
#: The "active primitive" while joint damping runs (no primitive at all).
DAMPING = "damping"
#: Arguments equal within this count as the same (they pass through OMPL's normalised
#: controls, which round them by ~1e-15).
ARGS_TOL = 1e-9


def same_args(a, b) -> bool:
    """Whether argument tuples a and b are equal within :data:`ARGS_TOL`."""
    return len(a) == len(b) and all(abs(x - y) <= ARGS_TOL for x, y in zip(a, b, strict=True))


class Command(NamedTuple):
    """The commanded primitive P_d(ξ_d): a name and its full argument tuple."""

    primitive: str
    args: tuple[float, ...] = ()


def slower_than(x: np.ndarray, nq: int, speed_mps: float, omega_radps: float) -> bool:
    """Whether the base of state x (nq + nv,) moves slower than ``speed_mps`` (m/s) and
    turns slower than ``omega_radps`` (rad/s); v[:3] linear, v[3:6] angular."""
    v, w = x[nq : nq + 3], x[nq + 3 : nq + 6]
    return float(v @ v) < speed_mps**2 and float(w @ w) < omega_radps**2

"""Numeric re-verification of paths."""

from __future__ import annotations

import re

import numpy as np
import pytest

from mp_ompl.path import Step, path_cost, reaches_goal, rollout
from mp_ompl.refine import InfeasiblePathError, require_feasible, verify_path


def test_feasible_path_verifies_with_rollout_states_and_cost(chain, hand_path):
    v = verify_path(chain.graph, chain.start, hand_path)
    roll = rollout(chain.graph, chain.start, hand_path)
    assert v is not None and reaches_goal(chain.graph, chain.start, hand_path)
    np.testing.assert_array_equal(v.states, roll.states)
    assert v.cost == pytest.approx(path_cost(chain.graph, roll.states), abs=0)
    np.testing.assert_allclose(v.states[-1], (2.0, 1.5))


@pytest.mark.parametrize(
    ("index", "step", "message"),
    [
        (1, Step("rise", (2.5,), 0.0, 2.0), "rise: arguments (2.5,) outside Ξ"),
        (1, Step("rise", (float("nan"),), 0.0, 2.0), "outside Ξ"),
        (1, Step("rise", (1.5,), 0.0, 0.1), "rise: dt_s=0.1 < dt_min="),
        (2, Step("move", (1.0,), 0.5, -1.0), "move: t0_s=0.5, dt_s=-1.0 must be finite and >= 0"),
        (3, Step("dock", (2.1,), 0.0, 2.0), "goal arguments (2.1,) != ξ_d"),
        (3, Step("dock", (2.0,), 0.5, 2.0), "goal t0_s=0.5 != 0.0"),
        (1, Step("jump", (), 0.0, 1.0), "unknown primitive 'jump'"),
    ],
)
def test_infeasible_paths_are_rejected_with_the_offending_step(
    chain, hand_path, index, step, message
):
    steps = list(hand_path)
    steps[index] = step
    assert verify_path(chain.graph, chain.start, steps) is None
    with pytest.raises(InfeasiblePathError, match=re.escape(message)) as e:
        require_feasible(chain.graph, chain.start, steps)
    assert e.value.index == index


def test_a_transfer_from_outside_its_safe_region_is_rejected(chain, hand_path):
    # move straight after settle: z = 0 is below move's band
    steps = (hand_path[0], hand_path[2], hand_path[3])
    with pytest.raises(InfeasiblePathError, match=r"^path\[1\]='move: input state .* outside S"):
        require_feasible(chain.graph, chain.start, steps)


def test_a_path_must_end_in_the_goal(chain, hand_path):
    with pytest.raises(InfeasiblePathError, match="ends in 'move', not 'dock'"):
        require_feasible(chain.graph, chain.start, hand_path[:3])
    with pytest.raises(
        InfeasiblePathError, match=r"^path='no steps' not in a feasible path to the goal"
    ):
        require_feasible(chain.graph, chain.start, ())

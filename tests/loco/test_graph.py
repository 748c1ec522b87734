"""control.graph: the A1 graph for a commanded goal plans through mp_ompl."""

import numpy as np
import pytest

from control.graph import goal_args, quadruped_cost_weights, quadruped_graph
from mp_ompl import reaches_goal
from mp_ompl.errors import ArgumentOutOfRangeError, UnknownNameError
from mp_ompl.ompl import plan
from sim import initial_state


def test_goal_args_fill_missing_names_with_zero():
    assert goal_args("walk", {"h": 0.25, "vx": 0.2}) == (0.25, 0.2, 0.0, 0.0)
    assert goal_args("stand", {"h": 0.25}) == (0.25, 0.0, 0.0, 0.0)
    assert goal_args("lie") == ()


def test_goal_args_reject_bad_input():
    with pytest.raises(UnknownNameError, match="fly"):
        goal_args("fly")
    with pytest.raises(UnknownNameError, match="speed"):
        goal_args("walk", {"speed": 1.0})
    with pytest.raises(ArgumentOutOfRangeError):
        goal_args("walk", {"h": 2.0})


def test_cost_weights_cover_position_and_joints_only():
    w = quadruped_cost_weights()
    assert w.shape == (37,)
    assert np.all(w[:3] == 1.0) and np.all(w[7:19] == 0.1)
    assert np.all(w[3:7] == 0.0) and np.all(w[19:] == 0.0)


@pytest.mark.parametrize(
    ("goal", "args", "start"),
    [
        ("walk", {"h": 0.25, "vx": 0.2}, "standing"),
        ("stand", {"h": 0.25}, "airborne"),
        # through Land: Walk's S must hold Land's tube about its prediction at rest (a Walk
        # box peeled to a 0.15° tilt face held none, and these found approximate paths only)
        ("walk", {"h": 0.25, "vx": 0.2}, "airborne"),
        ("walk", {"h": 0.25, "vx": 0.2}, "lying"),
    ],
)
def test_the_graph_plans_to_its_goal(goal, args, start):
    graph = quadruped_graph(goal, args)
    s = initial_state(start)
    x0 = np.concatenate([s.q, s.v])
    result = plan(graph, x0, seed=0, time_limit_s=2.0)
    assert result.status == "exact"
    assert result.primitives[-1] == goal
    assert reaches_goal(graph, x0, result.steps)


def test_stand_and_lie_hand_over_from_level_predictions():
    # With Walk and Land barred from the first step, the path must start with Stand or Lie
    # and enter the next S from their predictions (level, at rest). Their tubes reach
    # below 0 tilt and 0 ω, which no state can: moving the faces at 0 by them leaves no
    # path (only approximate ones).
    graph = quadruped_graph("walk", {"h": 0.25, "vx": 0.2}).excluding_at_start(["walk", "land"])
    s = initial_state("standing")
    x0 = np.concatenate([s.q, s.v])
    for seed in range(5):
        result = plan(graph, x0, seed=seed, time_limit_s=2.0)
        assert result.status == "exact"
        assert result.primitives[0] in ("stand", "lie") and result.primitives[-1] == "walk"
        assert reaches_goal(graph, x0, result.steps)


def _rocked_on_diagonal(tilt_deg: float) -> np.ndarray:
    """Standing, rocked ``tilt_deg`` about the line through the FR and RL feet: those feet
    stay where they stood (Walk's contact pair holds), FL lifts and RR sinks as into a
    hollow between stones. The state (37,) of a robot Land left tilted on uneven ground."""
    from control.kinematics import feet_world
    from control.model import default_robot

    geom = default_robot().geometry
    s = initial_state("standing")
    x = np.concatenate([s.q, s.v])
    feet = np.array([np.asarray(f, float) for f in feet_world(x, geom)])  # (4, 3)
    u = (feet[3] - feet[0]) / np.linalg.norm(feet[3] - feet[0])
    for th in np.deg2rad([tilt_deg, -tilt_deg]):
        k = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
        rot = np.eye(3) + np.sin(th) * k + (1.0 - np.cos(th)) * k @ k
        y = x.copy()
        y[:3] = feet[0] + rot @ (x[:3] - feet[0])
        v1, w1 = np.sin(th / 2) * u, np.cos(th / 2)  # the rocking, as a quaternion
        v2, w2 = x[3:6], x[6]
        y[3:6] = w1 * v2 + w2 * v1 + np.cross(v1, v2)
        y[6] = w1 * w2 - v1 @ v2
        if np.asarray(feet_world(y, geom)[1], float)[2] > feet[1, 2]:
            return y
    raise AssertionError("neither rocking lifts FL")


def test_a_start_that_only_a_barred_primitive_holds_is_proved_infeasible():
    # A robot Land has settled rocked onto one diagonal (as on a stone), inside Land's S
    # alone. With Land barred (its hand-over missed), no S can hold the start for
    # any ξ, and the planner says so at once. Walk's S reads ξ (speed about the command),
    # so before its tilt face counted as ξ-free every such search ran to its time limit.
    graph = quadruped_graph("walk", {"h": 0.25, "vx": 0.2})
    x0 = _rocked_on_diagonal(9.0)
    walk = graph.primitive("walk")
    assert walk.safe_set.contains(x0, np.array([0.25, 0.2, 0.0, 0.0]))  # C holds
    assert graph.entry_set(graph.index("walk"), None).excludes_for_all_args(x0)
    unbarred = plan(graph, x0, seed=0, time_limit_s=2.0)
    assert unbarred.status == "exact" and unbarred.primitives[0] == "land"
    barred = plan(graph.excluding_at_start(["land"]), x0, seed=0, time_limit_s=2.0)
    assert barred.status == "infeasible" and barred.steps == ()
    # Level again, Walk's S may hold the start for some command: nothing is claimed.
    level = _rocked_on_diagonal(0.5)
    assert not graph.entry_set(graph.index("walk"), None).excludes_for_all_args(level)


def test_ground_height_moves_the_contact_sets():
    s = initial_state("standing")
    x0 = np.concatenate([s.q, s.v])
    stand_low = quadruped_graph("stand", {"h": 0.25}).primitive("stand")
    stand_high = quadruped_graph("stand", {"h": 0.25}, ground_z_m=-0.5).primitive("stand")
    xi = np.array([0.25, 0.0, 0.0, 0.0])
    assert stand_low.safe_set.contains(x0, xi)
    assert not stand_high.safe_set.contains(x0, xi)  # feet 0.5 m above that ground


def test_identified_data_replaces_the_installed_file_for_the_primitives_it_names():
    import dataclasses

    from control.primitives import PRIMITIVES

    installed = PRIMITIVES["stand"]().identification
    # Stand's S shrunk to half its size: a standing robot's state is in the installed S
    # and, with its joints moving at 0.6 x the installed face, outside the candidate's.
    half = dataclasses.replace(installed, region=installed.region.scaled(0.5))
    st = initial_state("standing")
    x = np.concatenate([st.q, st.v])  # (37,)
    face = installed.region.upper[4]  # joint speed face (rad/s)
    x[19 + 6 :] = 0.6 * face / np.sqrt(12)  # joint velocities: |qdot| = 0.6 x face
    xi = np.asarray(goal_args("stand", {"h": 0.25}))
    for data, inside in ((None, True), (half, False)):
        graph = quadruped_graph("stand", {"h": 0.25}, identified={"stand": data} if data else None)
        stand = graph.primitives[graph.index("stand")]
        assert stand.identification == (data or installed)
        assert graph.primitives[graph.index("walk")].identification is not None
        assert bool(stand.safe_roa.contains(x, xi)) is inside


def test_identified_data_must_name_a_primitive_and_be_its_own():
    from control.primitives import PRIMITIVES

    walk = PRIMITIVES["walk"]().identification
    with pytest.raises(UnknownNameError, match="trot"):
        quadruped_graph("stand", {"h": 0.25}, identified={"trot": walk})
    with pytest.raises(UnknownNameError, match=r"identified\['stand'\]\.primitive"):
        quadruped_graph("stand", {"h": 0.25}, identified={"stand": walk})

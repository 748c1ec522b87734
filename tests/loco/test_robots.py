"""Robot bundles: the registry through the ``mp_ompl.robots`` entry points, ``--robot`` on
the command line, and a bundle's control parameters reaching the controllers."""

from __future__ import annotations

import textwrap
from dataclasses import replace

import numpy as np
import pytest

from control.model import A1_CONTROL, robot_for
from loco.robots import ENTRY_POINT_GROUP, RobotBundle, robot_bundle, robot_names
from loco.robots.a1 import A1
from mp_ompl.cli import main
from mp_ompl.errors import OutOfRangeError, UnknownNameError
from robots import A1 as A1_DESCRIPTION


def test_the_a1_is_found_through_its_entry_point():
    assert "a1" in robot_names(), (
        f"no {ENTRY_POINT_GROUP!r} entry point 'a1' installed: reinstall the distribution "
        "(pip install -e .) so that its metadata has pyproject.toml's entry points"
    )
    bundle = robot_bundle("a1")
    assert bundle is A1
    assert bundle.description is A1_DESCRIPTION
    assert bundle.robot().description is A1_DESCRIPTION
    assert bundle.robot() is bundle.robot()  # built once per process
    assert bundle.roa_data_dir.name == "a1" and (bundle.roa_data_dir / "walk.json").is_file()


def test_an_unknown_robot_names_the_known_ones_and_says_to_reinstall():
    with pytest.raises(UnknownNameError) as info:
        robot_bundle("go9")
    error = info.value
    assert (error.field, error.name) == ("robot", "go9")
    assert "a1" in error.allowed
    text = str(error)
    assert text.startswith("robot='go9' not in {") and "a1" in text
    assert "reinstall" in text and "\n" not in text


def _install_fake_distribution(tmp_path, monkeypatch, body: str, name: str = "tinybot"):
    """A distribution of its own on sys.path: a module and its dist-info with one
    ``mp_ompl.robots`` entry point (what ``pip install`` of a robot package leaves)."""
    (tmp_path / f"{name}_pkg.py").write_text(textwrap.dedent(body))
    info = tmp_path / f"{name}_pkg-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}-pkg\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\n{name} = {name}_pkg:BUNDLE\n")
    monkeypatch.syspath_prepend(str(tmp_path))


def test_a_robot_of_another_distribution_is_found_by_its_entry_point(tmp_path, monkeypatch):
    _install_fake_distribution(
        tmp_path,
        monkeypatch,
        """
        from dataclasses import replace
        from loco.robots.a1 import A1
        BUNDLE = replace(A1, name="tinybot")
        """,
    )
    assert "tinybot" in robot_names()
    bundle = robot_bundle("tinybot")
    assert isinstance(bundle, RobotBundle) and bundle.name == "tinybot"


def test_an_entry_point_that_is_no_bundle_is_refused(tmp_path, monkeypatch):
    _install_fake_distribution(tmp_path, monkeypatch, "BUNDLE = object()\n", name="notabot")
    with pytest.raises(OutOfRangeError, match="notabot"):
        robot_bundle("notabot")


@pytest.mark.parametrize(
    "argv",
    [
        ["experiment", "nominal", "--mode", "lockstep"],
        ["run-primitive", "stand"],
        ["roa", "estimate", "stand", "--workers", "1"],
        ["roa", "validate", "stand", "--workers", "1"],
        ["campaign", "kick-stand", "--method", "mpg", "--workers", "1"],
        ["sim", "--scenario", "drop"],
        ["plan", "--problem", "a1"],
    ],
    ids=lambda argv: argv[0] + ("-" + argv[1] if argv[0] == "roa" else ""),
)
def test_an_unknown_robot_on_the_command_line_is_one_line_and_exit_2(argv, capsys, tmp_path):
    if argv[0] == "campaign":
        argv = [*argv, "--out", str(tmp_path)]
    code = main([*argv, "--robot", "go9"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1, err
    assert "robot='go9' not in {" in err and "a1" in err


def _walk_robot(period_s: float):
    params = replace(A1_CONTROL, walk=replace(A1_CONTROL.walk, period_s=period_s))
    return robot_for(A1_DESCRIPTION, params)


def _first_swing_peak_s(robot, leg: str, duration_s: float) -> float:
    """Walk(0.25, 0.2) of ``robot`` from standing in the simulator: the time (s) at which
    ``leg``'s foot is highest in its first swing."""
    from control.primitives import WalkPrimitive
    from sim import QuadrupedSim

    sim = QuadrupedSim("flat", 0, initial_state="standing")
    controller = WalkPrimitive(robot=robot, identified=False).make_controller()
    controller.reset(np.concatenate([sim.q, sim.v]), (0.25, 0.2, 0.0, 0.0), 0.0)
    i = A1_DESCRIPTION.leg_names.index(leg)
    heights = []
    while sim.time_s < duration_s - 1e-9:
        sim.step(controller.compute(sim.q, sim.v, sim.foot_contacts, sim.time_s))
        heights.append(float(sim.foot_pos_world[i, 2]))
    assert not sim.fell
    return (int(np.argmax(heights)) + 1) * sim.dt_s


def test_the_walk_period_of_the_bundle_sets_the_gait():
    """The diagonal pair (FR, RL) swings in the second half of the trot's period, so FR's
    foot is highest at about 3/4 of the period: the bundle's period, not a constant's.
    (Mutation: WalkController reading a fixed 0.3 s period fails the 0.4 s case.)"""
    for period_s in (0.3, 0.4):
        robot = _walk_robot(period_s)
        assert robot.params.walk.period_s == period_s
        peak_s = _first_swing_peak_s(robot, "FR", 1.1 * period_s)
        assert peak_s == pytest.approx(0.75 * period_s, abs=0.03), period_s


def test_the_controllers_take_their_gains_and_timing_from_the_bundle():
    """Each controller reads its own part of ``robot.params`` (mutations: any of them
    reading a module constant instead fails here)."""
    from control.controllers.land import LandController
    from control.controllers.lie import LieController
    from control.controllers.roll import RollController
    from control.controllers.stand import StandController

    params = replace(
        A1_CONTROL,
        lie=replace(A1_CONTROL.lie, kp_nm_per_rad=120.0, min_duration_s=2.5),
        land=replace(A1_CONTROL.land, kp_n_per_m=(700.0, 700.0, 1500.0)),
        roll=replace(A1_CONTROL.roll, hold_s=0.5),
        stand=replace(A1_CONTROL.stand, min_contacts_to_rise=4),
    )
    robot = robot_for(A1_DESCRIPTION, params)
    lie = LieController(robot=robot)
    assert lie.kp == 120.0
    x0 = np.concatenate([A1.make_sim().q, np.zeros(18)])
    lie.reset(x0, (), 0.0)  # standing to lying: a short travel, so the least duration
    assert lie.duration_s == 2.5
    np.testing.assert_array_equal(LandController(robot=robot).kp, [700.0, 700.0, 1500.0])
    roll = RollController(robot=robot)
    roll.reset(x0, (), 1.0)
    assert roll.done_s == pytest.approx(1.0 + roll.push_s + 0.5 + roll.fold_s)
    assert StandController(robot=robot).params.min_contacts_to_rise == 4


def test_the_leg_pull_is_checked_against_the_simulated_robot():
    from sim import LegPull

    hexa_named = replace(A1_DESCRIPTION, leg_names=("FL", "FR", "HL", "HR"))
    with pytest.raises(OutOfRangeError, match=r"^leg='RL' not in \{FL, FR, HL, HR\}$"):
        LegPull(leg="RL").check_robot(hexa_named)
    LegPull(leg="RL").check_robot(A1_DESCRIPTION)


def test_the_samplers_draw_from_the_bundle_ranges():
    """The lying sampler's calf is clipped to the ranges' calf interval (the A1's: inside
    its -2.6965 rad joint limit); another bundle's interval moves every draw."""
    from loco.roa.scenarios import SamplerRanges, SamplingContext, draw_situation

    def lying_calves(ctx):
        calves = []
        for seed in range(40):
            s = draw_situation("lie", seed, (), (), ctx)
            if s.kind == "lying":
                calves.append(s.initial_kw["folded_rad"][2])
        return np.array(calves)

    a1 = lying_calves(SamplingContext(A1_DESCRIPTION, A1.samplers))
    assert a1.size >= 3
    assert np.all((a1 >= -2.69) & (a1 <= A1_DESCRIPTION.lying_rad[2] + 0.25))
    other = SamplingContext(
        A1_DESCRIPTION, replace(SamplerRanges(), lying_calf_clip_rad=(-2.0, -1.0))
    )
    np.testing.assert_array_equal(lying_calves(other), np.full(a1.size, -2.0))


def test_experiments_and_campaigns_command_the_bundle_nominal_commands():
    from loco.campaigns.definitions import campaign
    from loco.campaigns.trial import cell_experiment
    from loco.experiments import get_experiment
    from loco.robots import NominalCommands

    other = replace(A1, commands=NominalCommands((0.27, 0.0, 0.0, 0.0), (0.27, 0.1, 0.0, 0.0)))
    assert get_experiment("nominal").command_for(A1) == ("walk", (0.25, 0.2, 0.0, 0.0))
    assert get_experiment("nominal").command_for(other) == ("walk", (0.27, 0.1, 0.0, 0.0))
    assert get_experiment("kick-stand").command_for(other) == ("stand", (0.27, 0.0, 0.0, 0.0))
    spec = campaign("leg-pull")
    cell = spec.grid(1)[0]
    assert cell_experiment(spec, cell).command_for(other) == ("walk", (0.27, 0.1, 0.0, 0.0))
    assert "robot" not in spec.trial_params(1)[0]  # the A1's tables keep their columns
    assert spec.trial_params(1, robot="go1")[0]["robot"] == "go1"

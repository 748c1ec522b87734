"""The A1's identified safe RoAs against the simulator, and the samplers behind them.

The shipped data files claim P(success | x0 ∈ S) >= 0.99 at 95 % confidence; here fresh
seeded starts (seeds the estimate never saw) that fall in S must succeed — stay in C,
never fall, and track x* within the identified ε after the identified Δt_min."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from control.primitives import PRIMITIVES
from loco.roa.scenarios import SAMPLERS, TOSS_MIN_CLEARANCE_M, draw_situation
from loco.roa.system import a1_system
from loco.roa.trial import prepare_trial, run_trial
from mp_ompl.errors import OutOfRangeError
from mp_ompl.identify.system import identification_trial, tracking_errors
from robots import A1
from sim import QuadrupedSim, airborne_min_height_m, airborne_state
from sim.initial_states import standing_state


@pytest.mark.parametrize("name", list(SAMPLERS))
def test_situations_are_seeded_and_cover_every_sampler(name):
    box = PRIMITIVES[name](identified=False).args
    kinds = {draw_situation(name, seed, box.low, box.high).kind for seed in range(60)}
    assert kinds == set(SAMPLERS[name])  # every situation is drawn
    a = draw_situation(name, 7, box.low, box.high)
    assert a == draw_situation(name, 7, box.low, box.high)
    assert a != draw_situation(name, 8, box.low, box.high)
    for seed in range(20):  # ξ is drawn inside Ξ
        xi = np.array(draw_situation(name, seed, box.low, box.high).xi)
        assert ((xi >= np.array(box.low)) & (xi <= np.array(box.high))).all()


def test_every_toss_starts_with_its_feet_clear_of_the_ground():
    # A tilted pose hangs a foot lower: 32 of the first 573 tosses drew a height below
    # their pose's minimum, and building the simulator raised for them.
    lifted = 0
    for seed in range(600):  # 67 tosses, 3 of them lifted
        s = draw_situation("land", seed, (), ())
        if s.kind != "airborne":
            continue
        kw = s.initial_kw
        clear_m = kw["height_m"] - airborne_min_height_m(rpy_rad=kw["rpy_rad"])
        assert clear_m >= TOSS_MIN_CLEARANCE_M - 1e-12
        lifted += abs(clear_m - TOSS_MIN_CLEARANCE_M) < 1e-12
        if clear_m < 0.02:  # the lowest foot really starts off the ground
            sim = QuadrupedSim("flat", seed, initial_state=airborne_state(**kw))
            assert sim.foot_contacts.tolist() == [False] * 4
            assert float(sim.foot_pos_world[:, 2].min()) > A1.foot_radius_m()
    assert lifted >= 3


def test_land_meets_a_pull_where_the_executive_does():
    # Land takes the dragged robot from Walk, or from Lie dragged before it, during the
    # pull or up to 1.5 s after it ends (still sliding); the pull ends at the switch.
    drawn = (draw_situation("land", seed, (), ()) for seed in range(300))
    pulls = [s for s in drawn if s.kind == "leg-pull"]
    assert len(pulls) >= 25
    via_lie = ended_before = 0
    for s in pulls:
        (_, leg, force_n, start_s, pull_s) = s.disturbances[0]
        assert leg in ("RL", "RR") and 40.0 <= -force_n[0] <= 160.0
        assert s.lead == "walk" and start_s < s.switch_s <= start_s + 2.0 + 1.5
        assert start_s + pull_s <= s.switch_s + 1e-12
        ended_before += start_s + pull_s < s.switch_s - 1e-9
        if s.relay:
            assert s.relay[0][0] == "lie" and start_s < s.relay[0][2] < s.switch_s
            via_lie += 1
    assert 0.3 < via_lie / len(pulls) < 0.7
    assert 0.5 < ended_before / len(pulls) < 0.85  # most come after the pull, some during


@pytest.mark.slow
def test_the_rollout_continues_the_sampled_simulation():
    system = a1_system("stand")
    rng = np.random.default_rng(3)
    start = system.sample_start(rng)
    run = system.rollout(start.x0, start.xi, start.t0_s, rng)
    np.testing.assert_array_equal(run.states[0], start.x0)  # the same simulator, not a copy
    assert run.times_s[0] == 0.0 and np.all(np.diff(run.times_s) > 0)
    # the same seed replays the same situation bit for bit, another seed another one
    params = {"system": "loco.roa.system:a1_system", "primitive": "stand"}
    once = identification_trial(params, 5)
    again = identification_trial(params, 5)
    np.testing.assert_array_equal(again["err"], once["err"])
    np.testing.assert_array_equal(again["x0"], once["x0"])
    other = identification_trial(params, 6)
    assert not np.array_equal(other["x0"], once["x0"])
    # the error trace is the tracking of the trial's own start: it begins at that
    # start's deviation from the setpoint at t0
    assert once["err"][0] == pytest.approx(once["d0"], rel=1e-9, abs=1e-12)
    assert once["err"][0] != other["err"][0]


@pytest.mark.slow
def test_lifting_a_lying_robot_is_not_a_fall_but_falling_over_is():
    """Lie lifts a robot lying on its belly to its rest height; the trunk scrapes on and
    off the ground for tens of ms on the way, which the fall label must not call a fall
    (counting the first touch after the first clear record would). A robot knocked over
    from standing still falls."""
    from control.primitives.lie import lie_height_m

    lie = PRIMITIVES["lie"](identified=False)
    trunk_half_m = A1.trunk_half_extents_m()[2]
    # trial seeds of the seed-21 campaign: a collapsed start, a lying one with folded legs
    for seed in (523021536, 1703865593):
        run = run_trial(lie, seed)
        assert run.x0[2] == pytest.approx(trunk_half_m, abs=2e-3)  # on its belly
        assert not run.fell and run.safe
        assert run.x[-1, 2] == pytest.approx(lie_height_m(lie.robot), abs=0.01)
    fallen = run_trial(lie, 1394359247)  # a hard kick while standing: over it goes
    assert fallen.x0[2] > 0.2 and fallen.fell


@pytest.mark.slow
def test_land_gets_up_from_the_ground_unless_a_leg_is_folded_over_the_trunk():
    """Why Land's S reads the leg fold (:mod:`control.roa_features`): two collapsed
    robots at rest on their bellies, one with a rear leg swung back over the trunk, one
    with its legs beside it; and a robot lying with folded legs. Trial seeds of Land's
    seed-29 campaign."""
    land = PRIMITIVES["land"](identified=False)
    features = land.roa_features(leg_fold=True)
    for seed in (1558994911, 1937248404):  # collapsed, a foot 6-9 cm above its hip
        run = run_trial(land, seed)
        fold_m = features.numeric(run.x0, np.zeros(0))[-1]
        assert run.x0[2] < 0.07 and fold_m > 0.05
        assert run.fell  # Land rolls it over instead of getting up
    for seed in (1009229541, 704085181):  # collapsed and lying, the feet beside the trunk
        run = run_trial(land, seed)
        fold_m = features.numeric(run.x0, np.zeros(0))[-1]
        assert run.x0[2] < 0.07 and fold_m < -0.07
        assert run.safe and not run.fell
        assert run.x[-1, 2] > 0.25  # standing


def test_a_kick_makes_a_start_far_from_rest():
    stand = PRIMITIVES["stand"](identified=False)
    box = stand.args
    seeds = [
        s for s in range(80) if draw_situation("stand", s, box.low, box.high).kind == "kick-stand"
    ]
    big = [
        s for s in seeds if draw_situation("stand", s, box.low, box.high).describe()["kick_ns"] > 12
    ]
    run = run_trial(stand, big[0], duration_s=0.5)
    assert np.linalg.norm(run.x0[19:21]) > 0.3  # m/s of base velocity right after the kick


@pytest.mark.slow
def test_stand_after_a_kick_and_land_starts_where_land_left_the_robot():
    # Land holds joint targets and leaves the trunk as its feet came down; Stand levels it.
    # Were the relay to Land skipped, Stand would run to the switch and every upright
    # start would be within 0.5° of level.
    stand = PRIMITIVES["stand"](identified=False)
    box, features = stand.args, stand.roa_features()
    seeds = [
        s
        for s in range(300)
        if draw_situation("stand", s, box.low, box.high).kind == "kick-stand-land"
    ][:16]
    tilt_deg, speed_mps = [], []
    for seed in seeds:
        start = prepare_trial(stand, seed)
        assert start.situation.describe()["lead"] == "stand>land"
        f = features(start.x0, start.xi)
        if f[1] > 0.2:  # upright (a big kick can turn the robot over before Land)
            tilt_deg.append(np.degrees(np.arccos(1.0 - f[0])))
            speed_mps.append(f[2])
    assert len(tilt_deg) >= 12
    assert max(speed_mps) < 0.02  # Land has settled it
    assert sum(t > 1.0 for t in tilt_deg) >= 3, sorted(np.round(tilt_deg, 2))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["stand", "walk", "lie", "land"])
def test_fresh_starts_inside_the_identified_s_succeed(name):
    primitive = PRIMITIVES[name]()
    result = primitive.identification
    system = a1_system(name)
    inside = successes = 0
    for seed in range(10_000, 10_060):
        rng = np.random.default_rng(seed)
        try:
            start = system.sample_start(rng)
        except OutOfRangeError:  # a toss with the feet below ground: a trial error in
            continue  # the campaigns too (n_trial_errors), never a start

        if not primitive.safe_roa.contains(start.x0, start.xi):
            system.rollout(start.x0, start.xi, start.t0_s, rng)  # consume the prepared run
            continue
        inside += 1
        run = system.rollout(start.x0, start.xi, start.t0_s, rng)
        err = tracking_errors(primitive, start.x0, start.xi, run.times_s, run.states)
        dt_min = primitive.dt_min(start.x0, start.xi, 0.0)
        in_c = all(primitive.safe_set.contains(x, start.xi) for x in run.states)
        after = run.times_s >= dt_min
        converged = bool(run.times_s[-1] >= dt_min and np.all(err[after] <= result.epsilon))
        successes += run.safe and in_c and converged
        if inside == 12:
            break
    assert inside >= 5, f"only {inside} of 60 fresh starts fell in {name}'s S"
    # 0.99 claimed: among 5-12 starts, at most one failure is plausible (P < 0.006 for two)
    assert successes >= inside - 1, f"{successes}/{inside} inside S succeeded"


def test_only_primitives_sampled_lying_get_a_resting_mode():
    from loco.roa import A1_FIT, a1_fit
    from mp_ompl.errors import UnknownNameError

    for name in ("lie", "land"):
        (resting,) = a1_fit(name).extra_centers
        assert resting[1] == pytest.approx(0.057, abs=1e-3)  # the trunk box's half height
        assert resting[0] == resting[2] == resting[3] == resting[4] == 0.0
    assert a1_fit("stand") == A1_FIT
    assert a1_fit("walk") == replace(A1_FIT, epsilon_margin=2.0)
    with pytest.raises(UnknownNameError, match="primitive='fly'"):
        a1_fit("fly")


def test_peeling_keeps_the_rest_floor_and_the_resting_mode():
    from control.roa_features import REST_FLOOR_FEATURES
    from loco.roa import a1_fit, handover_minimums
    from mp_ompl.errors import UnknownNameError

    for name in ("stand", "land"):
        peel, grow = a1_fit(name, search="peel"), a1_fit(name)
        assert (peel.search, grow.search) == ("peel", "grow")
        assert peel.floor_features == REST_FLOOR_FEATURES and grow.floor_features == ()
        assert peel.extra_centers == grow.extra_centers  # Land keeps its resting mode
        assert peel.upper_minimums == handover_minimums(name) and grow.upper_minimums == ()
    with pytest.raises(UnknownNameError, match=r"search='prim' not in \{grow, peel\}"):
        a1_fit("stand", search="prim")


def test_a_fit_over_the_leg_fold_floors_it_and_rests_on_the_lying_pose():
    from control.roa_features import LEG_FOLD_INDEX, REST_FLOOR_FEATURES
    from loco.roa import LAND_CROUCHED_CENTER, a1_fit

    peel = a1_fit("land", search="peel", leg_fold=True)
    assert peel.floor_features == (*REST_FLOOR_FEATURES, LEG_FOLD_INDEX)
    resting, crouched = peel.extra_centers
    assert len(resting) == 6 and resting[LEG_FOLD_INDEX] == pytest.approx(-0.0856, abs=1e-3)
    assert crouched == LAND_CROUCHED_CENTER and len(crouched) == 6
    assert a1_fit("land", leg_fold=True).floor_features == ()  # growing floors nothing
    assert (peel.epsilon_margin, peel.envelope_quantile) == (2.5, 0.95)  # Land's settings
    assert a1_fit("stand", leg_fold=True) == a1_fit("stand")  # no lying mode to move


def test_a_peeled_walk_must_admit_what_land_and_stand_hand_over():
    from loco.roa import HANDOVER_MARGIN, handover_minimums

    mins = dict(handover_minimums("walk"))
    assert set(mins) == {0, 2, 3, 4}  # tilt and the three speeds
    for name in ("land", "stand"):
        above = PRIMITIVES[name]().identification.exit_tube.above
        for i, v in mins.items():
            assert v >= HANDOVER_MARGIN * above[i] - 1e-12
    # Land and Stand settle within ~2.4° of upright: Walk's tilt face must reach beyond it
    assert np.degrees(np.arccos(1.0 - mins[0])) > 2.4
    # every installed S (its main mode) admits what the others hand over: a file whose
    # faces sit inside those tubes would leave its primitive out of every plan
    for name in PRIMITIVES:
        region = PRIMITIVES[name]().identification.region
        main = region.members[0] if hasattr(region, "members") else region
        for i, v in handover_minimums(name):
            assert main.upper[i] >= v - 1e-12, (name, i)


@pytest.mark.slow
def test_roa_estimate_peels_when_asked_and_says_the_target_is_not_met(tmp_path, capsys):
    import json

    from mp_ompl.cli import main

    out = tmp_path / "stand"
    args = ["roa", "estimate", "stand", "--samples", "9", "--workers", "1", "--json"]
    code = main([*args, "--search", "peel", "--out", str(out)])
    summary = json.loads(capsys.readouterr().out)
    assert code == 1 and summary["meets_target"] is False  # 3 held-out runs certify nothing
    assert summary["soundness"]["trials"] <= 3
    settings = json.loads((out / "stand.json").read_text())["settings"]
    assert settings["search"] == "peel" and settings["floor_features"] == [0, 2, 3, 4]
    out = tmp_path / "land"
    args = ["roa", "estimate", "land", "--samples", "9", "--workers", "1", "--json"]
    main([*args, "--search", "peel", "--leg-fold", "--out", str(out)])
    capsys.readouterr()
    doc = json.loads((out / "land.json").read_text())
    assert doc["system_params"] == {"primitive": "land", "leg_fold": True}  # validate reruns it
    assert doc["feature_id"] == "a1.land.roa.v2" and doc["feature_names"][-1] == "foot_above_hip_m"
    assert doc["settings"]["floor_features"] == [0, 2, 3, 4, 5]


def test_a_relay_runs_in_order_before_the_switch():
    from loco.roa.scenarios import Situation

    with pytest.raises(OutOfRangeError, match=r"relay 'land' start_s=2.5 not in \[0, 2\] s"):
        Situation("x", "flat", "standing", lead="stand", relay=(("land", (), 2.5),), switch_s=2.0)
    with pytest.raises(OutOfRangeError, match=r"not in \(\) without a lead primitive"):
        Situation("x", "flat", "lying", relay=(("land", (), 0.5),), switch_s=2.0)
    relay = (("land", (), 1.0), ("lie", (), 0.5))
    with pytest.raises(OutOfRangeError, match=r"relay 'lie' start_s=0.5 not in \[1, 2\] s"):
        Situation("x", "flat", "standing", lead="stand", relay=relay, switch_s=2.0)


def test_roa_estimate_names_the_searches_it_offers(capsys):
    from mp_ompl.cli import main

    assert main(["roa", "estimate", "stand", "--search", "prim"]) == 2
    assert capsys.readouterr().err == "mp-ompl roa: error: search='prim' not in {grow, peel}\n"


def test_an_exit_tube_in_the_data_file_reaches_the_planner(tmp_path):
    """A tube written with the data file is loaded by the primitive, and the A1 graph's
    entry sets shrink S's faces by it (the C part is tested at the prediction)."""
    import dataclasses

    from control.graph import quadruped_graph
    from mp_ompl.identify import IdentifiedRoa
    from mp_ompl.tube import ExitTube

    walk_data = PRIMITIVES["walk"]().identification
    names = walk_data.feature_names
    # A trot: the joints run up to 5 rad/s faster than Walk's x* (whose joint speed is 0).
    tube = ExitTube(names, (0.0,) * 5, (0.0, 0.0, 0.0, 0.0, 5.0), 0.95, 100, seed=1)
    path = dataclasses.replace(walk_data, exit_tube=tube).save(tmp_path / "walk.json")
    walk_loaded = IdentifiedRoa.load(path)
    assert walk_loaded.exit_tube == tube
    # Stand without its tube, to check that a primitive without one yields S itself.
    stand_data = dataclasses.replace(PRIMITIVES["stand"]().identification, exit_tube=None)
    graph = quadruped_graph(
        "stand", {"h": 0.25}, identified={"walk": walk_loaded, "stand": stand_data}
    )
    stand = graph.primitives[graph.index("stand")]
    assert graph.primitives[graph.index("walk")].exit_tube == tube
    assert graph.has_exit_tubes
    i_walk, i_stand = graph.index("walk"), graph.index("stand")
    st = standing_state()
    x, xi = np.concatenate([st.q, st.v]), np.asarray(graph.goal_args)
    plain = graph.entry_set(i_stand, None).margins(x, xi)
    robust = graph.entry_set(i_stand, i_walk).margins(x, xi)
    # Stand's margins: C's first, then the box's 10 faces (lower faces, then upper).
    np.testing.assert_allclose(plain[:-10], robust[:-10])
    np.testing.assert_allclose(plain[-10:] - robust[-10:], tube.faces)
    assert graph.entry_set(i_stand, i_stand) is stand.safe_roa  # this Stand has no tube


@pytest.mark.slow
def test_walks_exit_tube_measured_in_the_simulator_holds_the_trots_swinging_legs(tmp_path, capsys):
    """Walk's x* has joint velocities 0 (W ignores them), but a trot swings its legs at
    several rad/s: the tube measured on fresh starts says so, which is what keeps the
    planner from handing a trotting robot to a set with a tight joint-speed face."""
    from mp_ompl.cli import main
    from mp_ompl.identify import IdentifiedRoa

    out = tmp_path / "walk.json"
    argv = ["roa", "validate", "walk", "--samples", "12", "--seed", "5", "--workers", "1"]
    assert main([*argv, "--tube-out", str(out), "--json"]) in (0, 1)
    doc = json.loads(capsys.readouterr().out)
    tube = IdentifiedRoa.load(out).exit_tube
    assert tube.to_dict() == doc["exit_tube"] and tube.n_runs >= 3
    i = tube.feature_names.index("joint_speed_radps")
    assert tube.above[i] > 8.0, tube  # rad/s above x*'s 0
    assert tube.below[i] == 0.0  # a norm cannot go below x*'s 0
    j = tube.feature_names.index("height_m")
    assert tube.above[j] < 0.03 and tube.below[j] < 0.03, tube  # Walk regulates h


@pytest.mark.slow
def test_validate_says_when_it_has_no_run_to_measure_a_tube_on(tmp_path, capsys):
    # Lie's S shrunk to 1 % of its size about its centres: no sampled start lies in it.
    import dataclasses

    from mp_ompl.cli import main

    lie = PRIMITIVES["lie"]().identification
    tiny = dataclasses.replace(lie, region=lie.region.scaled(0.01)).save(tmp_path / "tiny.json")
    out = tmp_path / "lie.json"
    argv = ["roa", "validate", "lie", "--data", str(tiny), "--samples", "4", "--seed", "5"]
    assert main([*argv, "--workers", "1", "--tube-out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err == (
        "mp-ompl roa: error: lie's exit tube unavailable: no run started in S and succeeded"
    )
    assert not out.exists()


@pytest.mark.slow
def test_roa_validate_records_the_leg_fold_for_the_tube_and_measures_s_over_its_own(tmp_path):
    """``--leg-fold`` on a five-feature file: the same runs, S read over its five features,
    and a tube with the fold appended (what Land's six-feature S reads of a prediction)."""
    from mp_ompl.cli import main
    from mp_ompl.identify import IdentifiedRoa

    args = ["roa", "validate", "stand", "--samples", "8", "--seed", "5", "--workers", "1"]
    tubes = {}
    for extra in ((), ("--leg-fold",)):
        out = tmp_path / f"stand{len(extra)}.json"
        main([*args, *extra, "--tube-out", str(out), "--out", str(tmp_path / f"t{len(extra)}")])
        tubes[extra] = IdentifiedRoa.load(out).exit_tube
    five, six = tubes[()], tubes[("--leg-fold",)]
    assert six.feature_names == (*five.feature_names, "foot_above_hip_m")
    assert six.n_runs == five.n_runs >= 1
    assert six.below[:5] == five.below and six.above[:5] == five.above
    # a standing robot's feet stay about 0.25 m under the hips: the fold moves by mm
    assert 0.0 <= six.above[5] < 0.02 and 0.0 <= six.below[5] < 0.02


def test_the_tubes_before_land_read_every_feature_of_its_set():
    """A prediction enters the next S through the producer's tube over that S's features
    (``ExitTube.restricted_to``). Land's six-feature S reads the leg fold: a tube without
    it makes Land's S ``Nowhere`` from that producer, and no path goes Stand → Land or
    Lie → Land. Walk's tube is over five features: Walk → Land is not planned."""
    land = PRIMITIVES["land"]().identification
    for name in ("stand", "lie", "land"):
        tube = PRIMITIVES[name]().identification.exit_tube
        restricted = tube.restricted_to(land.feature_names)
        assert restricted is not None, (name, tube.feature_names)
        # the fold moves by millimetres about a prediction at rest: Land's fold face
        # (-0.12 m upright) is not eaten by it
        assert restricted.above[-1] < 0.02 and restricted.below[-1] < 0.02, name

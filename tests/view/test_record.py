"""The replay document against the run it records: the robot where the simulator had it,
the kick where and when it acted, the switches, the S margins, and bad run folders."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from loco.view.record import REPLAY_FILE, RunFolderError, load_replay, read_run
from mp_ompl.errors import MalformedArrayError

FOOT_RADIUS_M = 0.02


@pytest.fixture(scope="module")
def replay(recorded_run) -> dict:
    folder, _ = recorded_run
    return json.loads((folder / REPLAY_FILE).read_text())


def test_run_writes_replay_and_frames_follow_the_log(recorded_run, replay):
    _, result = recorded_run
    log = result.log
    frames = replay["frames"]
    ticks = np.array(frames["tick"])
    assert np.all(np.diff(ticks) > 0) and ticks[0] == 0 and ticks[-1] == log.t_s.size - 1
    np.testing.assert_allclose(frames["t_s"], log.t_s[ticks], atol=1e-4)
    np.testing.assert_allclose(frames["base_pos_m"], log.q[ticks, :3], atol=1e-4)
    # At least 50 frames per second of motion.
    assert len(ticks) >= 50 * result.duration_s
    # Every switch has a frame at its tick, however short the primitive it ends.
    for e in result.events:
        if e["type"] == "switch":
            assert int(np.searchsorted(log.t_s, e["t_s"] - 1e-9)) in set(ticks.tolist())


def test_feet_in_contact_touch_the_ground(recorded_run, replay):
    """A foot the simulator reported in contact is drawn on the floor: its sphere's centre
    one radius above it (a wrong quaternion convention or joint order lifts or sinks it)."""
    names = [g["name"] for g in replay["scene"]["moving"]]
    feet = [names.index(f"{leg}_foot") for leg in ("FL", "FR", "RL", "RR")]
    geoms = np.array(replay["frames"]["geoms"])  # (F, n_moving, 12)
    contacts = np.array(replay["frames"]["contacts"], dtype=bool)
    z = geoms[:, feet, 2]
    assert contacts.sum() > 100
    np.testing.assert_allclose(z[contacts], FOOT_RADIUS_M, atol=0.006)
    # The trunk box's centre follows the logged base position to within its offset.
    trunk = names.index("trunk")
    dist = np.linalg.norm(geoms[:, trunk, :3] - np.array(replay["frames"]["base_pos_m"]), axis=1)
    assert dist.max() < 0.05


def test_kick_drawn_at_its_time_on_the_trunk(replay):
    (kick,) = [d for d in replay["disturbances"] if d["start_s"] < 2.2]
    assert kick["kind"] == "trunk_kick"
    assert kick["start_s"] == pytest.approx(2.0) and kick["end_s"] == pytest.approx(2.01)
    dt = replay["meta"]["dt_s"]
    impulse = np.array(kick["force_world_n"]) * (kick["end_s"] - kick["start_s"])
    np.testing.assert_allclose(impulse, kick["impulse_world_ns"], rtol=1e-3, atol=1e-3)
    t = np.array(replay["frames"]["t_s"])
    i = int(np.flatnonzero(np.isclose(t, 2.0, atol=dt / 2))[0])  # a frame at the onset
    point = np.array(replay["frames"]["disturbance_points_m"][i][0])
    names = [g["name"] for g in replay["scene"]["moving"]]
    trunk = np.array(replay["frames"]["geoms"][i][names.index("trunk")])
    half = np.array(replay["scene"]["moving"][names.index("trunk")]["size"])
    local = trunk[3:].reshape(3, 3).T @ (point - trunk[:3])
    assert np.all(np.abs(local) <= half), "the kick acts at the trunk's centre of mass"
    assert replay["frames"]["disturbance_n"][i] == pytest.approx(
        np.linalg.norm(kick["force_world_n"]), rel=1e-3
    )


def test_switches_and_certificates(recorded_run, replay):
    _, result = recorded_run
    switches = [e for e in result.events if e["type"] == "switch"]
    assert [s["primitive"] for s in replay["switches"]] == [s["primitive"] for s in switches]
    assert [s["primitive"] for s in replay["switches"]] == ["land", "stand", "land"]
    for s, e in zip(replay["switches"], switches, strict=True):
        assert s["reason"] == e["reason"]
        assert s["certified"] == e.get("certified")  # None ("unknown") when not logged
    segs = replay["timeline"]
    assert [s["primitive"] for s in segs] == ["land", "stand", "land"]
    assert segs[-1]["t1_s"] == pytest.approx(result.log.t_s[-1] + replay["meta"]["dt_s"])
    triggers = [r["trigger"] for r in replay["requests"]]
    assert triggers[0] == "start" and "tube" in triggers
    tube = replay["tube_checks"][0]
    assert tube["deviation"] > tube["bound"] > 0


def test_kick_takes_the_state_out_of_stands_s(replay):
    """Standing still before the kick, the state is inside Stand's S; the 0.6 kN kick
    pushes it out within a few tenths of a second (the executive's tube fired then)."""
    t = np.array(replay["frames"]["t_s"])
    inside = replay["s_margins"]["stand"]["inside"]
    before = [v for v, ti in zip(inside, t, strict=True) if 0.5 <= ti < 2.0]
    after = [v for v, ti in zip(inside, t, strict=True) if 2.0 <= ti < 2.3]
    assert before and all(v == 1 for v in before)
    assert 0 in after
    # Walk was never entered nor commanded: its arguments, hence its S, are unknown.
    assert set(replay["s_margins"]["walk"]["margin"]) == {None}


def test_certified_field_read_when_present(recorded_run, tmp_path):
    folder, _ = recorded_run
    copy = tmp_path / "run"
    shutil.copytree(folder, copy)
    (copy / REPLAY_FILE).unlink()
    lines = (copy / "events.jsonl").read_text().splitlines()
    out = []
    for line in lines:
        e = json.loads(line)
        if e["type"] == "switch":
            e["certified"] = e["primitive"] != "land" or e["t_s"] < 1.0
            e["kind"] = "planned"
        out.append(json.dumps(e))
    (copy / "events.jsonl").write_text("\n".join(out) + "\n")
    doc = json.loads(load_replay(copy))  # rebuilt from the experiment's name and seed
    assert [s["certified"] for s in doc["switches"]] == [True, True, False]
    assert {s["kind"] for s in doc["switches"]} == {"planned"}


def test_rebuilt_replay_matches_the_recorded_one(recorded_run, replay, tmp_path):
    """A folder without replay.json (an older run) is rebuilt from its experiment's name
    and seed: the same robot poses and kick (stones aside, nothing else differs)."""
    folder, _ = recorded_run
    copy = tmp_path / "run"
    shutil.copytree(folder, copy)
    (copy / REPLAY_FILE).unlink()
    doc = json.loads(load_replay(copy))
    assert doc["frames"]["geoms"] == replay["frames"]["geoms"]
    assert doc["disturbances"] == replay["disturbances"]
    assert doc["s_margins"] == replay["s_margins"]


def _partial(folder, tmp_path, drop=None):
    copy = tmp_path / "run"
    shutil.copytree(folder, copy)
    if drop:
        (copy / drop).unlink()
    return copy


def test_bad_folders(recorded_run, tmp_path):
    folder, _ = recorded_run
    with pytest.raises(RunFolderError, match="run folder"):
        read_run(tmp_path / "nope")
    with pytest.raises(RunFolderError, match=r"missing events\.jsonl"):
        read_run(_partial(folder, tmp_path, "events.jsonl"))


def test_corrupt_files(recorded_run, tmp_path):
    folder, _ = recorded_run
    copy = _partial(folder, tmp_path)
    raw = (copy / "log.npz").read_bytes()
    (copy / "log.npz").write_bytes(raw[: len(raw) // 2])  # a run killed while writing
    with pytest.raises(RunFolderError, match=r"log\.npz"):
        read_run(copy)
    (copy / "log.npz").write_bytes(b"not a zip archive")
    with pytest.raises(RunFolderError, match=r"log\.npz"):
        read_run(copy)
    with np.load(folder / "log.npz") as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["q"] = arrays["q"][:, :7]
    np.savez(copy / "log.npz", **arrays)
    with pytest.raises(MalformedArrayError, match=r"log.npz\['q'\].shape"):
        read_run(copy)
    shutil.copy(folder / "log.npz", copy / "log.npz")
    (copy / "events.jsonl").write_text('{"t_s": 0.0, "type": "switch"}\n{"t_s": 0.1, "ty\n')
    with pytest.raises(RunFolderError, match=r"events\.jsonl:2"):
        read_run(copy)

"""The campaign engine: seeds, backends agree, failures recorded, resume, bad input."""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
import pytest

from mp_ompl.campaign import read_campaign, run_campaign, stack_of, trial_seed, trial_seeds
from mp_ompl.campaign.store import parts_dir
from mp_ompl.errors import DuplicateNameError, MpOmplError, OutOfRangeError, UnknownNameError


def noisy_trial(params, seed):
    """A seeded trial with scalar and array outputs; index 3 of every 7 raises."""
    rng = np.random.default_rng(seed)
    if params["k"] % 7 == 3:
        raise ValueError(f"k={params['k']} is cursed")
    x = rng.normal(size=4) * params["scale"]
    return {"mean": float(x.mean()), "trace": np.cumsum(x), "count": 4, "ok": bool(x[0] > 0)}


def spin_trial(params, seed):
    """Busy-waits ``params['spin_s']`` seconds (a pure-Python loop the deadline interrupts)."""
    end = time.perf_counter() + params["spin_s"]
    n = 0
    while time.perf_counter() < end:
        n += 1
    return {"n": n > 0}


def ompl_trial(params, seed):
    """Three queries of one of OMPL's planners on ``chain`` with ``params['barred']`` barred
    from the first step, each seeded from the trial seed and the query's index (as the
    executive seeds its plan requests)."""
    from mp_ompl.ompl import plan
    from mp_ompl.problems import load_problem

    problem = load_problem("chain")
    graph = problem.graph.excluding_at_start([params["barred"]])
    results = [
        plan(graph, (0.0, 0.1), planner=params["planner"], seed=(seed * 1_000_003 + i) % 2**31)
        for i in range(3)
    ]
    return {
        "exact": sum(r.status == "exact" for r in results),
        "costs": [r.cost for r in results],
        "steps": [len(r.steps) for r in results],
        "path": "|".join("+".join(r.primitives) for r in results),
    }


def _ompl_params():
    return [
        {"planner": planner, "barred": barred}
        for planner in ("rrt", "kpiece", "est")
        for barred in ("rise", "settle")
    ]


def _params(n):
    return [{"k": i, "scale": 0.5 + 0.1 * i} for i in range(n)]


def _same(a: pd.DataFrame, b: pd.DataFrame) -> None:
    """Equal tables except wall time (arrays compared element-wise)."""
    a, b = a.drop(columns="wall_s"), b.drop(columns="wall_s")
    assert list(a.columns) == list(b.columns)
    assert list(a.dtypes) == list(b.dtypes)
    for col in a.columns:
        for u, v in zip(a[col], b[col], strict=True):
            if isinstance(u, np.ndarray):
                np.testing.assert_array_equal(u, v)
            elif u is None or (isinstance(u, float) and np.isnan(u)):
                assert v is None or (isinstance(v, float) and np.isnan(v))
            else:
                assert u == v, (col, u, v)


def test_trial_seed_is_a_function_of_campaign_seed_and_index_only():
    s = trial_seeds(11, 5)
    assert [trial_seed(11, i) for i in (4, 0, 2)] == [s[4], s[0], s[2]]
    assert len(set(s.tolist())) == 5 and all(0 <= v < 2**63 for v in s.tolist())
    assert trial_seed(12, 0) != trial_seed(11, 0)
    # The documented stream: the index-th spawned child of SeedSequence(seed).
    child = np.random.SeedSequence(11).spawn(3)[2]
    assert trial_seed(11, 2) == int(child.generate_state(1, np.uint64)[0]) & (2**63 - 1)


def test_serial_table_layout_and_failures_recorded():
    table = run_campaign(noisy_trial, _params(10), seed=5, progress=False)
    assert list(table.columns) == [
        "trial",
        "seed",
        "k",
        "scale",
        "count",
        "mean",
        "ok",
        "trace",
        "error",
        "wall_s",
    ]
    assert table["trial"].tolist() == list(range(10))
    assert table["seed"].tolist() == trial_seeds(5, 10).tolist()
    failed = table["error"].notna()
    assert table.loc[failed, "k"].tolist() == [3]
    assert table.loc[3, "error"].startswith("ValueError: k=3 is cursed (in noisy_trial, line ")
    assert table.loc[~failed, "mean"].notna().all() and np.isnan(table.loc[3, "mean"])
    # The outputs are the trial's, recomputed from the recorded seed.
    again = noisy_trial({"k": 4, "scale": 0.9}, int(table.loc[4, "seed"]))
    assert table.loc[4, "mean"] == again["mean"]
    np.testing.assert_array_equal(table.loc[4, "trace"], again["trace"])


def test_timeout_is_recorded_and_the_rest_finish():
    params = [{"spin_s": s} for s in (0.0, 5.0, 0.0)]
    t0 = time.perf_counter()
    table = run_campaign(spin_trial, params, seed=0, timeout_s=0.3, progress=False)
    assert time.perf_counter() - t0 < 2.0
    assert table["error"].isna().tolist() == [True, False, True]
    assert table.loc[1, "error"] == "TrialTimeout: exceeded 0.3 s"
    assert 0.25 < table.loc[1, "wall_s"] < 1.0


@pytest.fixture(scope="module")
def serial_reference():
    return run_campaign(noisy_trial, _params(12), seed=21, progress=False)


@pytest.mark.parametrize("workers", [1, 2])
def test_dask_matches_serial(serial_reference, workers, tmp_path):
    out = tmp_path / "t.parquet"
    table = run_campaign(
        noisy_trial,
        _params(12),
        seed=21,
        backend="dask",
        n_workers=workers,
        out_path=out,
        flush_every=5,
        progress=False,
    )
    _same(table, serial_reference)
    _same(read_campaign(out), serial_reference)
    assert not parts_dir(out).exists()
    # the final file says what wrote it: the code and every installed distribution
    stack = stack_of(out)
    assert stack["code"].startswith("mp-ompl ")
    assert stack["distributions"]["numpy"] == np.__version__
    assert "ompl" in stack["distributions"] and "dm-control" in stack["distributions"]


def test_a_local_cluster_leaves_port_8787_alone(serial_reference):
    # Dask's scheduler serves HTTP on :8787 even without a dashboard; with two campaigns
    # on one machine the second would warn "Port 8787 is already in use" (and take another).
    import socket
    import warnings

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as busy:
        try:
            busy.bind(("127.0.0.1", 8787))
            busy.listen()
        except OSError:
            pass  # already held by something else: the same situation
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            table = run_campaign(
                noisy_trial, _params(12), seed=21, backend="dask", n_workers=1, progress=False
            )
    _same(table, serial_reference)
    assert not [w for w in caught if "8787" in str(w.message)]


def profiled_trial(params, seed):
    """Busy for 0.3 s, then how many stack samples its worker's profiler holds."""
    from distributed import get_worker

    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 0.3:
        pass
    w = get_worker()
    held = w.profile_recent["count"] + sum(p["count"] for _, p in w.profile_history)
    return {"profile_samples": float(held)}


def test_local_workers_keep_no_profile_of_the_trials():
    # Dask's profiler samples each worker's stacks every 10 ms and keeps 1000 s of them,
    # which grows long-lived workers until Dask pauses them.
    table = run_campaign(
        profiled_trial, [{"k": 0}, {"k": 1}], seed=0, backend="dask", n_workers=1, progress=False
    )
    assert table["error"].isna().all()
    assert table["profile_samples"].tolist() == [0.0, 0.0]


def test_dask_timeout_on_a_worker(tmp_path):
    params = [{"spin_s": s} for s in (0.0, 5.0)]
    t0 = time.perf_counter()
    table = run_campaign(
        spin_trial, params, seed=0, backend="dask", n_workers=1, timeout_s=0.3, progress=False
    )
    assert time.perf_counter() - t0 < 15.0
    assert table["error"].tolist()[1] == "TrialTimeout: exceeded 0.3 s"
    assert table["error"].isna().tolist() == [True, False]


class _InterruptError(Exception):
    pass


def test_resume_after_interruption_gives_the_same_table(serial_reference, tmp_path, monkeypatch):
    out = tmp_path / "r.parquet"
    import mp_ompl.campaign.engine as engine

    real = engine.run_trial
    calls = {"n": 0}

    def dying(trial, index, seed, params, timeout_s):
        calls["n"] += 1
        if calls["n"] == 8:  # the driver dies mid-run (Ctrl-C, a lost node...)
            raise _InterruptError
        return real(trial, index, seed, params, timeout_s)

    monkeypatch.setattr(engine, "run_trial", dying)
    with pytest.raises(_InterruptError):
        run_campaign(noisy_trial, _params(12), seed=21, out_path=out, flush_every=3, progress=False)
    partial = read_campaign(out)  # the flushed parts plus the buffer flushed on the way out
    assert partial["trial"].tolist() == list(range(7))
    assert not out.exists()  # only parts: the final file is written at the end
    monkeypatch.setattr(engine, "run_trial", real)

    ran = []

    def counting(params, seed):
        ran.append(params["k"])
        return noisy_trial(params, seed)

    with pytest.raises(OutOfRangeError, match="out_path="):
        run_campaign(counting, _params(12), seed=21, out_path=out, progress=False)
    table = run_campaign(counting, _params(12), seed=21, out_path=out, resume=True, progress=False)
    assert ran == list(range(7, 12))
    _same(table, serial_reference)
    _same(read_campaign(out), serial_reference)
    # Resuming a finished campaign runs nothing; another seed is refused.
    ran.clear()
    run_campaign(counting, _params(12), seed=21, out_path=out, resume=True, progress=False)
    assert ran == []
    with pytest.raises(OutOfRangeError, match="stored seed of trial 0"):
        run_campaign(counting, _params(12), seed=22, out_path=out, resume=True, progress=False)
    changed = _params(12)
    changed[5]["scale"] = 9.0
    with pytest.raises(OutOfRangeError, match=r"stored 'scale' of trial 5=1\.0 not in \{9\.0\}"):
        run_campaign(counting, changed, seed=21, out_path=out, resume=True, progress=False)
    with pytest.raises(OutOfRangeError, match=r"stored trial=11 not in \[0, 11\)"):
        run_campaign(counting, _params(11), seed=21, out_path=out, resume=True, progress=False)
    assert ran == []


def test_bad_inputs_raise_named_errors(tmp_path):
    with pytest.raises(UnknownNameError, match="backend='ray' not in"):
        run_campaign(noisy_trial, _params(2), seed=0, backend="ray")
    with pytest.raises(OutOfRangeError, match="seed=-1 not in integers >= 0"):
        run_campaign(noisy_trial, _params(2), seed=-1)
    with pytest.raises(OutOfRangeError, match="n_trials=None"):
        run_campaign(noisy_trial, {"k": 1, "scale": 1.0}, seed=0)
    with pytest.raises(OutOfRangeError, match=r"^timeout_s=0\.0 not in \(0, inf\) s or None$"):
        run_campaign(noisy_trial, _params(2), seed=0, timeout_s=0.0)
    with pytest.raises(OutOfRangeError, match="n_workers=0"):
        run_campaign(noisy_trial, _params(2), seed=0, backend="dask", n_workers=0)
    with pytest.raises(DuplicateNameError, match="campaign column='seed'"):
        run_campaign(noisy_trial, [{"seed": 1}], seed=0)
    with pytest.raises(UnknownNameError, match=r"params\[1\] key='j'"):
        run_campaign(noisy_trial, [{"k": 1}, {"j": 2}], seed=0)
    with pytest.raises(OutOfRangeError, match=r"params\[0\]\['k'\]=.list"):
        run_campaign(noisy_trial, [{"k": [1, 2]}], seed=0)
    with pytest.raises(OutOfRangeError, match="resume=True"):
        run_campaign(noisy_trial, _params(2), seed=0, resume=True)
    for bad in (-1.0, float("nan"), float("inf"), True, "5"):
        with pytest.raises(OutOfRangeError, match=r"^flush_after_s=.* not in \[0, inf\) s$"):
            run_campaign(noisy_trial, _params(2), seed=0, flush_after_s=bad)
    for cls in (UnknownNameError, OutOfRangeError, DuplicateNameError):
        assert issubclass(cls, MpOmplError)


def test_bad_outputs_are_recorded_not_raised():
    def clash(params, seed):
        return {"k": 1.0}

    def matrix(params, seed):
        return {"m": np.zeros((2, 2))}

    table = run_campaign(clash, [{"k": 0}], seed=0, progress=False)
    assert "DuplicateNameError" in table.loc[0, "error"]
    table = run_campaign(matrix, [{"k": 0}], seed=0, progress=False)
    assert table.loc[0, "error"].startswith("MalformedArrayError: output 'm'=(2, 2)")


def test_ompl_planner_trials_rerun_in_another_order_give_the_same_rows():
    params = _ompl_params()
    table = run_campaign(ompl_trial, params, seed=4, progress=False)
    assert table["error"].isna().all() and (table["exact"] == 3).all()
    # rerun every trial alone, last first, with other OMPL queries in between
    for i in reversed(range(len(params))):
        ompl_trial(params[(i + 1) % len(params)], 12345)
        again = ompl_trial(params[i], int(table.loc[i, "seed"]))
        assert again["path"] == table.loc[i, "path"], i
        np.testing.assert_array_equal(again["costs"], table.loc[i, "costs"])
    # and on two Dask workers, each running its own share in its own order
    dask = run_campaign(ompl_trial, params, seed=4, backend="dask", n_workers=2, progress=False)
    _same(dask, table)


_KILLED_RUN = """
import os, signal, sys, time
from mp_ompl.campaign import run_campaign

def trial(params, seed):
    if params["k"] == 6:
        os.kill(os.getpid(), signal.SIGKILL)  # no finally, no atexit: a killed worker
    time.sleep(0.06)
    return {"k2": params["k"] ** 2}

run_campaign(trial, [{"k": k} for k in range(10)], seed=0, out_path=sys.argv[1],
             flush_every=50, flush_after_s=0.1, progress=False)
"""


def test_a_killed_campaign_keeps_what_finished_before_the_last_flush_interval(tmp_path):
    import signal
    import subprocess
    import sys

    out = tmp_path / "t.parquet"
    proc = subprocess.run(
        [sys.executable, "-c", _KILLED_RUN, str(out)], capture_output=True, timeout=120
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()[-500:]
    assert not out.exists()
    kept = read_campaign(out)
    # 6 trials of 0.06 s finished; parts are due every 0.1 s, so at most the last 0.1 s
    # (and the trial that ended it) of them can be lost: far fewer than flush_every.
    assert kept["trial"].tolist() == list(range(len(kept)))
    assert 4 <= len(kept) <= 6
    assert kept["k2"].tolist() == [k * k for k in range(len(kept))]


def test_a_small_try_keeps_indices_and_seeds_and_the_full_run_adds_the_rest(
    serial_reference, tmp_path
):
    out = tmp_path / "t.parquet"
    small = run_campaign(
        noisy_trial, _params(12), seed=21, out_path=out, trials=[9, 3, 5], progress=False
    )
    assert small["trial"].tolist() == [3, 5, 9]
    _same(small, serial_reference.iloc[[3, 5, 9]].reset_index(drop=True))
    full = run_campaign(
        noisy_trial, _params(12), seed=21, out_path=out, resume=True, progress=False
    )
    _same(full, serial_reference)
    for bad, message in (
        ([12], r"trials\[0\]=12 not in integers in \[0, 12\)"),
        ([1, 1], r"trials\[1\]=1 not in indices not listed before"),
        ([True], r"trials\[0\]=True"),
    ):
        with pytest.raises(OutOfRangeError, match=message):
            run_campaign(noisy_trial, _params(12), seed=21, trials=bad, progress=False)

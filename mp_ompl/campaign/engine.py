"""Run N seeded trials of a user function, serially or on a Dask cluster, into one table.

A trial is ``trial(params, seed) -> {name: value}``: a function importable by name (Dask
pickles it by reference) that builds whatever it needs (a simulator, a controller) from its
scalar parameters and its seed. Its seed is :func:`~mp_ompl.campaign.seeds.trial_seed` of the
campaign seed and its index, so the table does not depend on the backend, the number of
workers or the order trials finish in.
"""

from __future__ import annotations

import math
import os
import sys
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from mp_ompl.campaign import store
from mp_ompl.campaign.seeds import check_campaign_seed, trial_seed
from mp_ompl.campaign.timeout import Deadline, TrialTimeout
from mp_ompl.errors import (
    DuplicateNameError,
    MalformedArrayError,
    OutOfRangeError,
    SolverError,
    UnknownNameError,
)

#: A trial's parameter or scalar output.
Scalar = bool | int | float | str | None
#: ``trial(params, seed) -> outputs``; outputs are scalars or 1-D float sequences.
TrialFn = Callable[[Mapping[str, Scalar], int], Mapping[str, Any]]

BACKENDS = ("serial", "dask")
#: Environment of worker processes: one thread each (BLAS/OpenMP pools would oversubscribe).
WORKER_ENV = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
}


def _check_scalar_param(i: int, key: object, value: object) -> None:
    if not isinstance(key, str) or not key:
        raise OutOfRangeError(f"params[{i}] key", key, "non-empty strings")
    if key in store.RESERVED:
        raise DuplicateNameError("campaign column", key)
    if not isinstance(value, bool | int | float | str | np.integer | np.floating):
        raise OutOfRangeError(
            f"params[{i}][{key!r}]", type(value).__name__, "bool, int, float, str"
        )


def _normalise_params(
    params: Mapping[str, Scalar] | Sequence[Mapping[str, Scalar]], n_trials: int | None
) -> list[dict[str, Scalar]]:
    if isinstance(params, Mapping):
        if n_trials is None:
            raise OutOfRangeError("n_trials", None, "an int >= 0 when params is one mapping")
        rows = [dict(params)] * _check_count(n_trials)
    else:
        rows = [dict(p) for p in params]
        if n_trials is not None and n_trials != len(rows):
            raise OutOfRangeError("n_trials", n_trials, f"{{None, len(params)={len(rows)}}}")
    keys = list(rows[0]) if rows else []
    for i, row in enumerate(rows):
        if set(row) != set(keys):
            extra = sorted(set(row) ^ set(keys))[0]
            raise UnknownNameError(f"params[{i}] key", extra, keys)
        for k, v in row.items():
            _check_scalar_param(i, k, v)
    # Python scalars only: the table's columns must not depend on NumPy scalar types.
    return [{k: (v.item() if isinstance(v, np.generic) else v) for k, v in r.items()} for r in rows]


def _check_count(n: object) -> int:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or int(n) < 0:
        raise OutOfRangeError("n_trials", n, "integers >= 0")
    return int(n)


def _clean_value(name: str, value: Any) -> Any:
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    arr = np.asarray(value)
    if arr.ndim == 1 and arr.dtype.kind in "biuf":
        return arr.astype(float).tolist()
    raise MalformedArrayError(
        f"output {name!r}", getattr(arr, "shape", type(value)), "a scalar or 1-D numbers"
    )


def run_trial(
    trial: TrialFn,
    index: int,
    seed: int,
    params: Mapping[str, Scalar],
    timeout_s: float | None,
) -> dict[str, Any]:
    """One record: index, seed, params, outputs, error text (None when it worked), wall time.

    Never raises for the trial's own failures (an exception, a timeout, bad outputs): they
    become the record's ``error``; its outputs are then missing.
    """
    record: dict[str, Any] = {store.TRIAL: index, store.SEED: seed, **params}
    start = time.perf_counter()
    error = None
    outputs: dict[str, Any] = {}
    try:
        with Deadline(timeout_s):
            raw = trial(params, seed)
        if not isinstance(raw, Mapping):
            raise MalformedArrayError("trial output", type(raw).__name__, "a mapping name -> value")
        for key, value in raw.items():
            if not isinstance(key, str) or key in record or key in store.RESERVED:
                raise DuplicateNameError("trial output (inputs and reserved columns)", str(key))
            outputs[key] = _clean_value(key, value)
    except TrialTimeout:
        outputs = {}
        error = f"TrialTimeout: exceeded {timeout_s:g} s"
    except Exception as e:  # a trial's failure is data, not a crash of the campaign
        outputs = {}
        last = traceback.extract_tb(e.__traceback__)[-1:]
        # The function and line, not the file: a function Dask pickled by value has none.
        where = f" (in {last[0].name}, line {last[0].lineno})" if last else ""
        error = f"{type(e).__name__}: {e}{where}"
    record.update(outputs)
    record[store.ERROR] = error
    record[store.WALL] = time.perf_counter() - start
    return record


def _check_stored(
    old: Any, rows: list[dict[str, Scalar]], input_names: list[str], seed: int
) -> None:
    """A resumed table must be this campaign's: same seeds, same inputs (raises otherwise)."""
    missing = [c for c in input_names if c not in old.column_names]
    if missing:
        raise UnknownNameError("stored input column", missing[0], old.column_names)
    stored = old.select([store.TRIAL, store.SEED, *input_names]).to_pylist()
    for rec in stored:
        i = int(rec[store.TRIAL])
        if rec[store.SEED] != trial_seed(seed, i):
            want = trial_seed(seed, i)
            raise OutOfRangeError(
                f"stored seed of trial {i}", rec[store.SEED], f"{{{want}}} (seed={seed})"
            )
        if i >= len(rows):
            raise OutOfRangeError("stored trial", i, f"[0, {len(rows)}) (the campaign's trials)")
        for name in input_names:
            if rec[name] != rows[i][name]:
                raise OutOfRangeError(
                    f"stored {name!r} of trial {i}",
                    rec[name],
                    f"{{{rows[i][name]!r}}} (this run's)",
                )


def _default_progress() -> bool:
    return sys.stderr.isatty()


def run_campaign(
    trial: TrialFn,
    params: Mapping[str, Scalar] | Sequence[Mapping[str, Scalar]],
    *,
    seed: int,
    n_trials: int | None = None,
    backend: str = "serial",
    n_workers: int | None = None,
    scheduler_address: str | None = None,
    timeout_s: float | None = None,
    out_path: str | os.PathLike[str] | None = None,
    resume: bool = False,
    trials: Sequence[int] | None = None,
    flush_every: int = 50,
    flush_after_s: float = 30.0,
    progress: bool | None = None,
    description: str = "trials",
) -> pd.DataFrame:
    """Run trials 0 .. N-1 and return their table (also written to ``out_path``).

    Args:
        trial: ``trial(params, seed) -> {name: scalar or 1-D numbers}``, importable by name
            for the Dask backend (a module-level function).
        params: one mapping for every trial (then give ``n_trials``) or one per trial; the
            values are scalars (bool, int, float, str) and become the table's input columns.
        seed: the campaign seed (int >= 0); trial i gets ``trial_seed(seed, i)``.
        backend: ``"serial"`` (in this process) or ``"dask"``.
        n_workers: Dask LocalCluster worker processes (default: one per core); ignored
            with ``scheduler_address``.
        scheduler_address: an existing Dask scheduler (``tcp://host:8786``).
        timeout_s: per-trial deadline (s, > 0); an overrunning trial is recorded as failed.
        out_path: the Parquet file; the results that finished are flushed next to it as
            a part once ``flush_every`` of them wait or ``flush_after_s`` (s of wall time)
            have passed since the last part, checked as each result arrives, and the
            parts are merged at the end. A killed run loses only what was waiting.
        resume: with ``out_path``: skip the trials already recorded there (their seeds must
            match this campaign's), run the rest, merge.
        trials: run only these trial indices (each in [0, N), keeping its index and
            seed), to try a campaign small; None: every trial. A later run with ``resume``
            and without ``trials`` adds the others to the same table.
        progress: a tqdm bar on stderr (default: when stderr is a terminal).

    Returns:
        The table sorted by trial: ``trial, seed, <params>, <outputs, sorted>, error,
        wall_s`` (``error`` None for a trial that worked).

    Raises:
        UnknownNameError: an unknown backend, or params whose keys differ between trials.
        OutOfRangeError: a bad seed, count, timeout, worker count, flush size, flush
            interval or trial index; an existing
            ``out_path`` without ``resume``; a stored trial whose seed disagrees.
        DuplicateNameError: a parameter named like a reserved column.
        SolverError: Dask could not start or reach the cluster.
    """
    seed = check_campaign_seed(seed)
    if backend not in BACKENDS:
        raise UnknownNameError("backend", backend, BACKENDS)
    rows = _normalise_params(params, n_trials)
    input_names = list(rows[0]) if rows else []
    if timeout_s is not None and not (math.isfinite(timeout_s) and timeout_s > 0):
        raise OutOfRangeError("timeout_s", timeout_s, "(0, inf) s or None")
    if isinstance(flush_every, bool) or not isinstance(flush_every, int) or flush_every < 1:
        raise OutOfRangeError("flush_every", flush_every, "integers >= 1")
    if isinstance(flush_after_s, bool) or not (
        isinstance(flush_after_s, int | float) and 0.0 <= flush_after_s < math.inf
    ):
        raise OutOfRangeError("flush_after_s", flush_after_s, "[0, inf) s")
    if n_workers is not None and (
        isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1
    ):
        raise OutOfRangeError("n_workers", n_workers, "integers >= 1 or None")
    path = None if out_path is None else Path(out_path)
    if resume and path is None:
        raise OutOfRangeError("resume", resume, "{False} without out_path")
    done: list = []
    done_idx: set[int] = set()
    if path is not None:
        existing = store.read_tables(path)
        if existing and not resume:
            raise OutOfRangeError("out_path", str(path), "a new file (or resume=True)")
        if existing:
            old = store.merge(existing, input_names)
            _check_stored(old, rows, input_names, seed)
            done_idx.update(int(i) for i in old.column(store.TRIAL).to_pylist())
            done.append(old)
    wanted = range(len(rows)) if trials is None else _check_trials(trials, len(rows))
    todo = [i for i in wanted if i not in done_idx]
    show = _default_progress() if progress is None else progress

    from tqdm.auto import tqdm

    bar = tqdm(
        total=len(wanted), initial=len(wanted) - len(todo), desc=description, disable=not show
    )
    buffer: list[dict[str, Any]] = []
    fresh: list[dict[str, Any]] = []  # everything this run produced when there is no file
    last_flush = [time.monotonic()]

    def collect(record: dict[str, Any]) -> None:
        bar.update(1)
        if path is None:
            fresh.append(record)
            return
        buffer.append(record)
        now = time.monotonic()
        if len(buffer) >= flush_every or now - last_flush[0] >= flush_after_s:
            store.write_part(path, buffer, input_names)
            buffer.clear()
            last_flush[0] = now

    jobs = [(i, trial_seed(seed, i), rows[i]) for i in todo]
    try:
        if backend == "serial":
            for i, s, p in jobs:
                collect(run_trial(trial, i, s, p, timeout_s))
        else:
            _run_dask(trial, jobs, timeout_s, n_workers, scheduler_address, collect)
    finally:
        bar.close()
        if path is not None and buffer:
            store.write_part(path, buffer, input_names)
            buffer.clear()
    if path is None:
        tables = [*done, store.records_to_table(fresh)] if fresh else done
        return store.to_frame(store.merge(tables, input_names))
    merged = store.merge(store.read_tables(path), input_names)
    store.write_final(path, merged)
    return store.to_frame(merged)


def _check_trials(trials: Sequence[int], n: int) -> list[int]:
    """The trial indices to run, sorted (raises on a non-int, repeated or out-of-range one)."""
    out: set[int] = set()
    for i, t in enumerate(trials):
        if isinstance(t, bool) or not isinstance(t, int | np.integer) or not 0 <= int(t) < n:
            raise OutOfRangeError(f"trials[{i}]", t, f"integers in [0, {n})")
        if int(t) in out:
            raise OutOfRangeError(f"trials[{i}]", t, "indices not listed before")
        out.add(int(t))
    return sorted(out)


def _run_dask(
    trial: TrialFn,
    jobs: list[tuple[int, int, dict[str, Scalar]]],
    timeout_s: float | None,
    n_workers: int | None,
    scheduler_address: str | None,
    collect: Callable[[dict[str, Any]], None],
) -> None:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError as e:  # pragma: no cover - distributed is a dependency
        raise SolverError("dask", f"distributed is not importable: {e}") from e
    import dask

    cluster = None
    try:
        if scheduler_address is None:
            # Workers sample their threads' stacks every 10 ms for the dashboard and keep
            # 1000 s of those trees, which grows a long-lived worker, none of it ours (we
            # serve no dashboard). Workers read the config when they start.
            with dask.config.set({"distributed.worker.profile.enabled": False}):
                cluster = LocalCluster(
                    n_workers=n_workers or os.cpu_count() or 1,
                    threads_per_worker=1,
                    processes=True,
                    # The scheduler's HTTP server binds even without a dashboard, to :8787
                    # by default; a free local port keeps concurrent campaigns from colliding.
                    dashboard_address="127.0.0.1:0",
                    scheduler_kwargs={"dashboard": False},
                    env=WORKER_ENV,
                )
            client = Client(cluster)
        else:
            client = Client(scheduler_address, timeout=30)
    except (OSError, TimeoutError, ValueError) as e:
        if cluster is not None:
            cluster.close()
        raise SolverError("dask", f"cannot start or reach the cluster: {e}") from e
    try:
        # A bounded window of futures keeps the scheduler's memory flat on long campaigns.
        n_slots = max(1, 4 * len(client.nthreads()))
        pending = iter(jobs)
        by_future: dict[Any, tuple[int, int, dict[str, Scalar]]] = {}

        def submit(job: tuple[int, int, dict[str, Scalar]]) -> Any:
            i, s, p = job
            fut = client.submit(run_trial, trial, i, s, p, timeout_s, pure=False, retries=0)
            by_future[fut] = job
            return fut

        queue = as_completed([submit(j) for _, j in zip(range(n_slots), pending, strict=False)])
        for fut in queue:
            i, s, p = by_future.pop(fut)
            try:
                record = fut.result()
            except Exception as e:  # the worker died (segfault, OOM): record it, go on
                record = {store.TRIAL: i, store.SEED: s, **p}
                record[store.ERROR] = f"worker lost: {type(e).__name__}: {e}"
                record[store.WALL] = float("nan")
            collect(record)
            nxt = next(pending, None)
            if nxt is not None:
                queue.add(submit(nxt))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

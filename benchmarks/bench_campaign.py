"""Throughput of the campaign engine: CPU-bound trials on 1 and 2 Dask worker processes.

Run: ``PYTHONPATH=. .venv/bin/python benchmarks/bench_campaign.py [--trials N] [--work-s S]
[--repeats R]``. Each trial is a pure-Python loop of about ``--work-s`` seconds (it holds
the GIL, like OMPL and most simulators' Python glue, so only processes run it in
parallel). The clusters are started before the clock starts: the figures are campaign
throughput, trials per second, best of ``--repeats`` (the machine is shared). It also
checks that the toy identification campaign gives the same table on 2 workers as
in-process.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from mp_ompl.campaign import WORKER_ENV, run_campaign
from mp_ompl.identify.estimate import run_identification_campaign
from mp_ompl.identify.toy import FACTORY


def spin(params, seed):
    """CPU-bound: a seeded random walk in pure Python for ``params['n']`` steps."""
    rng = np.random.default_rng(seed)
    x, a = 0.0, float(rng.uniform(0.1, 0.9))
    for i in range(params["n"]):
        x = a * x + (i % 7) * 1e-3
    return {"x": x}


def calibrate(work_s: float) -> int:
    n = 200_000
    t = time.perf_counter()
    spin({"n": n}, 0)
    per = (time.perf_counter() - t) / n
    return max(1000, int(work_s / per))


def throughput(
    n_workers: int, n_trials: int, n_steps: int, repeats: int
) -> tuple[float, float, float]:
    """(trials per second, wall seconds, parallelism), best of ``repeats``, cluster start
    excluded; parallelism = the trials' summed wall time / the campaign's (ideal: workers)."""
    from distributed import LocalCluster

    best, par = float("inf"), 0.0
    with LocalCluster(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        env=WORKER_ENV,
    ) as cluster:
        for r in range(repeats):
            t = time.perf_counter()
            table = run_campaign(
                spin,
                {"n": n_steps},
                n_trials=n_trials,
                seed=r,
                backend="dask",
                scheduler_address=cluster.scheduler_address,
                progress=False,
            )
            wall = time.perf_counter() - t
            if wall < best:
                best, par = wall, float(table["wall_s"].sum()) / wall
            if table["error"].notna().any():
                raise RuntimeError(table["error"].dropna().iloc[0])
    return n_trials / best, best, par


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=24)
    parser.add_argument("--work-s", type=float, default=0.25)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    n_steps = calibrate(args.work_s)
    t = time.perf_counter()
    run_campaign(spin, {"n": n_steps}, n_trials=args.trials, seed=0, progress=False)
    serial = args.trials / (time.perf_counter() - t)
    print(
        f"in-process (serial)   {serial:6.2f} trials/s  ({args.trials} trials of ~{args.work_s} s)"
    )
    rates = {}
    for k in (1, 2):
        rates[k], wall, par = throughput(k, args.trials, n_steps, args.repeats)
        print(f"dask, {k} worker(s)     {rates[k]:6.2f} trials/s  ", end="")
        print(f"({wall:.2f} s, parallelism {par:.2f})")
    print(f"speed-up 2 vs 1 worker  {rates[2] / rates[1]:.2f}x (target >= 1.7x)")
    load = os.getloadavg()
    cores = os.cpu_count()
    print(f"load average (1, 5, 15 min) {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}, {cores} cores")

    # Same seeds, same table: the identification trial on 2 workers and in-process.
    a = run_identification_campaign(FACTORY, {}, n_samples=40, seed=3, progress=False)
    b = run_identification_campaign(
        FACTORY, {}, n_samples=40, seed=3, backend="dask", n_workers=2, progress=False
    )
    # NaN-aware: the tube columns hold NaN where a run ended before a grid time.
    same = all(
        np.array_equal(np.asarray(u, dtype=float), np.asarray(v, dtype=float), equal_nan=True)
        if isinstance(u, np.ndarray)
        else (u == v or (u != u and v != v))
        for c in a.columns
        if c != "wall_s"
        for u, v in zip(a[c], b[c], strict=True)
    )
    print(f"toy identification table, dask 2 workers == in-process: {same}")


if __name__ == "__main__":
    main()

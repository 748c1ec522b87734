"""Memory of campaign workers over a real campaign: does a worker grow with its trials?

Run: ``PYTHONPATH=. .venv/bin/python benchmarks/bench_campaign_memory.py [--campaign
kick-walk] [--trials-per-cell 2] [--workers 2]``. It runs the campaign's ``mpg`` trials
through the engine's own LocalCluster (what ``mp-ompl campaign`` does), samples the
resident memory of every worker process every 2 s, and prints, per worker, the RSS after
its first trials, at the end, and the growth per trial (a least-squares slope over the
second half of the run: the first trials import and build what every trial shares).
"""

from __future__ import annotations

import argparse
import os
import threading
import time

import numpy as np
import psutil


def sample_workers(stop: threading.Event, out: dict[int, list[tuple[float, float]]]) -> None:
    """RSS (MB) of each descendant process of this one, every 2 s, until ``stop``."""
    me, t0 = psutil.Process(os.getpid()), time.perf_counter()
    while not stop.wait(2.0):
        for child in me.children(recursive=True):
            try:
                rss = child.memory_info().rss / 2**20
            except psutil.Error:
                continue
            out.setdefault(child.pid, []).append((time.perf_counter() - t0, rss))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--campaign", default="kick-walk")
    ap.add_argument("--trials-per-cell", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()

    from loco.campaigns.definitions import campaign
    from loco.campaigns.trial import campaign_trial
    from mp_ompl.campaign import run_campaign

    spec = campaign(args.campaign)
    params = spec.trial_params(args.trials_per_cell)
    samples: dict[int, list[tuple[float, float]]] = {}
    stop = threading.Event()
    sampler = threading.Thread(target=sample_workers, args=(stop, samples), daemon=True)
    sampler.start()
    t0 = time.perf_counter()
    table = run_campaign(
        campaign_trial, params, seed=0, backend="dask", n_workers=args.workers, progress=True
    )
    wall = time.perf_counter() - t0
    stop.set()
    sampler.join()
    per_worker = len(table) / args.workers
    ok = int(table["success"].sum())
    print(f"{spec.name}: {len(table)} trials, {ok} succeeded, {wall:.0f} s")
    print("process | RSS at 10 % (MB) | at the end | max | growth (MB per trial, 2nd half)")
    for pid, rows in sorted(samples.items()):
        t, rss = (np.array(c) for c in zip(*rows, strict=True))
        if t[-1] - t[0] < 0.5 * wall:
            continue  # the nanny's short-lived helpers, not a worker
        half = t >= 0.5 * t[-1]
        slope_per_s = np.polyfit(t[half], rss[half], 1)[0] if half.sum() > 2 else float("nan")
        per_trial = slope_per_s * wall / per_worker
        at10 = rss[np.searchsorted(t, 0.1 * t[-1])]
        print(f"{pid:7d} | {at10:16.0f} | {rss[-1]:10.0f} | {rss.max():3.0f} | {per_trial:.2f}")


if __name__ == "__main__":
    main()

"""The browser replay's costs: writing it during a run, its size, and in headless Chromium
the page's load time and its frame rate while scrubbing.

Runs an experiment (lockstep, ``--out`` into a temporary folder) with the replay writer
timed (wall and process CPU time; the run's own wall and CPU time beside it), then serves
the folder on 127.0.0.1 and opens it in headless Chromium: the load time (navigation to
the page's ``ready`` flag: replay fetched, parsed, first frame drawn), then ``--scrub``
frames moved one per animation frame as a dragged slider does (requestAnimationFrame
timing inside the page), repeated ``--repeats`` times. Prints one JSON object.

    python benchmarks/bench_view.py [--experiment kick-stand] [--seed 1] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

import loco.view.record as record
from loco.run import run_experiment
from loco.view.browser import Browser, find_chromium
from loco.view.server import ReplayServer


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default="kick-stand")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--scrub", type=int, default=150, help="frames per scrub measurement")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()

    timing: dict[str, float] = {}
    original = record.write_replay

    def timed_write_replay(*a, **k):
        w, c = time.perf_counter(), time.process_time()
        try:
            return original(*a, **k)
        finally:
            timing["wall_s"] = time.perf_counter() - w
            timing["cpu_s"] = time.process_time() - c

    record.write_replay = timed_write_replay
    out: dict[str, object] = {"experiment": args.experiment, "seed": args.seed}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "run"
        w, c = time.perf_counter(), time.process_time()
        result = run_experiment(args.experiment, args.seed, mode="lockstep", out_dir=folder)
        run_wall, run_cpu = time.perf_counter() - w, time.process_time() - c
        replay = folder / record.REPLAY_FILE
        out |= {
            "sim_s": result.duration_s,
            "run_wall_s": run_wall,
            "run_cpu_s": run_cpu,
            "replay_write_wall_s": timing["wall_s"],
            "replay_write_cpu_s": timing["cpu_s"],
            "replay_share_of_run_wall": timing["wall_s"] / run_wall,
            "replay_share_of_run_cpu": timing["cpu_s"] / run_cpu,
            "replay_mb": replay.stat().st_size / 1e6,
            "loadavg": os.getloadavg()[0],
        }
        if find_chromium() is None:
            out["browser"] = "no chromium on PATH: browser figures skipped"
        else:
            with ReplayServer(record.load_replay(folder), 0) as server, Browser() as b:
                loads, fps, render_ms = [], [], []
                for _ in range(args.repeats):
                    t0 = time.perf_counter()
                    b.open(server.url)
                    b.wait_for("window.replayState && window.replayState.ready", 10)
                    loads.append(time.perf_counter() - t0)
                    r = b.evaluate(f"replayState.benchmarkScrub({args.scrub}, 3)")
                    fps.append(r["fps"])
                    render_ms.append(r["render_ms_median"])
                out |= {
                    "page_load_s": loads,
                    "scrub_fps": fps,
                    "scrub_fps_median": statistics.median(fps),
                    "render_ms_median": render_ms,
                    "frames": b.evaluate("replayState.nFrames"),
                    "loadavg_after": os.getloadavg()[0],
                }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()

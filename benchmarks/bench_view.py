"""The browser replay's costs: writing it during a run, its size, and in headless Chromium
the page's load time and its frame rate while scrubbing.

Runs an experiment (lockstep, ``--out`` into a temporary folder) with the replay writer
timed (wall and process CPU time; the run's own wall and CPU time beside it), then serves
the folder on 127.0.0.1 and opens it in headless Chromium: the load time (navigation to
the page's ``ready`` flag: replay fetched, parsed, first frame drawn), then ``--scrub``
frames moved one per animation frame as a dragged slider does (requestAnimationFrame
timing inside the page), repeated ``--repeats`` times, with the CPU time all of Chromium's
processes spent per scrubbed frame (the frame rate depends on what else the machine runs;
the CPU time per frame much less). Prints one JSON object.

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


def tree_cpu_s(root_pid: int) -> float:
    """CPU time (user + system, s) of a process and all its descendants (Linux /proc)."""
    children: dict[int, list[int]] = {}
    stats: dict[int, list[str]] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        pid = int(entry)
        stats[pid] = fields
        children.setdefault(int(fields[1]), []).append(pid)
    total, todo = 0, [root_pid]
    while todo:
        pid = todo.pop()
        if pid in stats:
            total += int(stats[pid][11]) + int(stats[pid][12])  # utime, stime (ticks)
        todo.extend(children.get(pid, []))
    return total / os.sysconf("SC_CLK_TCK")


def browser_figures(folder: Path, args) -> dict[str, object]:
    """Page load and scrub figures of the replay of ``folder`` in headless Chromium."""
    if find_chromium() is None:
        return {"browser": "no chromium on PATH: browser figures skipped"}
    with ReplayServer(record.load_replay(folder), 0) as server, Browser() as b:
        loads, fps, render_ms, cpu_ms = [], [], [], []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            b.open(server.url)
            b.wait_for("window.replayState && window.replayState.ready", 10)
            loads.append(time.perf_counter() - t0)
            c0 = tree_cpu_s(b._proc.pid)
            r = b.evaluate(f"replayState.benchmarkScrub({args.scrub}, 3)")
            cpu_ms.append((tree_cpu_s(b._proc.pid) - c0) / args.scrub * 1e3)
            fps.append(r["fps"])
            render_ms.append(r["render_ms_median"])
        return {
            "page_load_s": loads,
            "scrub_fps": fps,
            "scrub_fps_median": statistics.median(fps),
            "render_ms_median": render_ms,
            # All of Chromium's processes, per scrubbed frame: the load-independent cost;
            # 1000 / it is the frame rate one free core would give.
            "browser_cpu_ms_per_frame": cpu_ms,
            "frames": b.evaluate("replayState.nFrames"),
            "loadavg_after": os.getloadavg()[0],
        }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default="kick-stand")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--scrub", type=int, default=150, help="frames per scrub measurement")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--folder", default=None, help="browser figures only, of this run folder")
    args = ap.parse_args()
    if args.folder:
        print(json.dumps(browser_figures(Path(args.folder), args), indent=1))
        return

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
        out |= browser_figures(folder, args)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()

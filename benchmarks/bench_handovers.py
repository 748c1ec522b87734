"""Planned hand-overs against the robot: paths executed step by step (not a test).

The executive normally replans every second and whenever the robot leaves the tube about
its prediction, so a multi-step path rarely reaches its second step. Here periodic and
tube replanning are off (``replan_period_s`` 1 h, ``tube_scale`` 1e9): the first plan runs
step by step, and a new one is asked for only where the executive must (no path, a next
step whose S does not hold the measured state, a fallback). At the end of each step's
Δt the executive tests the *measured* state against the next primitive's S; a hand-over
is

- on time: the next S holds the robot when the step's Δt is up;
- late: it does not, and the robot enters it later while the step keeps running;
- missed: it never does (a new plan or a fallback takes over).

Per experiment it prints those counts, success and falls, writes ``handovers.png`` (a bar
per experiment) and one JSON line per run.

    PYTHONPATH=. python benchmarks/bench_handovers.py --seeds 10 --out /tmp/handovers
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from tqdm import tqdm

#: Experiments whose first plan has more than one step (from lying, airborne, kicked).
DEFAULT_EXPERIMENTS = ("nominal", "ledge", "kick-stand")


def handovers(events: list[dict]) -> dict[str, int]:
    """Count on-time, late and missed hand-overs in an executive's event log."""
    counts = {"on_time": 0, "late": 0, "missed": 0}
    waiting = False
    for e in events:
        if e["type"] == "next_not_in_S":
            waiting = True
        elif e["type"] == "switch" and e.get("reason") == "step done":
            counts["late" if waiting else "on_time"] += 1
            waiting = False
        elif e["type"] == "switch" and waiting:
            counts["missed"] += 1  # a new plan or a fallback took over
            waiting = False
    counts["missed"] += int(waiting)
    return counts


def _run(job: tuple[str, int]) -> dict:
    from loco.executive import ExecutiveConfig
    from loco.run import run_experiment

    name, seed = job
    config = ExecutiveConfig(replan_period_s=3600.0, tube_scale=1e9)
    r = run_experiment(name, seed, None, "lockstep", config=config, progress=False)
    first = next((e for e in r.events if e["type"] == "result" and e["primitives"]), None)
    return {
        "experiment": name,
        "seed": seed,
        "success": bool(r.success),
        "fell": bool(r.fell),
        "replans": int(r.replans),
        "first_plan": None if first is None else first["primitives"],
        "timeline": [e["primitive"] for e in r.timeline],
        **handovers(r.events),
    }


def _figure(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.2))
    names = list(dict.fromkeys(r["experiment"] for r in rows))
    bottom = [0] * len(names)
    for key, colour in (("on_time", "tab:green"), ("late", "tab:orange"), ("missed", "tab:red")):
        heights = [sum(r[key] for r in rows if r["experiment"] == n) for n in names]
        ax.bar(names, heights, bottom=bottom, color=colour, label=key.replace("_", " "))
        bottom = [b + h for b, h in zip(bottom, heights, strict=True)]
    ax.set_ylabel("planned hand-overs")
    ax.set_title("measured state in the next S at the end of each step")
    ax.legend(frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiments", nargs="*", default=list(DEFAULT_EXPERIMENTS))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default="handovers", help="directory for the PNG and JSONL")
    args = parser.parse_args(argv)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [(name, seed) for name in args.experiments for seed in seeds]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    # Lockstep runs are deterministic, so the rows do not depend on the number of workers.
    rows = []
    # Each run is written as it finishes, so an interrupted benchmark keeps what it did.
    with (
        ProcessPoolExecutor(max_workers=args.workers) as pool,
        open(out / "handovers.jsonl", "w") as f,
    ):
        for row in tqdm(pool.map(_run, jobs), total=len(jobs), desc="runs"):
            rows.append(row)
            f.write(json.dumps(row) + "\n")
            f.flush()
    print("experiment | runs | success | fell | on time | late | missed | first plans")
    for name in args.experiments:
        rs = [r for r in rows if r["experiment"] == name]
        plans: dict[str, int] = {}
        for r in rs:
            key = "+".join(r["first_plan"] or ["none"])
            plans[key] = plans.get(key, 0) + 1
        print(
            f"{name} | {len(rs)} | {sum(r['success'] for r in rs)} | {sum(r['fell'] for r in rs)}"
            f" | {sum(r['on_time'] for r in rs)} | {sum(r['late'] for r in rs)}"
            f" | {sum(r['missed'] for r in rs)} | {plans}"
        )
    _figure(rows, out / "handovers.png")
    print(f"wrote {out / 'handovers.png'} and {out / 'handovers.jsonl'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

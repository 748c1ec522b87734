"""Screening samples of kick-walk: chosen trials of the full campaign, serially.

Each trial is the one the full campaign (``mp-ompl campaign kick-walk``, seed 0, 10 trials
per cell) runs at the same index, with the same seed and inputs; one Parquet part per
trial, so a run resumes. ``--reps`` picks the trials within a cell (0 = the first).

    PYTHONPATH=<worktree> nice -n 10 python docs/campaigns/screening/run_sample.py \
        --method fsm --levels 24,28 --dirs 0,90,180 --out /tmp/s/kick-walk-fsm.parquet
"""

import argparse
import time
from pathlib import Path

from loco.campaigns.definitions import campaign
from loco.campaigns.trial import campaign_trial
from mp_ompl.campaign import run_trial, store, trial_seed

ap = argparse.ArgumentParser()
ap.add_argument("--method", required=True)
ap.add_argument("--levels", required=True)  # comma list
ap.add_argument("--dirs", required=True)  # comma list
ap.add_argument("--reps", default="0")  # trial numbers within the cell
ap.add_argument("--out", type=Path, required=True)
a = ap.parse_args()
spec = campaign("kick-walk")
TPC = 10
params = spec.trial_params(TPC, a.method, "mpg")
levels = [float(x) for x in a.levels.split(",")]
dirs = [float(x) for x in a.dirs.split(",")]
reps = [int(x) for x in a.reps.split(",")]
cells = spec.cells()
want = []
for r in reps:
    for lv in levels:
        for d in dirs:
            c = cells.index({"impulse_ns": lv, "direction_deg": d})
            want.append(c * TPC + r)
names = list(params[0])
done = set()
for t in store.read_tables(a.out):
    done.update(t.column("trial").to_pylist())
t0 = time.time()
for k, i in enumerate(want):
    if i in done:
        continue
    c0 = time.process_time()
    rec = run_trial(campaign_trial, i, trial_seed(0, i), params[i], 600.0)
    rec["cpu_s"] = time.process_time() - c0
    store.write_part(a.out, [rec], names)
    print(
        f"[{k + 1}/{len(want)}] {a.method} trial {i} "
        f"{rec['impulse_ns']:g}Ns {rec['direction_deg']:g}deg "
        f"success={rec.get('success')} fell={rec.get('fell')} unc={rec.get('uncertified_kinds')!r} "
        f"prims={rec.get('primitives')} err={rec['error']} "
        f"wall={rec['wall_s']:.1f}s cpu={rec['cpu_s']:.1f}s "
        f"elapsed={time.time() - t0:.0f}s",
        flush=True,
    )
merged = store.merge(store.read_tables(a.out), names)
store.write_final(a.out, merged)
print("wrote", a.out, merged.num_rows, "rows; total wall", round(time.time() - t0), "s", flush=True)

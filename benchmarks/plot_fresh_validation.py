"""Fresh validations of safe RoAs side by side: rate and one-sided 95 % bounds per file.

Reads the JSON objects ``mp-ompl roa validate NAME --json`` printed (one file each, e.g.
``docs/roa/fresh/*.json``), prints a table and writes a figure: P(success | x0 ∈ S) with
its interval per file, against the 0.99 target.

    python benchmarks/plot_fresh_validation.py docs/roa/fresh/*.json --out docs/roa/fresh
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

TARGET = 0.99


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", type=Path, nargs="+", help="roa validate --json outputs")
    parser.add_argument("--out", type=Path, default=None, help="directory for soundness.png")
    args = parser.parse_args()
    rows = []
    for path in args.files:
        doc = json.loads(path.read_text())
        s = doc["soundness"]
        rows.append((path.stem, doc["samples"], s, doc["coverage"]["rate"]))
    print(f"{'file':34s} {'starts':>6s} {'in S, succeed':>15s} {'lower95':>8s} {'coverage':>8s}")
    for name, n, s, cov in rows:
        count = f"{s['successes']}/{s['trials']}"
        print(f"{name:34s} {n:6d} {count:>15s} {s['lower95']:8.4f} {cov:8.3f}")
    if args.out is None:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 3.2))
    for i, (_, _, s, _) in enumerate(rows):
        ax.errorbar(
            i,
            s["rate"],
            yerr=[[s["rate"] - s["lower95"]], [s["upper95"] - s["rate"]]],
            fmt="o",
            color="C0" if s["lower95"] >= TARGET else "C3",
            capsize=4,
        )
    ax.axhline(TARGET, color="k", lw=0.8, ls="--", label=f"target {TARGET}")
    ax.set_xticks(range(len(rows)), [r[0] for r in rows], rotation=15, fontsize=8)
    ax.set_ylabel("P(success | x0 in S)")
    ax.set_title("Fresh starts: rate and one-sided 95 % bounds (red: lower bound below target)")
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out / "soundness.png", dpi=120)
    print(f"wrote {args.out / 'soundness.png'}")


if __name__ == "__main__":
    main()

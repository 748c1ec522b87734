"""A run's files: per-tick log (.npz), events (JSON lines), summary (JSON), timeline (PNG)."""

from __future__ import annotations

import json
import math
from itertools import pairwise
from pathlib import Path

import numpy as np

from loco.executive import PRIMITIVE_INDEX

#: Band colours of the active primitive (damping: grey).
COLOURS: dict[str, str] = {
    "lie": "tab:purple",
    "stand": "tab:blue",
    "walk": "tab:green",
    "land": "tab:orange",
    "roll": "tab:red",
    "damping": "0.6",
}


def _jsonable(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def summary_json(result) -> str:
    """The result's summary as one JSON object (NaN/Inf as null)."""
    return json.dumps(_jsonable(result.summary()))


def write_outputs(result, out_dir: Path, *, sim=None, disturbances=(), command=None) -> list[Path]:
    """Write log.npz, events.jsonl, summary.json and timeline.png under ``out_dir``; with
    the run's simulator ``sim`` (and its ``disturbances`` and ``command``), also the
    browser replay replay.json (see :mod:`loco.view.record`)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / "log.npz", out_dir / "events.jsonl", out_dir / "summary.json"]
    np.savez_compressed(paths[0], **result.log._asdict())
    with paths[1].open("w") as f:
        for event in result.events:
            f.write(json.dumps(_jsonable(event)) + "\n")
    paths[2].write_text(json.dumps(_jsonable(result.summary()), indent=2) + "\n")
    paths.append(timeline_figure(result, out_dir / "timeline.png"))
    if sim is not None:
        from loco.view.record import write_replay

        paths.append(write_replay(out_dir, sim, disturbances, command))
    return paths


def timeline_figure(result, path: Path) -> Path:
    """Bands of the active primitive over base height, tilt and speed, with the
    disturbance and the replan requests marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    from control.kinematics import heading_speed_rows, tilt_rows

    log = result.log
    t = log.t_s
    names = {i: name for name, i in PRIMITIVE_INDEX.items()}
    fig, axes = plt.subplots(4, 1, figsize=(10, 7), sharex=True)
    series = [
        (log.q[:, 2] - log.ground_z_m, "base height (m)"),
        (tilt_rows(log.q), "tilt (rad)"),
        (heading_speed_rows(log.q, log.v), "forward speed (m/s)"),
        (log.disturbance_n, "disturbance (N)"),
    ]
    change = np.flatnonzero(np.diff(log.active)) + 1
    edges = np.r_[0, change, t.size]
    for ax, (y, label) in zip(axes, series, strict=True):
        for a, b in pairwise(edges):
            name = names.get(int(log.active[a]), "damping")
            ax.axvspan(t[a], t[min(b, t.size - 1)], color=COLOURS[name], alpha=0.2, lw=0)
        ax.plot(t, y, color="k", lw=0.8)
        ax.set_ylabel(label)
    for tr in t[log.replan]:
        axes[0].axvline(tr, color="r", lw=0.4, alpha=0.5)
    falls = t[log.fell]
    if falls.size:
        axes[1].plot(falls, np.zeros_like(falls), "x", color="r", ms=3, label="fell")
    axes[-1].set_xlabel("t (s)")
    handles = [Patch(color=c, alpha=0.4, label=n) for n, c in COLOURS.items()]
    handles.append(Patch(color="r", alpha=0.6, label="replan request"))
    axes[0].legend(handles=handles, ncol=6, fontsize=7, loc="upper right")
    axes[0].set_title(
        f"{result.experiment} seed {result.seed} ({result.mode}): "
        f"{'success' if result.success else 'failure'}, {result.replans} replans"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

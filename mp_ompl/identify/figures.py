"""Figures of an identification (matplotlib, Agg backend, PNG).

* :func:`plot_starts`: sampled starts in 2-D feature projections, coloured by outcome,
  with S's boundary (the projection of a box or an axis-aligned ellipsoid is exact);
* :func:`plot_envelope`: normalised error traces e(t)/d against τ = t - t0 with the fitted
  envelope M e^{-ατ} and each run's ε/d.
"""

from __future__ import annotations

import os
from itertools import combinations
from pathlib import Path

import numpy as np
import pandas as pd

from mp_ompl.identify.labels import features_of, label_runs, ok_rows, traces_of
from mp_ompl.identify.result import IdentifiedRoa


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_starts(
    result: IdentifiedRoa, table: pd.DataFrame, path: str | os.PathLike[str], max_panels: int = 6
) -> Path:
    """Starts in every pair of features (up to ``max_panels``), coloured by outcome."""
    plt = _pyplot()
    rows = ok_rows(table)
    lab = label_runs(rows, result.m, result.alpha_per_s, result.epsilon, result.deviation_floor)
    phi = features_of(rows)
    k = phi.shape[1]
    pairs = list(combinations(range(k), 2))[:max_panels] if k > 1 else [(0, 0)]
    fig, axes = plt.subplots(1, len(pairs), figsize=(4.5 * len(pairs), 4.2), squeeze=False)
    groups = (
        ("success", lab.success, "tab:green"),
        ("safe, not converged", lab.safe & ~lab.converged, "tab:orange"),
        ("unsafe", ~lab.safe, "tab:red"),
    )
    reg = result.region
    for ax, (i, j) in zip(axes[0], pairs, strict=True):
        for label, mask, colour in groups:
            yv = phi[mask, j] if k > 1 else np.zeros(mask.sum())
            ax.scatter(phi[mask, i], yv, s=4, c=colour, label=f"{label} ({int(mask.sum())})")
        for n, member in enumerate(getattr(reg, "members", (reg,))):
            xs, ys = _outline(member, i, j, k)
            ax.plot(xs, ys, "k-", lw=1.5, label="S" if n == 0 else None)
        ax.set_xlabel(_axis(result, i))
        ax.set_ylabel(_axis(result, j) if k > 1 else "")
    axes[0][0].legend(fontsize=7, loc="upper right")
    s = result.soundness
    fig.suptitle(
        f"{result.primitive}: S soundness {s.rate:.4f} (lower {s.lower:.4f}, n={s.trials}), "
        f"coverage {result.coverage.rate:.3f}",
        fontsize=9,
    )
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _outline(reg, i: int, j: int, k: int) -> tuple:
    """A region's outline in the (i, j) feature plane (a box or ellipsoid)."""
    if reg.family == "box":
        lo, hi = reg.lower, reg.upper
        box_xs = [lo[i], hi[i], hi[i], lo[i], lo[i]]
        box_ys = [lo[j], lo[j], hi[j], hi[j], lo[j]] if k > 1 else [0] * 5
        return box_xs, box_ys
    th = np.linspace(0, 2 * np.pi, 200)
    xs = reg.center[i] + reg.extent_high[i] * np.cos(th)
    ys = reg.center[j] + reg.extent_high[j] * np.sin(th) if k > 1 else 0 * th
    return xs, ys


def _axis(result: IdentifiedRoa, i: int) -> str:
    unit = result.feature_units[i]
    return result.feature_names[i] + (f" [{unit}]" if unit else "")


def plot_envelope(
    result: IdentifiedRoa, table: pd.DataFrame, path: str | os.PathLike[str], max_traces: int = 300
) -> Path:
    """e(t)/d against τ - dead (the time since the dead time, :class:`Trace`) for the
    starts in S (log scale) with the envelope M e^{-ατ}."""
    plt = _pyplot()
    rows = ok_rows(table)
    inside = result.region.contains(features_of(rows))
    traces = [tr for tr, ok in zip(traces_of(rows), inside, strict=True) if ok][:max_traces]
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    tau_max = 0.0
    for tr in traces:
        d = np.sqrt(tr.d0**2 + result.deviation_floor**2)
        y = tr.err / d
        tau = tr.tau_s - tr.dead_s
        # Only samples above ε must lie under the envelope: draw the rest faintly.
        ax.semilogy(tau, np.maximum(y, 1e-6), lw=0.3, alpha=0.15, color="tab:gray")
        bound = (tr.err > result.epsilon) & (tau >= 0.0)
        ax.semilogy(tau, np.where(bound, y, np.nan), lw=0.6, alpha=0.5, color="tab:blue")
        ax.plot(tau[-1], result.epsilon / d, "_", color="tab:gray", ms=4)
        tau_max = max(tau_max, float(tau[-1]))
    t = np.linspace(0.0, tau_max or 1.0, 200)
    label = f"M exp(-alpha tau), M={result.m:.3g}, alpha={result.alpha_per_s:.3g}/s"
    ax.semilogy(t, result.m * np.exp(-result.alpha_per_s * t), "k-", lw=2, label=label)
    ax.set_xlabel("τ = t - t0 - dead time [s]")
    ax.set_ylabel("e(t) / d,  d = sqrt(e(t0)² + ε²)")
    ax.set_title(
        f"{result.primitive}: {len(traces)} runs from S, ε = {result.epsilon:.3g} (ticks: ε/d)",
        fontsize=9,
    )
    ax.legend(fontsize=8)
    lo = min(1e-3, result.epsilon / max(1.0, max((tr.d0 for tr in traces), default=1.0)) / 3)
    ax.set_ylim(lo, max(2.0, 2 * result.m))
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out

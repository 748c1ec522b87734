"""Per-run labels of an identification campaign table (see :mod:`mp_ompl.identify`).

The table is :func:`~mp_ompl.identify.system.identification_trial`'s: one row per
sampled start, with its error trace, initial deviation, dead time and safety flags.
Fitting (:mod:`mp_ompl.identify.estimate`) and the figures
(:mod:`mp_ompl.identify.figures`) both read runs through these functions.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd

from mp_ompl.identify.envelope import Trace, dt_min_s


class RunLabels(NamedTuple):
    """Per-run labels (r,) under given constants (see the module text)."""

    safe: np.ndarray
    converged: np.ndarray
    success: np.ndarray
    within_eps_at_dt_min: np.ndarray
    dt_min_s: np.ndarray


def ok_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The rows whose trial did not raise, renumbered from 0."""
    return table[table["error"].isna()].reset_index(drop=True)


def dead_times(table: pd.DataFrame) -> np.ndarray:
    """Each row's dead time (r,) (s); 0 in tables made before the column (which labels
    conservatively: Δt_min is then no longer than the primitive's)."""
    if "dead_s" not in table.columns:
        return np.zeros(len(table))
    return table["dead_s"].fillna(0.0).to_numpy(float)


def traces_of(table: pd.DataFrame) -> list[Trace]:
    """The error traces of a campaign table's rows (trials that raised excluded)."""
    return [
        Trace(np.asarray(t, dtype=float), np.asarray(e, dtype=float), float(d), float(z))
        for t, e, d, z in zip(
            table["tau_s"], table["err"], table["d0"], dead_times(table), strict=True
        )
    ]


def label_runs(
    table: pd.DataFrame, m: float, alpha_per_s: float, epsilon: float, floor: float
) -> RunLabels:
    """Labels of the rows of ``table`` (rows whose trial raised must be removed first)."""
    traces = traces_of(table)
    dt = dt_min_s(table["d0"].to_numpy(float), m, alpha_per_s, epsilon, floor, dead_times(table))
    safe = (table["rollout_safe"].to_numpy(bool)) & (table["in_safe_set"].to_numpy(bool))
    conv = np.zeros(len(traces), dtype=bool)
    at = np.zeros(len(traces), dtype=bool)
    for i, tr in enumerate(traces):
        if tr.tau_s[-1] < dt[i]:
            continue  # too short to tell
        after = tr.tau_s >= dt[i]
        conv[i] = bool(np.all(tr.err[after] <= epsilon))
        at[i] = bool(tr.err[np.argmax(after)] <= epsilon)
    return RunLabels(safe, conv, safe & conv, at, dt)


def features_of(table: pd.DataFrame) -> np.ndarray:
    """The start features of every row, (r, k)."""
    return np.stack([np.asarray(f, dtype=float) for f in table["features"]])  # (r, k)

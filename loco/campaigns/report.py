"""``mp-ompl report DIR``: success curves with 95% Wilson intervals, per-direction polar
plots, recovery-time distributions and a Markdown summary of every campaign table in DIR.

A campaign table is a Parquet file written by :func:`loco.campaigns.run.run_campaign_cli`
(``<campaign>-<method>[-<planner>].parquet``): one row per trial with at least the
columns ``campaign``, ``method``, ``planner``, the campaign's level column, ``success``,
``fell``, ``recover_s`` and ``error``. Tables written since the switches are classified
(:mod:`loco.switches`) also carry ``uncertified_moves`` and ``uncertified_kinds``; from
them the report gives the *certified success rate*: trials that succeeded with zero
uncertified moves. For rows without those columns (older tables) it says the certified rate
is unknown. :func:`certified_rates` returns the numbers for other front ends.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from loco.campaigns.definitions import CAMPAIGNS
from mp_ompl.errors import OutOfRangeError, UnknownNameError
from mp_ompl.identify.binomial import wilson_bounds


class LevelRate(NamedTuple):
    """Success at one level: trials, successes, rate and its 95% Wilson interval."""

    level: float
    trials: int
    successes: int
    rate: float
    lower95: float
    upper95: float


def wilson95(k: int, n: int) -> tuple[float, float]:
    """The two-sided 95 % Wilson score interval of k successes in n (each side 97.5 %)."""
    return wilson_bounds(k, n, 0.975)


def variant(row_method: str, row_planner: str) -> str:
    """The label of a method (``mpg/rrt`` for the executive on RRT)."""
    return row_method if row_method != "mpg" else f"mpg/{row_planner}"


def by_level(table: pd.DataFrame, level: str) -> list[LevelRate]:
    """Success rate per value of ``level`` (trials that raised are left out)."""
    ok = table[table["error"].isna()]
    return [_rate(float(value), group) for value, group in ok.groupby(level, sort=True)]


def _rate(level: float, group: pd.DataFrame) -> LevelRate:
    n, k = len(group), int(group["success"].sum())
    lo, hi = wilson95(k, n)
    return LevelRate(level, n, k, k / n, lo, hi)


class CellComparison(NamedTuple):
    """One cell of a campaign, ours against a baseline: each side's successes of trials and
    95 % Wilson interval; ``verdict`` is ``better`` or ``worse`` when the intervals are
    disjoint, else ``tie``."""

    cell: tuple[float, ...]
    ours: LevelRate
    baseline: LevelRate
    verdict: str


#: The columns of :func:`certified_rates` after the variant and the group's columns.
RATE_COLUMNS = (
    "trials",
    "successes",
    "success_rate",
    "success_lower95",
    "success_upper95",
    "certified_known",
    "certified_successes",
    "certified_rate",
    "certified_lower95",
    "certified_upper95",
    "uncertified_kinds",
)
#: How :func:`certified_rates` groups a campaign's trials.
RATE_GROUPS = ("cell", "level", "campaign")


def certified_rates(table: pd.DataFrame, campaign: str, by: str = "cell") -> pd.DataFrame:
    """Success and certified success of every variant of ``campaign``, per group.

    One row per variant (``variant``: ``fsm``, ``mpg/mpg``, ...) and group: per ``cell``
    (the :func:`cell_columns`), per ``level`` (the campaign's level column) or the whole
    ``campaign`` (no group column). Columns :data:`RATE_COLUMNS`: trials (those that did
    not raise), successes, success_rate with its two-sided 95 % Wilson interval
    (success_lower95, success_upper95); certified_known (every trial of the group has
    ``uncertified_moves``), certified_successes (successes with zero uncertified moves),
    certified_rate and its interval (NaN where not known); uncertified_kinds (the distinct
    kinds over the group's trials, sorted, comma-joined; "" for none, NaN where not known).

    Raises:
        UnknownNameError: ``by`` not one of :data:`RATE_GROUPS`.
    """
    if by not in RATE_GROUPS:
        raise UnknownNameError("by", by, RATE_GROUPS)
    spec = CAMPAIGNS[campaign]
    cols = {"cell": cell_columns(campaign), "level": [spec.level], "campaign": []}[by]
    sub = table[(table["campaign"] == campaign) & table["error"].isna()]
    labels = [variant(m, p) for m, p in zip(sub["method"], sub["planner"], strict=True)]
    sub = sub.assign(_variant=labels)
    rows = []
    for key, group in sub.groupby(["_variant", *cols], sort=True):
        key = key if isinstance(key, tuple) else (key,)
        row: dict[str, object] = {"variant": key[0]}
        row.update({c: float(k) for c, k in zip(cols, key[1:], strict=True)})
        rows.append({**row, **_group_rates(group)})
    return pd.DataFrame(rows, columns=["variant", *cols, *RATE_COLUMNS])


def _group_rates(group: pd.DataFrame) -> dict[str, object]:
    n = len(group)
    success = group["success"].astype(bool).to_numpy()
    k = int(success.sum())
    lo, hi = wilson95(k, n)
    out: dict[str, object] = {
        "trials": n,
        "successes": k,
        "success_rate": k / n,
        "success_lower95": lo,
        "success_upper95": hi,
    }
    moves = group.get("uncertified_moves")
    known = moves is not None and not moves.isna().any()
    nan = float("nan")
    out.update(
        certified_known=known,
        certified_successes=nan,
        certified_rate=nan,
        certified_lower95=nan,
        certified_upper95=nan,
        uncertified_kinds=nan,
    )
    if known:
        kc = int((success & (moves.to_numpy(dtype=float) == 0)).sum())
        clo, chi = wilson95(kc, n)
        kinds = set()
        if "uncertified_kinds" in group:
            for text in group["uncertified_kinds"].dropna():
                kinds.update(k for k in str(text).split(",") if k)
        out.update(
            certified_successes=kc,
            certified_rate=kc / n,
            certified_lower95=clo,
            certified_upper95=chi,
            uncertified_kinds=",".join(sorted(kinds)),
        )
    return out


def _rate_text(rate: float, lo: float, hi: float) -> str:
    return f"{rate:.3f} [{lo:.3f}, {hi:.3f}]"


def certified_markdown(table: pd.DataFrame, campaign: str) -> list[str]:
    """Success and certified success (95 % Wilson) of each variant of ``campaign``, over the
    campaign and per cell; "unknown" where the table has no ``uncertified_moves``."""
    whole = certified_rates(table, campaign, "campaign")
    if whole.empty:
        return []
    lines = [
        "Certified success: success with zero uncertified moves (every switch started in S "
        "of the primitive it started; 95 % Wilson intervals):",
        "",
        "| variant | trials | success | certified success | certified of successful "
        "| uncertified kinds |",
        "|---|---|---|---|---|---|",
    ]
    for r in whole.itertuples(index=False):
        ok = _rate_text(r.success_rate, r.success_lower95, r.success_upper95)
        if r.certified_known:
            cert = _rate_text(r.certified_rate, r.certified_lower95, r.certified_upper95)
            share = f"{int(r.certified_successes)}/{r.successes}" if r.successes else "-"
            kinds = r.uncertified_kinds or "none"
        else:
            cert, share, kinds = "unknown (table without uncertified_moves)", "-", "-"
        lines.append(f"| {r.variant} | {r.trials} | {ok} | {cert} | {share} | {kinds} |")
    cells = certified_rates(table, campaign, "cell")
    cols = cell_columns(campaign)
    variants = sorted(set(cells["variant"]))
    lines += ["", "Per cell: successes/trials, then certified successes (95 % Wilson):", ""]
    lines += ["| " + " | ".join(cols) + " | " + " | ".join(variants) + " |"]
    lines += ["|---" * (len(cols) + len(variants)) + "|"]
    for key, group in cells.groupby(cols, sort=True):
        key = key if isinstance(key, tuple) else (key,)
        by_variant = {r.variant: r for r in group.itertuples(index=False)}
        texts = []
        for v in variants:
            r = by_variant.get(v)
            if r is None:
                texts.append("-")
                continue
            text = f"{r.successes}/{r.trials} [{r.success_lower95:.2f}, {r.success_upper95:.2f}]"
            if r.certified_known:
                text += (
                    f"; cert. {int(r.certified_successes)}/{r.trials} "
                    f"[{r.certified_lower95:.2f}, {r.certified_upper95:.2f}]"
                )
            else:
                text += "; cert. unknown"
            texts.append(text)
        lines.append("| " + " | ".join(f"{k:g}" for k in key) + " | " + " | ".join(texts) + " |")
    return [*lines, ""]


def cell_columns(campaign: str) -> list[str]:
    """The columns that name a cell of ``campaign`` (its level first)."""
    spec = CAMPAIGNS[campaign]
    keys = list(spec.cells()[0])
    return [spec.level] + [k for k in keys if k != spec.level]


def compare_cells(
    table: pd.DataFrame, campaign: str, ours: str, baseline: str = "fsm"
) -> list[CellComparison]:
    """Per cell of ``campaign``, variant ``ours`` (e.g. ``mpg/mpg``) against ``baseline``.

    Only cells both ran are compared; trials that raised are left out.
    """
    cols = cell_columns(campaign)
    sub = table[(table["campaign"] == campaign) & table["error"].isna()]
    labels = [variant(m, p) for m, p in zip(sub["method"], sub["planner"], strict=True)]
    sub = sub.assign(_variant=labels)

    def rates(label: str) -> dict[tuple[float, ...], LevelRate]:
        out = {}
        for key, group in sub[sub["_variant"] == label].groupby(cols, sort=True):
            key = tuple(float(k) for k in (key if isinstance(key, tuple) else (key,)))
            out[key] = _rate(key[0], group)
        return out

    a, b = rates(ours), rates(baseline)
    result = []
    for key in sorted(set(a) & set(b)):
        ra, rb = a[key], b[key]
        verdict = (
            "better" if ra.lower95 > rb.upper95 else "worse" if ra.upper95 < rb.lower95 else "tie"
        )
        result.append(CellComparison(key, ra, rb, verdict))
    return result


def _cell_text(c: CellComparison, cols: Sequence[str]) -> str:
    cell = ", ".join(f"{k} {v:g}" for k, v in zip(cols, c.cell, strict=True))
    ours, base = c.ours, c.baseline
    return f"{cell}: {ours.successes}/{ours.trials} against {base.successes}/{base.trials}"


def comparison_markdown(table: pd.DataFrame, campaign: str, baseline: str = "fsm") -> list[str]:
    """The per-cell verdicts of every executive variant against ``baseline``: counts, the
    cells where ours is worse, and the cells where the baseline is below 50 % and ours is
    not clearly better."""
    sub = table[table["campaign"] == campaign]
    ours = sorted(
        {variant(m, p) for m, p in zip(sub["method"], sub["planner"], strict=True) if m == "mpg"}
    )
    if baseline not in set(sub["method"]) or not ours:
        return []
    cols = cell_columns(campaign)
    lines = [f"Per cell ({', '.join(cols)}) against {baseline}, 95 % Wilson intervals:", ""]
    lines += ["| variant | cells | better | tie | worse | baseline < 50 % | of those better |"]
    lines += ["|---|---|---|---|---|---|---|"]
    notes = []
    for label in ours:
        comp = compare_cells(table, campaign, label, baseline)
        if not comp:
            continue
        count = {v: sum(c.verdict == v for c in comp) for v in ("better", "tie", "worse")}
        low = [c for c in comp if c.baseline.rate < 0.5]
        lines.append(
            f"| {label} | {len(comp)} | {count['better']} | {count['tie']} | {count['worse']} "
            f"| {len(low)} | {sum(c.verdict == 'better' for c in low)} |"
        )
        worse = [_cell_text(c, cols) for c in comp if c.verdict == "worse"]
        missed = [_cell_text(c, cols) for c in low if c.verdict != "better"]
        if worse:
            notes.append(f"- {label} worse: " + "; ".join(worse))
        if missed:
            notes.append(
                f"- {label} not clearly better where {baseline} < 50 %: " + "; ".join(missed)
            )
    return lines + [""] + notes + ([""] if notes else [])


def read_tables(directory: Path) -> pd.DataFrame:
    """Every campaign table in ``directory``, concatenated.

    Raises:
        OutOfRangeError: the directory has no campaign table.
    """
    from mp_ompl.campaign import read_campaign

    frames = []
    for path in sorted(Path(directory).glob("*.parquet")):
        try:
            frames.append(read_campaign(path))  # merges an interrupted run's parts
        except Exception:  # a table the engine did not write: read it as it is
            frames.append(pd.read_parquet(path))
    frames = [f for f in frames if {"campaign", "method", "success"} <= set(f.columns)]
    if not frames:
        raise OutOfRangeError("DIR", str(directory), "a directory with campaign tables")
    return pd.concat(frames, ignore_index=True)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_success_curves(table: pd.DataFrame, campaign: str, path: Path) -> Path:
    """Success rate against the campaign's level, one line per method, 95% Wilson bands."""
    plt = _pyplot()
    spec = CAMPAIGNS[campaign]
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    for (method, planner), group in table.groupby(["method", "planner"], sort=True):
        rates = by_level(group, spec.level)
        x = [r.level for r in rates]
        ax.plot(x, [r.rate for r in rates], marker="o", label=variant(method, planner))
        ax.fill_between(x, [r.lower95 for r in rates], [r.upper95 for r in rates], alpha=0.2)
    ax.set_xlabel(f"{spec.level} ({spec.unit})")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(f"{campaign}: success (95% Wilson intervals)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_certified(table: pd.DataFrame, campaign: str, path: Path) -> Path:
    """Success (solid) and certified success (dashed) against the campaign's level, one
    colour per variant, 95 % Wilson bands; a variant whose certified rate is unknown at a
    level has no dashed point there (the legend says so)."""
    plt = _pyplot()
    spec = CAMPAIGNS[campaign]
    rates = certified_rates(table, campaign, "level")
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for i, (label, group) in enumerate(rates.groupby("variant", sort=True)):
        colour = f"C{i}"
        x = group[spec.level].to_numpy()
        ax.plot(x, group["success_rate"], marker="o", color=colour, label=f"{label} success")
        ax.fill_between(
            x, group["success_lower95"], group["success_upper95"], color=colour, alpha=0.15
        )
        known = group[group["certified_known"].astype(bool)]
        if len(known):
            xk = known[spec.level].to_numpy()
            ax.plot(
                xk,
                known["certified_rate"],
                marker="s",
                ls="--",
                color=colour,
                label=f"{label} certified",
            )
            ax.fill_between(
                xk,
                known["certified_lower95"],
                known["certified_upper95"],
                color=colour,
                alpha=0.08,
                hatch="//",
            )
        else:
            ax.plot([], [], ls="--", color=colour, label=f"{label} certified: unknown")
    ax.set_xlabel(f"{spec.level} ({spec.unit})")
    ax.set_ylabel("rate")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(f"{campaign}: success and certified success (95% Wilson)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_directions(table: pd.DataFrame, campaign: str, path: Path) -> Path:
    """Polar plot of success per kick direction, one line per method."""
    plt = _pyplot()
    fig = plt.figure(figsize=(4.2, 4.2))
    ax = fig.add_subplot(projection="polar")
    ok = table[table["error"].isna()]
    for (method, planner), group in ok.groupby(["method", "planner"], sort=True):
        rate = group.groupby("direction_deg")["success"].mean().sort_index()
        theta = np.deg2rad(np.append(rate.index.to_numpy(), rate.index.to_numpy()[0]))
        ax.plot(
            theta,
            np.append(rate.to_numpy(), rate.to_numpy()[0]),
            marker="o",
            label=variant(method, planner),
        )
    ax.set_ylim(0.0, 1.0)
    ax.set_title(f"{campaign}: success per kick direction", fontsize=9)
    ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(-0.15, -0.15))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_recovery_times(table: pd.DataFrame, campaign: str, path: Path) -> Path:
    """Distribution of the time to recover (successful trials), one box per method."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.0, 3.2))
    ok = table[table["error"].isna() & table["success"].astype(bool)]
    labels, data = [], []
    for (method, planner), group in ok.groupby(["method", "planner"], sort=True):
        values = group["recover_s"].dropna().to_numpy(dtype=float)
        if values.size:
            labels.append(variant(method, planner))
            data.append(values)
    if data:
        ax.boxplot(data, tick_labels=labels)
    ax.set_ylabel("time to recover (s)")
    ax.set_title(f"{campaign}: recovery time of the successful trials", fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _nominal_xi(table: pd.DataFrame, primitive: str) -> tuple[float, ...]:
    """The nominal ξ of ``primitive`` of the robot the table's trials ran (its ``robot``
    column, or the A1 without one)."""
    from loco.robots import resolve_bundle

    robots = set(table["robot"].dropna()) if "robot" in table.columns else set()
    name = str(robots.pop()) if len(robots) == 1 else None
    return resolve_bundle(name).commands.xi(primitive)


def summary_markdown(table: pd.DataFrame, campaigns: Sequence[str]) -> str:
    """One table per campaign: per method, trials, success with its interval, falls and
    the median time to recover; then the success per level."""
    lines = ["# Robustness campaigns", ""]
    for name in campaigns:
        spec = CAMPAIGNS[name]
        sub = table[table["campaign"] == name]
        lines += [
            f"## {name}",
            "",
            f"Command: {spec.command}{_nominal_xi(sub, spec.command)}, arena {spec.arena}.",
            "",
        ]
        lines += ["| method | trials | success | 95% Wilson | fell | median recover (s) | errors |"]
        lines += ["|---|---|---|---|---|---|---|"]
        for (method, planner), group in sub.groupby(["method", "planner"], sort=True):
            ok = group[group["error"].isna()]
            n, k = len(ok), int(ok["success"].sum()) if len(ok) else 0
            lo, hi = wilson95(k, n) if n else (float("nan"),) * 2
            rec = ok.loc[ok["success"].astype(bool), "recover_s"].dropna()
            med = f"{rec.median():.2f}" if len(rec) else "-"
            lines.append(
                f"| {variant(method, planner)} | {n} | {k / n if n else float('nan'):.3f} | "
                f"[{lo:.3f}, {hi:.3f}] | {int(ok['fell'].sum()) if n else 0} | {med} | "
                f"{int(group['error'].notna().sum())} |"
            )
        lines += ["", f"Success per {spec.level} ({spec.unit}):", ""]
        variants = sorted(
            {variant(m, p) for m, p in zip(sub["method"], sub["planner"], strict=True)}
        )
        lines += ["| " + spec.level + " | " + " | ".join(variants) + " |"]
        lines += ["|---" * (len(variants) + 1) + "|"]
        rows: dict[float, dict[str, str]] = {}
        for (method, planner), group in sub.groupby(["method", "planner"], sort=True):
            for r in by_level(group, spec.level):
                rows.setdefault(r.level, {})[variant(method, planner)] = (
                    f"{r.rate:.2f} [{r.lower95:.2f}, {r.upper95:.2f}] (n={r.trials})"
                )
        for level in sorted(rows):
            cells = [rows[level].get(v, "-") for v in variants]
            lines.append(f"| {level:g} | " + " | ".join(cells) + " |")
        lines.append("")
        lines += certified_markdown(table, name)
        lines += comparison_markdown(table, name)
    return "\n".join(lines)


def write_report(directory: Path) -> list[Path]:
    """Figures and ``report.md`` for every campaign table in ``directory``; their paths."""
    directory = Path(directory)
    table = read_tables(directory)
    names = [n for n in CAMPAIGNS if n in set(table["campaign"])]
    out = []
    for name in names:
        sub = table[table["campaign"] == name]
        out.append(plot_success_curves(sub, name, directory / f"{name}-success.png"))
        out.append(plot_certified(sub, name, directory / f"{name}-certified.png"))
        if "direction_deg" in sub.columns and sub["direction_deg"].notna().any():
            out.append(plot_directions(sub, name, directory / f"{name}-directions.png"))
        out.append(plot_recovery_times(sub, name, directory / f"{name}-recovery.png"))
    md = directory / "report.md"
    md.write_text(summary_markdown(table, names))
    out.append(md)
    from loco.view.report_html import write_report_html

    out.append(write_report_html(directory, md, [p for p in out if p.suffix == ".png"], table))
    return out

"""Results pages of the documentation, generated at build time from the data in the repo.

Run by mkdocs-gen-files (``mkdocs.yml``), never by hand: nothing on these pages is
written by a person. Each table says which code and stack measured it, from the data's
own provenance where it records one (campaign tables: :func:`mp_ompl.campaign.stack_of`;
RoA data files: ``code_version`` and ``stack``), else from the commit that last changed
the file.

- ``results/campaigns.md``: ``mp-ompl report`` run on a copy of ``docs/campaigns/*.parquet``
  (its ``report.md`` and its figures), with each table's provenance.
- ``results/roa.md``: the installed RoA data files (``control/data/roa/ROBOT/*.json``), the
  candidates kept in ``docs/roa/``, the fresh validations in ``docs/roa/fresh/`` and the
  exit tubes.
- ``results/handovers.md``: ``docs/handovers/handovers.jsonl`` (``bench_handovers.py``).
- ``changelog.md``: ``CHANGELOG.md`` at the repo root, as is.

A data file that cannot be read, or data that is not where this script looks, fails the
build.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import mkdocs_gen_files

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
#: Distributions whose versions are quoted beside a result (the whole list is in the data).
KEY_DISTRIBUTIONS = ("mujoco", "dm-control", "ompl", "pin", "casadi", "numpy")
#: A value a data file does not have.
MISSING = "-"


def _git_last_change(path: Path) -> str:
    """``<commit> (<date>)`` of the last commit that changed ``path``, or ``unknown``."""
    try:
        out = subprocess.run(
            ["git", "log", "-1", "--format=%h (%ad)", "--date=short", "--", str(path)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
            timeout=30,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown (not a git checkout)"
    return out or "unknown (not committed)"


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def _versions(stack: dict) -> str:
    """The key versions of a stack: a campaign table's ``{"code", "distributions"}`` or a
    data file's flat ``{name: version}``."""
    stack = stack or {}
    dists = stack.get("distributions", stack)
    found = [f"{name} {dists[name]}" for name in KEY_DISTRIBUTIONS if name in dists]
    return ", ".join(found) if found else "not recorded"


def _fmt(v: float, digits: int = 3) -> str:
    return MISSING if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def _rate(est: dict | None, digits: int = 4) -> str:
    """``k/n = rate`` of a BinomialEstimate's JSON form."""
    if not est:
        return MISSING
    return f"{est['successes']}/{est['trials']} = {_fmt(est['rate'], digits)}"


def _lower(est: dict | None) -> str:
    if not est:
        return MISSING
    key = next((k for k in est if k.startswith("lower")), None)
    return _fmt(est[key], 4) if key else MISSING


# -- campaigns --------------------------------------------------------------------------------


def campaigns_page() -> str:
    from mp_ompl.campaign import stack_of

    src = DOCS / "campaigns"
    tables = sorted(src.glob("*.parquet"))
    if not tables:
        raise FileNotFoundError(f"no campaign tables in {src}")
    lines = [
        "# Campaigns",
        "",
        '!!! info "Generated page"',
        "    Generated at build time by `docs/gen_results.py`, which runs `mp-ompl report` on a",
        "    copy of the campaign tables in `docs/campaigns/` and shows its `report.md` and",
        "    figures. To change these results, rerun the campaigns and commit the tables:",
        "    `mp-ompl campaign NAME --method M --trials-per-cell 10 --workers 2 --seed 0 --out",
        '    docs/campaigns`. Success rates carry 95 % Wilson intervals; "better" and',
        '    "worse" per cell mean disjoint intervals.',
        "",
        "## Which code and stack made each table",
        "",
        "| table | trials | code (from the table's metadata) | key versions "
        "| file last changed in |",
        "|---|---|---|---|---|",
    ]
    import pyarrow.parquet as pq

    for path in tables:
        stack = stack_of(path)
        code = stack.get("code", "not recorded (written before tables carried their stack)")
        n = pq.read_metadata(path).num_rows
        lines.append(
            f"| `{path.name}` | {n} | {code} | {_versions(stack)} | {_git_last_change(path)} |"
        )
    lines += [""]
    constraints = src / "constraints.txt"
    if constraints.exists():
        n_pins = sum(1 for ln in constraints.read_text().splitlines() if "==" in ln)
        lines += [
            f"`docs/campaigns/constraints.txt` pins the {n_pins} distributions of the stack the",
            "recorded tables ran on: `pip install -e . -c docs/campaigns/constraints.txt`",
            "reproduces it.",
            "",
        ]

    with tempfile.TemporaryDirectory(prefix="mp-ompl-report-") as tmp:
        work = Path(tmp)
        for path in tables:
            shutil.copy2(path, work / path.name)
        proc = subprocess.run(
            [sys.executable, "-m", "mp_ompl", "report", str(work)],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=600,
        )
        if proc.returncode != 0:
            raise RuntimeError(f"mp-ompl report failed ({proc.returncode}): {proc.stderr}")
        report = (work / "report.md").read_text()
        figures = sorted(work.glob("*.png"))
        for fig in figures:
            with mkdocs_gen_files.open(f"results/campaigns/{fig.name}", "wb") as f:
                f.write(fig.read_bytes())

    # report.md: "# Robustness campaigns", then one "## NAME" section per campaign.
    body = report.split("\n", 1)[1] if report.startswith("# ") else report
    sections = body.split("\n## ")
    lines += ["## The report (`mp-ompl report`)", "", sections[0].strip(), ""]
    for section in sections[1:]:
        name = section.split("\n", 1)[0].strip()
        lines += ["### " + section.strip(), ""]
        for fig in figures:
            if fig.name.startswith(name + "-"):
                kind = fig.stem[len(name) + 1 :]
                lines += [f"![{name}: {kind}](campaigns/{fig.name})", ""]
    return "\n".join(lines)


# -- safe regions of attraction ------------------------------------------------------------


def _region_text(region: dict) -> str:
    if region.get("family") == "union":
        return f"{len(region.get('members', []))} boxes"
    return region.get("family", "?")


def _data_row(path: Path, doc: dict, label: str) -> str:
    settings = doc.get("settings", {})
    search = settings.get("search") or "grow"
    features = len(doc.get("feature_names", []))
    code = doc.get("code_version", "not recorded")
    return (
        f"| {label} | {doc.get('primitive')} | {doc.get('n_samples')} (seed "
        f"{doc.get('campaign_seed')}) | {search}, {features} features | "
        f"{_region_text(doc.get('region', {}))} | {_rate(doc.get('soundness'))} | "
        f"**{_lower(doc.get('soundness'))}** | {'yes' if doc.get('meets_target') else 'no'} | "
        f"{_fmt(doc.get('coverage', {}).get('rate'))} | {_fmt(doc.get('epsilon'))} | "
        f"{_fmt(doc.get('m'), 1)}, {_fmt(doc.get('alpha_per_s'), 2)} | {code} | "
        f"{_versions(doc.get('stack', {}))} |"
    )


_DATA_HEADER = [
    "| file | primitive | starts (seed) | search | S | held out: in S, succeed "
    "| one-sided 95 % lower | meets target | coverage | ε | M, \u03b1 (1/s) | code "
    "| key versions |",
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
]


def roa_page() -> str:
    lines = [
        "# Safe regions of attraction",
        "",
        '!!! info "Generated page"',
        "    Generated at build time by `docs/gen_results.py` from the data files: the ones",
        "    the primitives load, the candidates kept in `docs/roa/`, and the fresh",
        "    validations in `docs/roa/fresh/`. `mp-ompl roa estimate` writes the data files",
        "    (with the figures shown below) and `mp-ompl roa validate --json` the",
        "    validations. The certificate is P(success | x0 ∈ S) with its one-sided 95 %",
        "    lower bound (see [the certificate's statistics](../concepts/certificate.md)).",
        "",
        "## Installed (the primitives load these)",
        "",
        *_DATA_HEADER,
    ]
    installed = sorted((ROOT / "control" / "data" / "roa").glob("*/*.json"))
    if not installed:  # the data moved: say so rather than print an empty table
        raise FileNotFoundError("no installed RoA data files under control/data/roa/*/")
    for path in installed:
        doc = json.loads(path.read_text())
        lines.append(_data_row(path, doc, f"`{_rel(path)}`"))
    lines += [
        "",
        "Held out: the last third of the starts by trial index, used only to certify "
        "(`FitConfig.holdout_fraction`). Code: the `code_version` the data file records "
        "(`-dirty`: uncommitted changes in that worktree).",
        "",
        "## Candidates and earlier files (`docs/roa/`, not installed)",
        "",
        *_DATA_HEADER,
    ]
    for path in sorted((DOCS / "roa").glob("*.json")):
        doc = json.loads(path.read_text())
        lines.append(_data_row(path, doc, f"`{path.name}`"))
    lines += [
        "",
        "## Fresh validations (`docs/roa/fresh/`)",
        "",
        "Each file is the `--json` output of one `mp-ompl roa validate NAME --data FILE "
        "--samples N --seed SEED --tube-out FILE` run on starts no fit has seen. Which data "
        "file was validated is in the file name (`A-on-seedN`: file A on the starts of "
        "seed N; `NAME-seedN`: the file installed when it ran).",
        "",
        "| run | primitive | fresh starts (seed) | in S, succeed | one-sided 95 % lower "
        "| coverage | within ε at Δt_min | trial errors | file last changed in |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for path in sorted((DOCS / "roa" / "fresh").glob("*.json")):
        doc = json.loads(path.read_text())
        seed = doc.get("exit_tube", {}).get("seed", "?")
        lines.append(
            f"| `{path.name}` | {doc.get('primitive')} | {doc.get('samples')} ({seed}) | "
            f"{_rate(doc.get('soundness'))} | **{_lower(doc.get('soundness'))}** | "
            f"{_fmt(doc.get('coverage', {}).get('rate'))} | "
            f"{_rate(doc.get('within_eps_at_dt_min'))} | {doc.get('trial_errors')} | "
            f"{_git_last_change(path)} |"
        )
    fresh_fig = DOCS / "roa" / "fresh" / "soundness.png"
    if fresh_fig.exists():
        lines += [
            "",
            "![Fresh validations: soundness](../roa/fresh/soundness.png)",
            "",
            "(`benchmarks/plot_fresh_validation.py docs/roa/fresh/*.json --out docs/roa/fresh`.)",
        ]
    lines += [
        "",
        "## Exit tubes of the installed files",
        "",
        "How far each feature strays from the prediction x* after Δt_min, over the fresh "
        "runs in S that succeed (`mp-ompl roa validate NAME --tube-out FILE`), at the "
        "quantile the tube records:",
        "",
    ]
    for path in installed:
        doc = json.loads(path.read_text())
        tube = doc.get("exit_tube")
        if not tube:
            lines += [f"- `{doc.get('primitive')}`: no exit tube", ""]
            continue
        names = tube["feature_names"]
        lines += [
            f"**{doc.get('primitive')}** ({tube.get('n_runs')} runs, seed {tube.get('seed')}, "
            f"quantile {tube.get('quantile')}):",
            "",
            "| | " + " | ".join(f"`{n}`" for n in names) + " |",
            "|---" * (len(names) + 1) + "|",
            "| below | " + " | ".join(_fmt(v, 4) for v in tube["below"]) + " |",
            "| above | " + " | ".join(_fmt(v, 4) for v in tube["above"]) + " |",
            "",
        ]
    tube_fig = DOCS / "roa" / "tubes" / "exit_tubes.png"
    if tube_fig.exists():
        lines += [
            "![Exit tubes](../roa/tubes/exit_tubes.png)",
            "",
            f"(`benchmarks/bench_exit_tubes.py`; figure last changed in "
            f"{_git_last_change(tube_fig)}.)",
            "",
        ]
    lines += ["## Figures of the fits", ""]
    for png in sorted((DOCS / "roa").glob("*_envelope.png")):
        stem = png.name[: -len("_envelope.png")]
        lines += [f"### `{stem}`", "", f"![{stem}: envelope](../roa/{png.name})", ""]
        starts = png.with_name(f"{stem}_starts.png")
        if starts.exists():
            lines += [f"![{stem}: starts](../roa/{starts.name})", ""]
    return "\n".join(lines)


# -- hand-overs ------------------------------------------------------------------------------


def handovers_page() -> str:
    path = DOCS / "handovers" / "handovers.jsonl"
    runs = [json.loads(ln) for ln in path.read_text().splitlines() if ln.strip()]
    lines = [
        "# Hand-overs executed step by step",
        "",
        '!!! info "Generated page"',
        "    Generated at build time by `docs/gen_results.py` from",
        "    `docs/handovers/handovers.jsonl`, written by",
        "    `benchmarks/bench_handovers.py --seeds 10` (paths executed step by step,",
        "    periodic and tube replanning off: at each step's end, was the measured robot",
        "    in the next primitive's S on time, late, or never?). The file records no code",
        f"    version; it was last changed in {_git_last_change(path)}.",
        "",
        "| experiment | runs | succeeded | fell | hand-overs on time | late | missed |",
        "|---|---|---|---|---|---|---|",
    ]
    by_exp: dict[str, list[dict]] = {}
    for r in runs:
        by_exp.setdefault(r["experiment"], []).append(r)
    for name, rs in by_exp.items():
        lines.append(
            f"| {name} | {len(rs)} | {sum(bool(r['success']) for r in rs)} | "
            f"{sum(bool(r['fell']) for r in rs)} | {sum(r['on_time'] for r in rs)} | "
            f"{sum(r['late'] for r in rs)} | {sum(r['missed'] for r in rs)} |"
        )
    lines += [
        "",
        "## Runs",
        "",
        "| experiment | seed | success | replans | first plan | timeline |",
        "|---|---|---|---|---|---|",
    ]
    for r in runs:
        lines.append(
            f"| {r['experiment']} | {r['seed']} | {r['success']} | {r['replans']} | "
            f"{' → '.join(r['first_plan'])} | {' → '.join(r['timeline'])} |"
        )
    fig = DOCS / "handovers" / "handovers.png"
    if fig.exists():
        lines += ["", "![Hand-overs](../handovers/handovers.png)"]
    return "\n".join(lines)


# The changelog lives at the repo root (for readers of the repo); the site shows it as is.
with mkdocs_gen_files.open("changelog.md", "w") as _f:
    _f.write((ROOT / "CHANGELOG.md").read_text())
mkdocs_gen_files.set_edit_path("changelog.md", "../CHANGELOG.md")

for _name, _page in (
    ("campaigns", campaigns_page),
    ("roa", roa_page),
    ("handovers", handovers_page),
):
    with mkdocs_gen_files.open(f"results/{_name}.md", "w") as _f:
        _f.write(_page() + "\n")

"""A campaign report as a web page: ``report.html`` beside ``report.md``.

The page shows what :func:`loco.campaigns.report.write_report` computed: its figures
(success curves, polar plots, recovery times; linked, not redrawn) and its Markdown tables
(converted, not recomputed), and links to the recorded replays of the trials that failed
or used an uncertified move. A trial's replay is found two ways: a table column
``replay_dir`` (a run folder, relative to DIR), or a run folder under ``DIR/replays/``
whose summary says it failed (``success`` false) or whose events hold a switch with
``certified`` false. Each linked folder gets a standalone ``replay.html`` (see
:func:`loco.view.server.write_standalone`), so the links open from disk.
"""

from __future__ import annotations

import html
import json
import re
from collections.abc import Sequence
from pathlib import Path

#: Folder (under the report's DIR) searched for recorded trial replays.
REPLAYS_DIR = "replays"

_STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 16px 24px 40px; color: #222; }
h1 { font-size: 22px; } h2 { font-size: 18px; margin-top: 28px; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: 8px 0 12px; font-size: 13px; }
td, th { border: 1px solid #d8d8d8; padding: 3px 8px; text-align: left; }
th { background: #f1f3f5; }
figure { display: inline-block; margin: 6px 12px 6px 0; vertical-align: top; }
figure img { max-width: 520px; border: 1px solid #ddd; }
figcaption { font-size: 12px; color: #555; }
.none { color: #777; font-style: italic; }
"""


def _inline(text: str) -> str:
    text = html.escape(text)
    text = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", text)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", text)


def markdown_to_html(md: str) -> str:
    """The Markdown subset report.md uses (``#``/``##`` headings, pipe tables, ``-``
    lists, paragraphs) as HTML."""
    out: list[str] = []
    lines = md.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append(lines[i])
                i += 1
            cells = [[c.strip() for c in r.strip().strip("|").split("|")] for r in rows]
            body = [r for r in cells if not all(re.fullmatch(r":?-+:?", c) for c in r)]
            out.append("<table>")
            for k, row in enumerate(body):
                tag = "th" if k == 0 else "td"
                out.append("<tr>" + "".join(f"<{tag}>{_inline(c)}</{tag}>" for c in row) + "</tr>")
            out.append("</table>")
            continue
        if line.startswith("- "):
            out.append("<ul>")
            while i < len(lines) and lines[i].startswith("- "):
                out.append(f"<li>{_inline(lines[i][2:])}</li>")
                i += 1
            out.append("</ul>")
            continue
        m = re.match(r"(#{1,4}) (.*)", line)
        if m:
            level = len(m.group(1))
            out.append(f"<h{level}>{_inline(m.group(2))}</h{level}>")
        elif line.strip():
            out.append(f"<p>{_inline(line)}</p>")
        i += 1
    return "\n".join(out)


def _run_is_flagged(folder: Path) -> str | None:
    """Why a recorded trial is linked (``failed``, ``uncertified move``), None if not."""
    try:
        summary = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    reasons = []
    if summary.get("success") is False:
        reasons.append("failed")
    try:
        for line in (folder / "events.jsonl").read_text().splitlines():
            if '"certified": false' in line or '"certified":false' in line:
                reasons.append("uncertified move")
                break
    except OSError:
        pass
    return ", ".join(reasons) or None


def recorded_replays(directory: Path, table=None) -> list[tuple[str, Path, str]]:
    """(label, run folder, why) of the recorded replays of failed or uncertified trials."""
    found: dict[Path, tuple[str, Path, str]] = {}
    if table is not None and "replay_dir" in getattr(table, "columns", ()):
        for _, row in table[table["replay_dir"].notna()].iterrows():
            folder = (directory / str(row["replay_dir"])).resolve()
            why = _run_is_flagged(folder)
            if why:
                label = " ".join(str(row.get(k, "")) for k in ("campaign", "method", "seed"))
                found[folder] = (label.strip(), folder, why)
    root = directory / REPLAYS_DIR
    if root.is_dir():
        for folder in sorted(p for p in root.iterdir() if (p / "summary.json").is_file()):
            why = _run_is_flagged(folder)
            if why and folder.resolve() not in found:
                found[folder.resolve()] = (folder.name, folder, why)
    return list(found.values())


def write_report_html(
    directory: Path, markdown_path: Path, figures: Sequence[Path], table=None
) -> Path:
    """Write ``directory/report.html`` from the report's Markdown and figures; returns it.

    Args:
        directory: the report's DIR (figures are linked relative to it).
        markdown_path: report.md as :func:`loco.campaigns.report.write_report` wrote it.
        figures: the figure files it wrote (PNG).
        table: the campaign table it read (for a ``replay_dir`` column), if any.
    """
    from loco.view.server import write_standalone

    directory = Path(directory)
    by_campaign: dict[str, list[Path]] = {}
    for fig in figures:
        by_campaign.setdefault(Path(fig).stem.rsplit("-", 1)[0], []).append(Path(fig))
    # report.md is one "## campaign" section per campaign: each gets its figures below.
    sections = re.split(r"(?m)^(?=## )", markdown_path.read_text())
    body = []
    for section in sections:
        body.append(markdown_to_html(section))
        m = re.match(r"## (\S+)", section)
        for p in by_campaign.get(m.group(1), []) if m else []:
            rel = html.escape(p.relative_to(directory).as_posix())
            body.append(
                f'<figure><img src="{rel}" alt="{rel}"><figcaption>{rel}</figcaption></figure>'
            )
    links = []
    for label, folder, why in recorded_replays(directory, table):
        try:
            page = write_standalone(folder)
        except Exception as e:  # a broken recording: say so in the page, keep the report
            text = f"{label} ({why}): replay unreadable: {e}"
            links.append(f"<li>{html.escape(text)}</li>")
            continue
        rel = html.escape(Path(page).resolve().relative_to(directory.resolve()).as_posix())
        links.append(f'<li><a href="{rel}">{html.escape(label)}</a> ({html.escape(why)})</li>')
    replays = (
        "<ul>" + "".join(links) + "</ul>"
        if links
        else '<p class="none">No replays recorded for failed or uncertified trials (a run '
        f"folder under {REPLAYS_DIR}/ or a replay_dir column adds them).</p>"
    )
    head, *rest = body
    page = (
        '<!doctype html><html lang="en"><head><meta charset="utf-8">'
        f"<title>Robustness campaigns</title><style>{_STYLE}</style></head><body>\n"
        f"{head}\n<section id='replays'><h2>Replays of failed and uncertified trials</h2>"
        f"{replays}</section>\n<section id='campaigns'>{''.join(rest)}</section>\n"
        "</body></html>\n"
    )
    path = directory / "report.html"
    path.write_text(page)
    return path

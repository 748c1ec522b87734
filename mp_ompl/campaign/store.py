"""The campaign table on disk: Parquet parts written as trials finish, one file at the end.

A run writes ``<out>.parts/part-NNNNNN.parquet`` every few results or seconds, so a run
that dies keeps what it finished; the last step merges everything into ``<out>``
(written to a temporary name, then renamed) and removes the parts. Reading merges
``<out>`` and any parts, so a resumed run sees every trial that ever finished. The input
column names travel in the Parquet schema metadata, so a table read back has the column
order it was written with; the final file also records the code and the installed stack
that wrote it (:func:`stack_of`).
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from mp_ompl.errors import SolverError
from mp_ompl.provenance import code_version, stack_versions

#: Columns every campaign table has, besides the trial's inputs and outputs.
TRIAL, SEED, ERROR, WALL = "trial", "seed", "error", "wall_s"
RESERVED = (TRIAL, SEED, ERROR, WALL)
_META_INPUTS = b"mp_ompl.campaign.inputs"
_META_STACK = b"mp_ompl.campaign.stack"


def parts_dir(out_path: Path) -> Path:
    """Where the incremental parts of ``out_path`` live."""
    return out_path.with_name(out_path.name + ".parts")


def _with_inputs(table: pa.Table, input_names: Sequence[str]) -> pa.Table:
    meta = dict(table.schema.metadata or {})
    meta[_META_INPUTS] = json.dumps(list(input_names)).encode()
    return table.replace_schema_metadata(meta)


def input_names_of(table: pa.Table) -> list[str]:
    """The input column names recorded in a table's metadata ([] when absent)."""
    raw = (table.schema.metadata or {}).get(_META_INPUTS)
    return list(json.loads(raw)) if raw else []


def records_to_table(records: Sequence[Mapping[str, Any]]) -> pa.Table:
    """An Arrow table whose columns are the union of the records' keys (missing: null).

    (``pa.Table.from_pylist`` takes its columns from the first record only.)
    """
    names: dict[str, None] = {}
    for r in records:
        names.update(dict.fromkeys(r))
    return pa.Table.from_pydict({n: [r.get(n) for r in records] for n in names})


def write_part(
    out_path: Path, records: Sequence[Mapping[str, Any]], input_names: Sequence[str]
) -> Path:
    """Write ``records`` as a new part of ``out_path``; returns the part's path."""
    folder = parts_dir(out_path)
    folder.mkdir(parents=True, exist_ok=True)
    n = len(list(folder.glob("part-*.parquet")))
    path = folder / f"part-{n:06d}.parquet"
    while path.exists():  # a part left by an earlier run
        n += 1
        path = folder / f"part-{n:06d}.parquet"
    tmp = path.with_name(path.name + ".tmp")
    pq.write_table(_with_inputs(records_to_table(records), input_names), tmp)
    os.replace(tmp, path)
    return path


def read_tables(out_path: Path) -> list[pa.Table]:
    """The final table of ``out_path`` (if any) and every part left next to it.

    Raises:
        SolverError: a file that pyarrow cannot read (named in the message).
    """
    files = [out_path] if out_path.exists() else []
    folder = parts_dir(out_path)
    if folder.is_dir():
        files += sorted(folder.glob("part-*.parquet"))
    tables = []
    for f in files:
        try:
            tables.append(pq.read_table(f))
        except (OSError, pa.ArrowException) as e:
            raise SolverError("pyarrow", f"cannot read {f}: {e}") from e
    return tables


def merge(tables: Iterable[pa.Table], input_names: Sequence[str]) -> pa.Table:
    """One table sorted by trial, columns ``trial, seed, <inputs>, <outputs sorted>, error,
    wall_s``; a trial present twice (a part and the final file) is kept once.

    The result does not depend on how the rows were split into parts or in what order
    they finished.
    """
    tables = [t.replace_schema_metadata(None) for t in tables if t.num_rows]
    if not tables:
        empty = pa.table({c: pa.array([], pa.int64()) for c in (TRIAL, SEED)})
        return _with_inputs(empty, input_names)
    table = pa.concat_tables(tables, promote_options="permissive").sort_by(TRIAL)
    trials = table.column(TRIAL).to_numpy()
    keep = [0] + [i for i in range(1, len(trials)) if trials[i] != trials[i - 1]]
    if len(keep) < len(trials):
        table = table.take(pa.array(keep))
    fixed = {*RESERVED, *input_names}
    outputs = sorted(c for c in table.column_names if c not in fixed)
    order = [TRIAL, SEED, *input_names, *outputs, ERROR, WALL]
    for c in (ERROR, WALL):
        if c not in table.column_names:
            table = table.append_column(c, pa.nulls(table.num_rows, pa.string()))
    return _with_inputs(table.select(order), input_names)


def write_final(out_path: Path, table: pa.Table) -> None:
    """Write the merged table atomically and remove the parts it absorbed."""
    out_path.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_path.with_name(out_path.name + ".tmp")
    meta = dict(table.schema.metadata or {})
    stack = {"code": code_version(), "distributions": stack_versions()}
    meta[_META_STACK] = json.dumps(stack).encode()
    pq.write_table(table.replace_schema_metadata(meta), tmp)
    os.replace(tmp, out_path)
    folder = parts_dir(out_path)
    if folder.is_dir():
        shutil.rmtree(folder)


def stack_of(path: str | os.PathLike[str]) -> dict[str, Any]:
    """{"code": ..., "distributions": {name: version}} of the run that wrote the final
    table at ``path`` ({} for a table written before this was recorded).

    Raises:
        SolverError: a file pyarrow cannot read.
    """
    try:
        meta = pq.read_schema(path).metadata or {}
    except (OSError, pa.ArrowException) as e:
        raise SolverError("pyarrow", f"cannot read {path}: {e}") from e
    raw = meta.get(_META_STACK)
    return json.loads(raw) if raw else {}


def to_frame(table: pa.Table) -> pd.DataFrame:
    """The pandas view of a campaign table (list columns become object columns of arrays)."""
    return table.to_pandas()


def read_campaign(path: str | os.PathLike[str]) -> pd.DataFrame:
    """A campaign table (with the parts of an unfinished run merged in), sorted by trial.

    Raises:
        SolverError: a file pyarrow cannot read.
    """
    tables = read_tables(Path(path))
    names = input_names_of(tables[0]) if tables else []
    return to_frame(merge(tables, names))

"""The sweep table: a row per point, a column per parameter and output; CSV and Parquet.

Columns, in order: ``point`` (the index), ``point_key`` (the content hash that resume
uses), the swept parameters (their dotted keys), ``exit_code``, ``status``, ``reason``,
then the outputs in the order they first appear going down the points, then the
tracked branches (``<plane>.branch_<k>.omega`` [rad/s], ``.mac`` [-], ``.nodes``).
Rows are sorted by point, so the table does not depend on the order the points
finished in. Numbers are written with Python's shortest exact repr, booleans as
``true``/``false``, a missing value as an empty cell. Both files are written through
a temporary file and a rename: an interrupted write leaves the previous table.
"""

from __future__ import annotations

import csv
import io
import math
import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from fem_tether.results import atomic_write_text

FIXED_COLUMNS = ("point", "point_key")
STATUS_COLUMNS = ("exit_code", "status", "reason")


def columns(rows: Sequence[Mapping[str, Any]], parameters: Sequence[str]) -> list[str]:
    """The table's columns: fixed, parameters, status, then the rest by first appearance."""
    head = [*FIXED_COLUMNS, *parameters, *STATUS_COLUMNS]
    seen = dict.fromkeys(head)
    for row in rows:
        for name in row:
            seen.setdefault(name)
    return list(seen)


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def csv_text(rows: Sequence[Mapping[str, Any]], names: Sequence[str]) -> str:
    """The table as CSV text (header and one line per row)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    for row in rows:
        writer.writerow([_cell(row.get(name)) for name in names])
    return buffer.getvalue()


def write_csv(path: Path, rows: Sequence[Mapping[str, Any]], names: Sequence[str]) -> Path:
    """Write the CSV table atomically."""
    atomic_write_text(Path(path), csv_text(rows, names))
    return Path(path)


def parquet_available() -> bool:
    """Whether pyarrow is installed (the ``fem-tether[parquet]`` extra)."""
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def _column(values: list) -> list:
    """One column for Arrow: NaN as null; ints with floats as floats."""
    clean = [None if isinstance(v, float) and not math.isfinite(v) else v for v in values]
    kinds = {type(v) for v in clean if v is not None}
    if kinds == {int, float}:
        clean = [None if v is None else float(v) for v in clean]
    elif len(kinds) > 1:
        clean = [None if v is None else _cell(v) for v in clean]
    return clean


def write_parquet(path: Path, rows: Sequence[Mapping[str, Any]], names: Sequence[str]) -> Path:
    """Write the table as Parquet atomically (needs pyarrow)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({name: _column([row.get(name) for row in rows]) for name in names})
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path

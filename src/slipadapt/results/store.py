"""Writing results to disk so that nothing is ever half-written.

Every file is written to a temporary sibling and moved into place with
:func:`os.replace`, which is atomic on POSIX file systems: a reader (or a
crash) sees either the old file or the complete new one.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import InputError

TABLE_SUFFIXES = (".csv", ".parquet")


def atomic_write(path: Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp)`` on a temporary file next to ``path``, then move it onto ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _jsonable(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if hasattr(obj, "to_dict"):
        return obj.to_dict()
    raise TypeError(f"cannot serialise {type(obj).__name__}")


def dumps_json(obj) -> str:
    """JSON text with sorted keys, as printed by ``--json`` and stored on disk."""
    return json.dumps(obj, sort_keys=True, default=_jsonable, allow_nan=True)


def write_json(path: Path, obj) -> Path:
    """Atomically write ``obj`` as JSON (sorted keys, indented)."""
    text = json.dumps(obj, sort_keys=True, indent=1, default=_jsonable)
    return atomic_write(path, lambda tmp: tmp.write_text(text + "\n"))


def check_table_path(path: Path) -> Path:
    """Raise :class:`InputError` unless ``path`` ends in .csv or .parquet."""
    path = Path(path)
    if path.suffix.lower() not in TABLE_SUFFIXES:
        raise InputError(f"table file must end in .csv or .parquet, got {str(path)!r}")
    return path


def write_table(path: Path, columns: dict[str, np.ndarray], metadata: dict | None = None) -> Path:
    """Atomically write a table of equal-length columns as CSV or Parquet (by suffix).

    Parquet files carry ``metadata`` as JSON under the schema key ``slipadapt``.
    """
    import pyarrow as pa

    path = check_table_path(path)
    table = pa.table({name: np.asarray(col) for name, col in columns.items()})
    if path.suffix.lower() == ".parquet":
        import pyarrow.parquet as pq

        if metadata is not None:
            table = table.replace_schema_metadata({"slipadapt": dumps_json(metadata)})
        return atomic_write(path, lambda tmp: pq.write_table(table, tmp))
    import pyarrow.csv as pacsv

    return atomic_write(path, lambda tmp: pacsv.write_csv(table, tmp))


def read_table(path: Path) -> tuple[dict[str, np.ndarray], dict]:
    """Read a table written by :func:`write_table`: (columns, metadata)."""
    path = Path(path)
    if path.suffix.lower() == ".parquet":
        import pyarrow.parquet as pq

        table = pq.read_table(path)
        raw = (table.schema.metadata or {}).get(b"slipadapt")
        meta = json.loads(raw) if raw else {}
    else:
        import pyarrow.csv as pacsv

        table, meta = pacsv.read_csv(path), {}
    return {name: table.column(name).to_numpy() for name in table.column_names}, meta

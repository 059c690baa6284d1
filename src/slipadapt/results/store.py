"""Writing results to disk so that nothing is ever half-written, and reading them back checked.

Every file is written to a temporary sibling (``.NAME.XXXXXXXX.tmp``, created
with mode 0666 less the umask, as any other tool would) and moved into place
with :func:`os.replace`, which is atomic on POSIX file systems: a reader (or a
crash) sees either the old file or the complete new one. A write that fails
(a full disk, a read-only directory) removes its temporary file and raises
:class:`StorageError`, one line naming the file and the cause.

Every Parquet table carries, besides its provenance, an integrity record
(``slipadapt_integrity`` in the schema metadata: row count, column types and
a SHA-256 of the column data, :func:`content_digest`); :func:`read_table`
checks it, so a table damaged on disk raises :class:`DamagedResult` instead
of being used. A table or JSON file whose content would not change (only
``created_utc`` or the ``seconds`` a computation took differ) is not rewritten.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import InputError, SlipadaptError, quote, quote_path

TABLE_SUFFIXES = (".csv", ".parquet")
INTEGRITY_KEY = b"slipadapt_integrity"
"""Schema metadata key of a Parquet table's integrity record."""
VOLATILE_KEYS = ("created_utc", "seconds")
"""Keys that differ between two runs making the same result: when it was made and how long that took.
A file that differs from the one on disk only there is not rewritten (it keeps the first run's)."""
TEMP_SUFFIX = ".tmp"


class StorageError(SlipadaptError):
    """A file could not be written or read (full disk, permissions, ...); the message names it."""


class DamagedResult(SlipadaptError):
    """A stored result is missing, unreadable, or does not match its checksum or its settings."""


def _cause(e: BaseException) -> str:
    if isinstance(e, OSError) and e.strerror:
        return e.strerror
    return quote(str(e) or type(e).__name__)


def temp_path(path: Path) -> Path:
    """A fresh temporary sibling of ``path`` (``.NAME.XXXXXXXX.tmp``)."""
    return path.parent / f".{path.name}.{secrets.token_hex(4)}{TEMP_SUFFIX}"


def is_temp(path: Path) -> bool:
    """Whether ``path`` is a temporary file left by :func:`atomic_write` (for example by a killed run)."""
    name = Path(path).name
    return name.startswith(".") and name.endswith(TEMP_SUFFIX) and len(name.split(".")) >= 4


def remove_temps(directory: Path) -> int:
    """Delete temporary files left in ``directory`` by killed writers; returns how many.

    Call only while holding the directory's lock (:mod:`slipadapt.results.lock`),
    so that no live writer's file is removed.
    """
    removed = 0
    try:
        entries = list(Path(directory).iterdir())
    except OSError:
        return 0
    for p in entries:
        if is_temp(p) and p.is_file():
            try:
                p.unlink()
                removed += 1
            except OSError:
                pass
    return removed


def make_dir(path: Path) -> Path:
    """``mkdir -p path``, raising :class:`StorageError` naming it on failure."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise StorageError(f"cannot create directory {quote_path(str(path))}: {_cause(e)}") from None
    return path


def atomic_write(path: Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp)`` on a temporary file next to ``path``, then move it onto ``path``.

    The temporary file is removed on every exit path (errors and interrupts
    included); an :class:`OSError` becomes a :class:`StorageError`.
    """
    path = Path(path)
    make_dir(path.parent)
    tmp = temp_path(path)
    try:
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            os.close(fd)
            write(tmp)
            with open(tmp, "rb+") as f:
                os.fsync(f.fileno())
            os.replace(tmp, path)
        except OSError as e:
            raise StorageError(f"cannot write {quote_path(str(path))}: {_cause(e)}") from None
    except BaseException:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass
        raise
    return path


def write_bytes(path: Path, data: bytes) -> Path:
    """Atomically write ``data`` to ``path``, unless the file already holds exactly these bytes."""
    path = Path(path)
    try:
        if path.is_file() and path.stat().st_size == len(data) and path.read_bytes() == data:
            return path
    except OSError:
        pass
    return atomic_write(path, lambda tmp: tmp.write_bytes(data))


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


def _stable(obj):
    """``obj`` without its :data:`VOLATILE_KEYS`, at any depth (for "would the content change?")."""
    if isinstance(obj, dict):
        return {k: _stable(v) for k, v in obj.items() if k not in VOLATILE_KEYS}
    if isinstance(obj, list):
        return [_stable(v) for v in obj]
    return obj


def read_json(path: Path) -> dict:
    """Read a JSON file written by :func:`write_json`; :class:`DamagedResult` naming it if missing or invalid."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise DamagedResult(f"{quote_path(str(path))} is missing") from None
    except OSError as e:
        raise StorageError(f"cannot read {quote_path(str(path))}: {_cause(e)}") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DamagedResult(f"{quote_path(str(path))} is not valid JSON ({quote(str(e), 60)})") from None


def write_json(path: Path, obj) -> Path:
    """Atomically write ``obj`` as JSON (sorted keys, indented); unchanged content is not rewritten."""
    path = Path(path)
    text = json.dumps(obj, sort_keys=True, indent=1, default=_jsonable)
    if path.is_file():
        try:
            if _stable(json.loads(path.read_text())) == _stable(json.loads(text)):
                return path
        except (OSError, ValueError):
            pass
    return atomic_write(path, lambda tmp: tmp.write_text(text + "\n"))


def check_table_path(path: Path) -> Path:
    """Raise :class:`InputError` unless ``path`` ends in .csv or .parquet."""
    path = Path(path)
    if path.suffix.lower() not in TABLE_SUFFIXES:
        raise InputError(f"table file must end in .csv or .parquet, got {quote_path(str(path))!r}")
    return path


def content_digest(columns: dict[str, np.ndarray]) -> str:
    """SHA-256 over every column's name, dtype, length and bytes, in order (the integrity checksum)."""
    h = hashlib.sha256()
    for name, col in columns.items():
        col = np.asarray(col)
        kind = _dtype_name(col)
        if kind == "str":
            data = "\x1f".join(map(str, col.tolist())).encode()
        else:
            data = np.ascontiguousarray(col).tobytes()
        h.update(f"{name}\x1e{kind}\x1e{col.size}\x1e".encode())
        h.update(data)
    return h.hexdigest()


def _dtype_name(col: np.ndarray) -> str:
    return "str" if col.dtype.kind in "OUS" else col.dtype.str


def integrity(columns: dict[str, np.ndarray]) -> dict:
    """The integrity record of a table: rows, column dtypes (text as ``str``) and :func:`content_digest`."""
    rows = len(next(iter(columns.values()))) if columns else 0
    return {"rows": int(rows), "dtypes": {k: _dtype_name(np.asarray(v)) for k, v in columns.items()},
            "sha256": content_digest(columns)}


def _unchanged_parquet(path: Path, record: dict, metadata: dict | None) -> bool:
    import pyarrow.parquet as pq

    if not path.is_file():
        return False
    try:
        meta = pq.read_schema(path).metadata or {}
        old_record = json.loads(meta.get(INTEGRITY_KEY, b"null"))
        old_meta = json.loads(meta.get(b"slipadapt", b"null"))
    except Exception:  # a damaged file is rewritten
        return False
    new_meta = None if metadata is None else json.loads(dumps_json(metadata))
    return old_record == record and _stable(old_meta) == _stable(new_meta)


def write_table(path: Path, columns: dict[str, np.ndarray], metadata: dict | None = None) -> Path:
    """Atomically write a table of equal-length columns as CSV or Parquet (by suffix).

    Parquet files carry ``metadata`` as JSON under the schema key ``slipadapt``
    and the integrity record (:func:`integrity`) under ``slipadapt_integrity``;
    a Parquet file that already holds the same content is not rewritten.
    """
    import pyarrow as pa

    path = check_table_path(path)
    columns = {name: np.asarray(col) for name, col in columns.items()}
    table = pa.table(columns)
    if path.suffix.lower() == ".parquet":
        import pyarrow.parquet as pq

        record = integrity(columns)
        if _unchanged_parquet(path, record, metadata):
            return path
        schema_meta = {INTEGRITY_KEY: json.dumps(record, sort_keys=True).encode()}
        if metadata is not None:
            schema_meta[b"slipadapt"] = dumps_json(metadata).encode()
        table = table.replace_schema_metadata(schema_meta)
        return atomic_write(path, lambda tmp: pq.write_table(table, tmp))
    import pyarrow.csv as pacsv

    return atomic_write(path, lambda tmp: pacsv.write_csv(table, tmp))


def read_table(path: Path, verify: bool = True) -> tuple[dict[str, np.ndarray], dict]:
    """Read a table written by :func:`write_table`: (columns, metadata).

    With ``verify``, a Parquet table's integrity record is checked: a table
    that is missing, unreadable, has no record, or whose rows, types or
    checksum differ from it raises :class:`DamagedResult` naming the file.
    """
    path = Path(path)
    if not path.is_file():
        raise DamagedResult(f"{quote_path(str(path))} is missing")
    try:
        if path.suffix.lower() == ".parquet":
            import pyarrow.parquet as pq

            table = pq.read_table(path)
            schema_meta = table.schema.metadata or {}
            raw = schema_meta.get(b"slipadapt")
            meta = json.loads(raw) if raw else {}
            record = json.loads(schema_meta[INTEGRITY_KEY]) if INTEGRITY_KEY in schema_meta else None
        else:
            import pyarrow.csv as pacsv

            table, meta, record = pacsv.read_csv(path), {}, None
        columns = {name: table.column(name).to_numpy() for name in table.column_names}
    except OSError as e:
        if not isinstance(e, FileNotFoundError) and getattr(e, "errno", None) is not None:
            raise StorageError(f"cannot read {quote_path(str(path))}: {_cause(e)}") from None
        raise DamagedResult(f"{quote_path(str(path))} is damaged and cannot be read ({_cause(e)})") from None
    except Exception as e:  # pyarrow raises several types for a corrupt file
        raise DamagedResult(f"{quote_path(str(path))} is damaged and cannot be read ({_cause(e)})") from None
    if verify and path.suffix.lower() == ".parquet":
        if record is None:
            if not meta.get("slipadapt_version"):
                raise DamagedResult(f"{quote_path(str(path))} has no integrity record; it was not written by "
                                    "slipadapt or has been rewritten")
            import warnings

            from ..errors import SlipadaptWarning

            warnings.warn(f"{quote_path(str(path))} was written by slipadapt {meta['slipadapt_version']}, before "
                          "tables carried checksums; its rows are checked but its content cannot be verified",
                          SlipadaptWarning, stacklevel=2)
        elif record != integrity(columns):
            raise DamagedResult(f"{quote_path(str(path))} is damaged: its content does not match its checksum")
    return columns, meta


def check_rows(path: Path, columns: dict[str, np.ndarray], keys: dict[str, np.ndarray],
               dtypes: dict | None = None) -> None:
    """Raise :class:`DamagedResult` unless ``columns`` hold exactly the ``keys`` (in order) and ``dtypes``.

    Used by the loaders to check a table's rows against the settings it
    records (the grid, the rule sets), beyond its checksum.
    """
    for name, want in keys.items():
        got = columns.get(name)
        if got is None or got.shape != want.shape or not np.array_equal(got, want):
            raise DamagedResult(f"{quote_path(str(path))} does not hold the rows its settings call for "
                                f"(column {name!r})")
    for name, dtype in (dtypes or {}).items():
        got = columns.get(name)
        if got is None or got.dtype != np.dtype(dtype) or got.shape[0] != len(next(iter(keys.values()))):
            raise DamagedResult(f"{quote_path(str(path))}: column {name!r} is missing or not of type "
                                f"{np.dtype(dtype).name}")


def loader(what: str):
    """Decorate ``load_x(path)`` so that a malformed stored result raises :class:`DamagedResult` naming it.

    Missing keys, wrong types or shapes inside a file that did read
    (``KeyError``, ``TypeError``, ``ValueError``, ``IndexError``) become one
    line saying which result is damaged, instead of a traceback.
    """
    import functools

    def wrap(fn):
        @functools.wraps(fn)
        def load(path, *args, **kwargs):
            try:
                return fn(path, *args, **kwargs)
            except SlipadaptError as e:
                if isinstance(e, (DamagedResult, StorageError)):
                    raise
                raise DamagedResult(f"the {what} in {quote_path(str(path))} is damaged ({e})") from None
            except (KeyError, TypeError, ValueError, IndexError, AttributeError) as e:
                raise DamagedResult(f"the {what} in {quote_path(str(path))} is damaged or incomplete "
                                    f"({type(e).__name__}: {quote(str(e), 60)})") from None
        return load
    return wrap

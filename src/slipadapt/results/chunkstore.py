"""A resumable directory of result chunks, each checked before it is used.

A long run is split into numbered chunks. Each finished chunk is one Parquet
file, written atomically, so a run killed at any moment (SIGKILL included)
leaves only whole chunks behind; running the same command again computes
only the missing ones.

The directory's ``manifest.json`` records the settings that determine the
results; opening the store with different settings is refused
(:class:`StoreMismatch`). The manifest is written with the first chunk, so
a run refused before it computed anything leaves no store behind.

Every chunk records, in its schema metadata, the SHA-256 of the settings
that made it and its own index, and its integrity record (rows, column
types, checksum of its data; :mod:`slipadapt.results.store`). When the store
is opened every chunk is verified (:meth:`ChunkStore.verify`):

* a chunk that is unreadable, fails its checksum, lacks the record, or does
  not hold exactly the rows its index should hold is *damaged*: it is renamed
  to ``chunk-NNNNNN.parquet.damaged`` (kept, not deleted), a warning is
  issued, and the chunk is computed again;
* a valid chunk made with other settings (copied from another run, or left
  by a run whose manifest was deleted) is *foreign*: the run is refused, as
  for a manifest of other settings, so that no result is overwritten.

Either way no bad chunk ever goes into a result. ``docs/formats.md``
describes the scheme; the caller holds the directory's lock
(:mod:`slipadapt.results.lock`) while it uses the store.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import SlipadaptError, SlipadaptWarning, quote_path
from .store import DamagedResult, StorageError, dumps_json, read_json, read_table, write_json, write_table

MANIFEST = "manifest.json"
DAMAGED_SUFFIX = ".damaged"


class StoreMismatch(SlipadaptError):
    """An output directory holds results made with different settings."""


class DamagedChunk(SlipadaptWarning):
    """A chunk failed its checks; it was set aside and is computed again."""


def _normal(obj) -> dict:
    return json.loads(dumps_json(obj))


def settings_digest(manifest: dict) -> str:
    """SHA-256 of a manifest's canonical JSON: the fingerprint every chunk of the store carries."""
    return hashlib.sha256(dumps_json(_normal(manifest)).encode()).hexdigest()


class ChunkStore:
    """Numbered Parquet chunks under ``root`` with a manifest of the settings behind them.

    Parameters
    ----------
    root : Path
        The store's directory (created with the first chunk).
    manifest : dict
        The settings that determine the results.
    expected : callable, optional
        ``expected(index)`` gives the key columns chunk ``index`` must hold
        (for a sweep, its rule and start indices), to check a chunk's rows.
    columns : dict, optional
        Column name → numpy dtype every chunk must have.
    """

    def __init__(self, root: Path, manifest: dict, expected: Callable[[int], dict] | None = None,
                 columns: dict | None = None):
        self.root = Path(root)
        self.manifest = _normal(manifest)
        self.settings_sha256 = settings_digest(self.manifest)
        self.expected = expected
        self.columns = {k: np.dtype(v).str for k, v in (columns or {}).items()}
        self._manifest_written = False
        path = self.root / MANIFEST
        if path.exists():
            try:
                existing = read_json(path)
            except DamagedResult:
                raise StoreMismatch(f"{quote_path(str(path))} is not a valid manifest; use another directory") from None
            if isinstance(existing, dict) and existing.get("format", 1) < self.manifest.get("format", 1):
                raise StoreMismatch(
                    f"{quote_path(str(self.root))} was written by an older slipadapt (store format "
                    f"{existing.get('format', 1)}, without checksums); finish it with that version, or remove it")
            if existing != self.manifest:
                keys = sorted(k for k in set(existing) | set(self.manifest)
                              if existing.get(k) != self.manifest.get(k))
                raise StoreMismatch(
                    f"{quote_path(str(self.root))} holds results made with different settings ({', '.join(keys)}); "
                    "use another directory or remove it")
            self._manifest_written = True

    def path(self, index: int) -> Path:
        """File of chunk ``index``."""
        return self.root / f"chunk-{index:06d}.parquet"

    def done(self, index: int) -> bool:
        """Whether chunk ``index`` has been written (files appear only when complete)."""
        return self.path(index).exists()

    def completed(self) -> list[int]:
        """Indices of the chunks written so far."""
        out = []
        for p in self.root.glob("chunk-*.parquet"):
            try:
                out.append(int(p.stem.split("-")[1]))
            except ValueError:
                continue
        return sorted(out)

    def _ensure_manifest(self) -> None:
        if not self._manifest_written:
            write_json(self.root / MANIFEST, self.manifest)
            self._manifest_written = True

    def write(self, index: int, columns: dict[str, np.ndarray]) -> None:
        """Write chunk ``index`` atomically, with the settings fingerprint and its checksum."""
        self._ensure_manifest()
        write_table(self.path(index), columns,
                    metadata={"chunk": int(index), "settings_sha256": self.settings_sha256})

    def _check(self, index: int) -> dict[str, np.ndarray]:
        """Chunk ``index`` if it passes every check; :class:`DamagedResult` or :class:`StoreMismatch` if not."""
        path = self.path(index)
        cols, meta = read_table(path)
        if meta.get("settings_sha256") != self.settings_sha256:
            if "settings_sha256" in meta:
                raise StoreMismatch(f"{quote_path(str(path))} was made with different settings than this run; "
                                    "remove it or use another directory")
            raise DamagedResult(f"{quote_path(str(path))} records no settings")
        if meta.get("chunk") != index:
            raise DamagedResult(f"{quote_path(str(path))} holds chunk {meta.get('chunk')!r}, not {index}")
        for name, dtype in self.columns.items():
            if name not in cols or cols[name].dtype.str != dtype:
                raise DamagedResult(f"{quote_path(str(path))} lacks column {name!r} of type {dtype}")
        if self.expected is not None:
            for name, want in self.expected(index).items():
                if not np.array_equal(cols.get(name), want):
                    raise DamagedResult(f"{quote_path(str(path))} does not hold the rows of chunk {index}")
        return cols

    def verify(self, n_chunks: int) -> list[int]:
        """Check every chunk written so far; set damaged ones aside (with a warning); return those still to run.

        Raises :class:`StoreMismatch` if a chunk was made with other settings.
        """
        todo = []
        for c in range(n_chunks):
            if not self.done(c):
                todo.append(c)
                continue
            try:
                self._check(c)
            except DamagedResult as e:
                self._set_aside(c, str(e))
                todo.append(c)
        for c in self.completed():
            if c >= n_chunks:
                self._set_aside(c, f"{self.path(c)} is beyond the {n_chunks} chunks of this run")
        return todo

    def _set_aside(self, index: int, reason: str) -> None:
        path = self.path(index)
        target = path.with_name(path.name + DAMAGED_SUFFIX)
        try:
            path.replace(target)
        except OSError as e:
            raise StorageError(f"cannot set aside damaged chunk {quote_path(str(path))}: {e.strerror}") from None
        warnings.warn(f"{reason}; moved to {target.name} and computed again", DamagedChunk, stacklevel=3)

    def read(self, index: int) -> dict[str, np.ndarray]:
        """Read chunk ``index``, checked (:class:`DamagedResult` if it fails a check)."""
        return self._check(index)

    def finish(self) -> None:
        """Make sure the manifest is on disk (a store whose chunks all existed already)."""
        self._ensure_manifest()

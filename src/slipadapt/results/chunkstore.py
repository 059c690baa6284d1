"""A resumable directory of result chunks.

A long run is split into numbered chunks. Each finished chunk is one Parquet
file, written atomically, so a run killed at any moment (SIGKILL included)
leaves only whole chunks behind; running the same command again computes
only the missing ones. The directory's ``manifest.json`` records the settings
that determine the results; opening the store with different settings is
refused, so results of different runs are never mixed.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import SlipadaptError
from .store import read_table, write_json, write_table

MANIFEST = "manifest.json"


class StoreMismatch(SlipadaptError):
    """An output directory holds results made with different settings."""


def _normal(obj) -> dict:
    from .store import dumps_json

    return json.loads(dumps_json(obj))


class ChunkStore:
    """Numbered Parquet chunks under ``root`` with a manifest of the settings behind them."""

    def __init__(self, root: Path, manifest: dict):
        self.root = Path(root)
        self.manifest = _normal(manifest)
        path = self.root / MANIFEST
        if path.exists():
            try:
                existing = json.loads(path.read_text())
            except json.JSONDecodeError:
                raise StoreMismatch(f"{path} is not a valid manifest; use another directory") from None
            if existing != self.manifest:
                keys = sorted(k for k in set(existing) | set(self.manifest)
                              if existing.get(k) != self.manifest.get(k))
                raise StoreMismatch(
                    f"{self.root} holds results made with different settings ({', '.join(keys)}); "
                    "use another directory or remove it")
        else:
            self.root.mkdir(parents=True, exist_ok=True)
            write_json(path, self.manifest)

    def path(self, index: int) -> Path:
        """File of chunk ``index``."""
        return self.root / f"chunk-{index:06d}.parquet"

    def done(self, index: int) -> bool:
        """Whether chunk ``index`` has been written (files appear only when complete)."""
        return self.path(index).exists()

    def completed(self) -> list[int]:
        """Indices of the chunks written so far."""
        return sorted(int(p.stem.split("-")[1]) for p in self.root.glob("chunk-*.parquet"))

    def write(self, index: int, columns: dict[str, np.ndarray]) -> None:
        """Write chunk ``index`` atomically."""
        write_table(self.path(index), columns)

    def read(self, index: int) -> dict[str, np.ndarray]:
        """Read chunk ``index``."""
        return read_table(self.path(index))[0]

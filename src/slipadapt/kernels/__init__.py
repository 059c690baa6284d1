"""Compiled kernels: flat float64 arrays and scalars in, integer status codes out.

Nothing here validates input or raises; the simulation layer one level up
does that, and decodes the flat records (:mod:`~slipadapt.kernels.layout`)
into named results. Kernels import only from :mod:`slipadapt.model` and
:mod:`slipadapt.errors` (``tests/test_architecture.py`` checks it).

Numba's on-disk cache checks only the source file of the function it
compiled, but a cached kernel also holds the code of the functions it calls
and inlines from other modules (``lanes.lane_task`` inlines the learning
step, the flight bound and the memo). An edit to any of those would leave
stale machine code in use. So the cache goes in a directory named after a
hash of every source file the kernels can compile, that is every ``.py``
file under ``kernels/`` and ``model/`` at any depth and ``errors.py``, under
``$NUMBA_CACHE_DIR`` if set, else the user's cache directory: any edit
compiles afresh.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

_PACKAGE = Path(__file__).resolve().parent.parent


def compiled_sources(package: Path = _PACKAGE) -> list[Path]:
    """Every source file a kernel can compile: the kernels and the model layer below them, at any depth."""
    files = [*(package / "kernels").rglob("*.py"), *(package / "model").rglob("*.py"), package / "errors.py"]
    return sorted(set(files))


_COMPILED = compiled_sources()


def _cache_dir() -> str:
    digest = hashlib.sha256()
    for path in _COMPILED:
        digest.update(os.path.relpath(path, _PACKAGE).encode())
        digest.update(path.read_bytes())
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "slipadapt", "numba")
    return os.path.join(base, digest.hexdigest()[:16])


numba.config.CACHE_DIR = _cache_dir()

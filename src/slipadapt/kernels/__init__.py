"""Compiled kernels: flat float64 arrays and scalars in, integer status codes out.

Nothing here validates input or raises; the wrappers one layer up do that.

Numba's on-disk cache checks only the source file of the function it
compiled, but a cached kernel also holds the code of the functions it calls
and inlines from other modules (``lanes.lane_task`` inlines the learning
step, the flight bound and the memo). An edit to any of those would leave
stale machine code in use. So the cache goes in a directory named after a
hash of every source file the kernels compile, under ``$NUMBA_CACHE_DIR``
if set, else the user's cache directory: any edit compiles afresh.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

_PACKAGE = Path(__file__).resolve().parent.parent
_COMPILED = sorted(Path(__file__).resolve().parent.glob("*.py")) + [
    _PACKAGE / name for name in ("interpretation.py", "params.py", "status.py")  # imported by the kernels
]


def _cache_dir() -> str:
    digest = hashlib.sha256()
    for path in _COMPILED:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "slipadapt", "numba")
    return os.path.join(base, digest.hexdigest()[:16])


numba.config.CACHE_DIR = _cache_dir()

"""One run at a time per output directory: an advisory lock on ``DIR/.slipadapt.lock``.

A run that writes into a directory first takes an exclusive, non-blocking
``fcntl.flock`` on the lock file there. A second run on the same directory
is refused at once with one line (:class:`DirectoryBusy`) instead of
racing the first one. The kernel drops the lock when its process exits,
however it exits (SIGKILL included), so a killed run never leaves a stale
lock. Locks are re-entrant within one process, so a command may lock a
directory that a library function it calls locks again.

While it holds the lock a run removes the temporary files killed writers
left in the directory and below it (:func:`slipadapt.results.store.remove_temps`),
except in sub-directories another run holds locked. A
directory that the run created and leaves empty is removed again, so a run
refused for bad input leaves nothing behind, and the lock file itself is
removed when the run ends.

A directory that cannot hold a lock file (read-only, for example) is used
without one: nothing can be written there anyway, and a write that is
attempted fails with a :class:`~slipadapt.results.store.StorageError`.
"""

from __future__ import annotations

import contextlib
import errno
import os
from pathlib import Path
from typing import Iterator

from ..errors import SlipadaptError, quote_path
from .store import StorageError, remove_temps

LOCK_FILE = ".slipadapt.lock"
_held: dict[str, int] = {}  # resolved directory -> nesting depth, for this process

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None


class DirectoryBusy(SlipadaptError):
    """Another run is writing into the same output directory."""


def _open_locked(path: Path) -> int | None:
    """Open and lock ``path`` (retrying if the file was replaced meanwhile); None if it cannot be created."""
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as e:
            if e.errno in (errno.EACCES, errno.EROFS, errno.EPERM):
                try:
                    fd = os.open(path, os.O_RDONLY)
                except OSError:
                    return None
            else:
                raise StorageError(f"cannot create {quote_path(str(path))}: {e.strerror}") from None
        if fcntl is None:  # pragma: no cover - not POSIX (Windows): say so rather than pretend
            import warnings

            from ..errors import SlipadaptWarning

            warnings.warn(f"{quote_path(str(path.parent))} is not locked: this platform has no fcntl.flock, so "
                          "make sure no other run writes into it", SlipadaptWarning, stacklevel=4)
            return fd
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            os.close(fd)
            if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise DirectoryBusy(f"another slipadapt run is writing into {quote_path(str(path.parent))}; "
                                    "wait for it to finish or use another directory") from None
            raise StorageError(f"cannot lock {quote_path(str(path))}: {e.strerror}") from None
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)  # the file was removed by a run that finished meanwhile: lock the new one


def _remove_temps_tree(directory: Path) -> None:
    """Remove killed writers' temporary files in ``directory`` and below, except under another run's lock."""
    for root, dirs, _ in os.walk(directory):
        dirs[:] = [d for d in dirs if not (Path(root) / d / LOCK_FILE).exists()]
        remove_temps(Path(root))


def _created_dirs(directory: Path) -> list[Path]:
    """``directory`` and those of its parents that do not exist yet, deepest first."""
    missing = []
    p = directory
    while not p.exists():
        missing.append(p)
        if p.parent == p:
            break
        p = p.parent
    return missing


def _only_lock_left(directory: Path) -> bool:
    try:
        return all(p.name == LOCK_FILE or (p.is_dir() and not any(p.iterdir())) for p in directory.iterdir())
    except OSError:
        return False


@contextlib.contextmanager
def locked(directory: Path) -> Iterator[Path]:
    """Hold the lock of ``directory`` (created if needed) for the ``with`` block.

    Raises :class:`DirectoryBusy` if another process holds it.
    """
    directory = Path(directory)
    key = str(directory.resolve())
    if key in _held:
        _held[key] += 1
        try:
            yield directory
        finally:
            _held[key] -= 1
        return
    created = _created_dirs(directory)
    if created:
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise StorageError(f"cannot create directory {quote_path(str(directory))}: {e.strerror}") from None
    fd = None
    try:
        fd = _open_locked(directory / LOCK_FILE)
        _held[key] = 1
        _remove_temps_tree(directory)
        yield directory
    finally:
        _held.pop(key, None)
        if created and _only_lock_left(directory):
            _remove_empty(directory, created)
        if fd is not None:
            # Unlinked while still held: a run that opened this file meanwhile sees it is gone and retries.
            with contextlib.suppress(OSError):
                (directory / LOCK_FILE).unlink()
            os.close(fd)


def _remove_empty(directory: Path, created: list[Path]) -> None:
    """Remove what a refused run left: the lock file, empty sub-directories and the directories it made."""
    with contextlib.suppress(OSError):
        for p in directory.iterdir():
            if p.is_dir():
                p.rmdir()
        (directory / LOCK_FILE).unlink(missing_ok=True)
        for p in created:
            p.rmdir()

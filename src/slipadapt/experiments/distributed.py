"""Running search chunks on a Dask cluster (``--workers N`` or ``--scheduler tcp://HOST:PORT``).

Each chunk is one task (about a second or more of work); results travel back
to the client, which writes each chunk to the store as it arrives, so a
crash of the client loses at most the chunks in flight. Tasks of a worker
that dies are rerun elsewhere by the scheduler; chunks are pure functions of
their arguments, so the results are identical to a run on one machine.

Any Dask cluster works: ``dask-ssh``, ``dask-jobqueue`` (SLURM, PBS, …) or the
Kubernetes operator all give a scheduler address to pass as ``--scheduler``;
the workers need ``slipadapt`` installed (``docs/distributed.md``).
"""

from __future__ import annotations

import hashlib
import json
import re
from typing import Callable, Iterable, Iterator

from ..errors import InputError, SlipadaptError, quote

CONNECT_TIMEOUT = "5s"
"""How long to try to reach a scheduler before giving up (Dask's default is 30 s)."""

SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")
"""Dask's comm protocols a ``--scheduler`` address may name."""

_ADDRESS = re.compile(
    r"(?:(?P<scheme>[a-z]+)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]{0,251}[A-Za-z0-9])?)"
    r":(?P<port>[0-9]{1,5})", re.ASCII)


def check_scheduler_address(address: str) -> str:
    """Return ``address`` if it has the form ``tcp://HOST:PORT`` (or tls, ws, wss, ucx; the scheme may be left
    out), else raise :class:`InputError`. HOST is a name, an IPv4 address or a bracketed IPv6 address;
    PORT is 1 to 65535. Nothing is contacted."""
    m = _ADDRESS.fullmatch(address) if isinstance(address, str) else None
    ok = m is not None and (m["scheme"] or "tcp") in SCHEMES and 1 <= int(m["port"]) <= 65535
    if not ok:
        shown = quote(repr(address) if isinstance(address, str) else str(address))
        raise InputError(f"a scheduler address must look like tcp://HOST:PORT (port 1 to 65535), got {shown}")
    return address


def _run_chunk(fn: Callable, chunk, args: tuple) -> dict:
    """Task body: run one chunk with as many numba threads as the worker has task slots."""
    import numba

    try:
        from distributed import get_worker

        threads = max(1, min(int(get_worker().state.nthreads), numba.config.NUMBA_NUM_THREADS))
    except (ImportError, ValueError, AttributeError):
        threads = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(threads)
    return fn(chunk, *args)


class DaskExecutor:
    """Runs ``fn(chunk, *args)`` for many chunks as Dask tasks.

    Give ``scheduler`` (an address, :func:`check_scheduler_address`) to join an
    existing cluster, or ``workers`` to start a local cluster of that many
    single-threaded worker processes. Use as a context manager. A scheduler
    that cannot be reached within :data:`CONNECT_TIMEOUT` raises
    :class:`~slipadapt.errors.InputError`.
    """

    def __init__(self, scheduler: str | None = None, workers: int | None = None,
                 threads_per_worker: int = 1):
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - dask is a declared dependency
            raise SlipadaptError("the Dask engine needs 'distributed': pip install 'slipadapt[dask]'") from None
        self.cluster = None
        if scheduler is not None:
            check_scheduler_address(scheduler)
            try:
                self.client = Client(scheduler, timeout=CONNECT_TIMEOUT)
            except Exception as e:  # noqa: BLE001 - whatever answers there (TimeoutError, or garbage that
                # fails to deserialise, even as a MemoryError) is not a scheduler we can use
                reason = quote(str(e).splitlines()[0] if str(e) else type(e).__name__)
                raise InputError(f"cannot reach the Dask scheduler at {quote(scheduler)} within "
                                 f"{CONNECT_TIMEOUT}: {reason}") from None
        else:
            self.cluster = LocalCluster(n_workers=workers or 1, threads_per_worker=threads_per_worker,
                                        processes=True, dashboard_address=None)
            self.client = Client(self.cluster)

    def map_unordered(self, fn: Callable, jobs: Iterable[tuple[int, object]], args: tuple) -> Iterator:
        """Yield ``(chunk_id, fn(chunk, *args))`` as tasks finish, in any order."""
        from distributed import as_completed

        token = hashlib.sha256(json.dumps(args, sort_keys=True, default=str).encode()).hexdigest()[:12]
        futures = {}
        for chunk_id, chunk in jobs:
            future = self.client.submit(_run_chunk, fn, chunk, args, key=f"slipadapt-{token}-{chunk_id}",
                                        pure=False, retries=1)
            futures[future] = chunk_id
        try:
            for future in as_completed(futures):
                yield futures[future], future.result()
        finally:
            for future in futures:
                future.cancel()

    def close(self) -> None:
        """Disconnect, and stop the local cluster if this executor started one."""
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def __enter__(self) -> "DaskExecutor":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

"""The CLI's `--scheduler`: dask's threads, a LocalCluster of N processes, or a running scheduler; progress bars.

`threads` (the default) runs the tasks on dask's threaded scheduler in this
process, one per core.  `local:N` starts a LocalCluster of N worker processes
with one thread each (so N tasks at a time, each on one kernel thread) and
closes it afterwards.  `tcp://HOST:PORT` connects to a running
`dask scheduler`; its workers then write the outputs, so those must be on a
filesystem they share with this machine.
"""

from __future__ import annotations

import contextlib
import logging
import sys
from collections.abc import Iterator
from typing import Any

import dask

CONNECT_TIMEOUT = "10s"  # a tcp:// scheduler that does not answer by then is an error, not a hang
MAX_LOCAL_WORKERS = 256


def parse_scheduler(spec: str) -> tuple[str, Any]:
    """("threads", None), ("local", N) or ("tcp", address); ValueError naming --scheduler otherwise."""
    rule = f"--scheduler: must be threads, local:N (N worker processes) or tcp://HOST:PORT, got {spec!r}"
    if spec == "threads":
        return "threads", None
    if spec.startswith("local:"):
        n = spec.removeprefix("local:")
        if not n.isdigit() or not 1 <= int(n) <= MAX_LOCAL_WORKERS:
            raise ValueError(f"--scheduler: local:N needs N in [1, {MAX_LOCAL_WORKERS}] worker processes, "
                             f"got {spec!r}")
        return "local", int(n)
    if spec.startswith("tcp://"):
        host, sep, port = spec.removeprefix("tcp://").rpartition(":")
        if not sep or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
            raise ValueError(rule)
        return "tcp", spec
    raise ValueError(rule)


@contextlib.contextmanager
def scheduler(spec: str = "threads") -> Iterator[Any]:
    """A distributed Client for the spec (None for threads), closed (and its cluster) on exit."""
    from distributed import Client, LocalCluster

    kind, value = parse_scheduler(spec)
    if kind == "threads":
        yield None
        return
    if kind == "local":
        with LocalCluster(n_workers=value, threads_per_worker=1, processes=True, dashboard_address=None,
                          silence_logs=logging.CRITICAL) as cluster, Client(cluster) as client:
            yield client
        return
    try:
        client = Client(value, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as err:
        raise ValueError(f"--scheduler: cannot connect to {value} ({err})") from None
    with client:
        yield client


def compute(collections: list[Any], client: Any = None, progress: bool = False) -> list[Any]:
    """Compute dask collections on the client (or dask's current scheduler), with a progress bar on stderr."""
    if client is None:
        if not progress:
            return list(dask.compute(*collections))
        from dask.diagnostics import ProgressBar

        with ProgressBar(out=sys.stderr):
            return list(dask.compute(*collections))
    futures = client.compute(collections)
    if progress:
        from distributed import progress as distributed_progress

        with contextlib.redirect_stdout(sys.stderr):  # its text bar writes to stdout; progress goes to stderr
            distributed_progress(futures, multi=False)
        print(file=sys.stderr, flush=True)
    return list(client.gather(futures))

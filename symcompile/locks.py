"""A lock that a forked child gets fresh.

A process that forks while another of its threads holds a lock leaves the
child a lock nobody will release: the child's first call that takes it blocks
forever (a function's first call, 0.5 s into building, forked from another
thread: the child hung).  `ProcessLock` notices that it runs in another
process than the one that made it and starts over there.
"""

from __future__ import annotations

import os
import threading
from typing import Any


class ProcessLock:
    """A `threading.Lock` per process: used as a context manager, like the lock itself."""

    __slots__ = ("_pid", "_lock")

    def __init__(self) -> None:
        self._pid = os.getpid()
        self._lock = threading.Lock()

    def _own(self) -> threading.Lock:
        if self._pid != os.getpid():  # a forked child: whatever the parent's threads held stays theirs
            self._pid, self._lock = os.getpid(), threading.Lock()
        return self._lock

    def __enter__(self) -> bool:
        return self._own().__enter__()

    def __exit__(self, *exc: Any) -> None:
        self._lock.__exit__(*exc)

"""The one place that calls compiled kernels: a window of the loop, on threads.

Every kernel has the entry point of `emit/abi.py`.  `run` hands it numpy
buffers and, for more than one thread, a shared tile counter: the calling
thread and `threads − 1` helpers each make one call and claim tiles until
none are left, so no Python runs per tile.  The hand-off itself is one C
call (`runtime/pool.py`, native helper threads; Python's thread pool where
that is unavailable, and for `share`).  A helper that has not started by the
time the work runs out is withdrawn, not waited for: waking an idle core
costs more than a small frame's work.
"""

from __future__ import annotations

import functools
import os
import threading
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from symcompile.jit.build import Library
from symcompile.runtime import call_arrays, placement, pool, schedule

TILE_ELEMENTS = 4096  # claimed at a time: small enough that the last claims balance the threads
TILE_ALIGN = 16  # tiles split rows only at multiples of every vector width
MIN_PARALLEL_ELEMENTS = 32_768  # below this, handing work to another thread costs more than it saves
REFERENCE_STATEMENTS = 64  # the per-element work the two numbers above are tuned for (the scene's is more)


def scaled_by_work(statements: int) -> tuple[int, int]:
    """(tile, minimum for threads) in elements for a kernel of `statements` assignments per element.

    Both thresholds are about time, not elements: a kernel with hundreds of
    assignments (and outputs) per element is worth sharing out, and balancing,
    at a fraction of the elements a one-line expression needs.
    """
    heavier = max(1, statements // REFERENCE_STATEMENTS)
    tile = max(TILE_ALIGN * 16, TILE_ELEMENTS // heavier // TILE_ALIGN * TILE_ALIGN)
    return tile, max(TILE_ALIGN * 64, MIN_PARALLEL_ELEMENTS // heavier)


@functools.cache
def available_cores() -> int:
    """The cores this process may run on (read once: a syscall costs a microsecond per call)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def check_threads(threads: object) -> int:
    """`threads`: a positive whole number (any integer type), or None for all cores."""
    if threads is None:
        return available_cores()
    if isinstance(threads, (bool, np.bool_)) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads: must be a positive integer, got {threads!r}")
    return int(threads)


_pool: ThreadPoolExecutor | None = None
_pool_size = 0
_pool_lock = threading.Lock()
_pool_tids: list[int] = []  # the pool's threads' native ids, as they start


def _started() -> None:
    _pool_tids.append(threading.get_native_id())


def _forgotten_in_child() -> None:
    """A forked child has none of the pool's threads (their ids name the parent's): it starts its own."""
    global _pool, _pool_size, _pool_lock
    _pool, _pool_size, _pool_lock = None, 0, threading.Lock()
    _pool_tids.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forgotten_in_child)


def _grown(n: int) -> ThreadPoolExecutor:
    """The pool, grown to `n` threads if smaller (the old one is shut down); with _pool_lock held.

    Before each hand-off its threads are placed off the caller's CPU (`placement.place`): woken by a
    caller after it slept, a helper was put on the caller's own CPU, and a two-thread 256² frame took
    as long as one thread's (3.7 against 1.9 ms, the kernel called from plain C threads alike).
    """
    global _pool, _pool_size
    if _pool is None or _pool_size < n:
        if _pool is not None:
            _pool.shutdown(wait=False)  # what it was given still runs
        _pool_tids.clear()
        _pool, _pool_size = ThreadPoolExecutor(n, thread_name_prefix="symcompile", initializer=_started), n
    if _pool_tids:
        placement.module().place(tuple(_pool_tids))
    return _pool


def helpers(n: int) -> ThreadPoolExecutor:
    """One long-lived pool of at least `n` threads, placed off the caller's CPU (see `_grown`)."""
    with _pool_lock:
        return _grown(n)


def submit(n: int, count: int, work, *args) -> list:
    """`count` calls `work(*args)` on the pool of at least `n` threads, each once it runs free.

    Submitted under the pool's lock: another thread growing the pool (a larger `threads=`) shuts the
    old one down, and a submission to it after that would raise.
    """
    with _pool_lock:
        executor = _grown(n)
        return [executor.submit(_released, work, *args) for _ in range(count)]


def pool_threads() -> int:
    """Threads the pool holds now (for tests: repeated calls must not pile them up)."""
    return 0 if _pool is None else len(_pool._threads)


def share(work, items, threads: int) -> None:
    """`work(item)` for every item, by this thread and `threads` − 1 helpers (never more at once)."""
    items = list(items)
    if threads == 1 or len(items) < 2:
        for item in items:
            work(item)
        return
    queue, lock = iter(items), threading.Lock()

    def drain() -> None:
        while True:
            with lock:
                item = next(queue, None)
            if item is None:
                return
            work(item)

    pending = submit(threads - 1, min(threads, len(items)) - 1, drain)
    drain()
    for helper in pending:
        if not helper.cancel():
            helper.result()


def _tiles(rows: int, cols: int, tile: int = TILE_ELEMENTS) -> tuple[int, int]:
    if cols >= tile:
        return 1, tile
    return max(1, tile // max(cols, 1)), cols


class Call:
    """The arguments of one kernel call, converted for cffi once (a frame loop reuses them)."""

    def __init__(self, lib: Library, scalars: np.ndarray, arrays: Sequence[np.ndarray], strides: Sequence[int],
                 outputs: Sequence[np.ndarray | None]):
        ffi = lib.ffi
        self.lib = lib
        self._keep = [scalars, *arrays, *(o for o in outputs if o is not None)]  # alive while cffi holds pointers
        self.scalars = ffi.from_buffer("double[]", scalars) if scalars.size else ffi.NULL
        # pointer tables packed in C (runtime/call_arrays.py): cffi's conversions cost ~1 µs an array
        # (a render's four outputs: 7 µs of its ~80; the pendulum's 506: 0.6 ms)
        packer = call_arrays.module().pointers
        if arrays:
            inputs, steps = packer(tuple(arrays), False), np.array(strides, dtype=np.int64)
            self._keep += (inputs, steps)
            self.arrays, self.strides = ffi.from_buffer("double *[]", inputs), ffi.from_buffer("int64_t[]", steps)
        else:
            self.arrays = self.strides = ffi.NULL
        table = packer(tuple(outputs), True)
        self._keep.append(table)
        self.outputs = ffi.from_buffer("void *[]", table)
        self._addresses: tuple[int, ...] | None = None  # for pool.run, made on the first call on threads

    def _native_arguments(self) -> tuple[int, ...]:
        if self._addresses is None:
            ffi = self.lib.ffi
            self._addresses = tuple(int(ffi.cast("uintptr_t", p)) for p in (
                ffi.addressof(self.lib.lib, "symc_run"), self.scalars, self.arrays, self.strides, self.outputs))
        return self._addresses

    def run(self, n_rows: int, n_cols: int, window: tuple[int, int, int, int], threads: int = 1,
            tile: int = TILE_ELEMENTS, min_parallel: int = MIN_PARALLEL_ELEMENTS) -> None:
        """Elements (row, col) of the window r0 ≤ row < r1, c0 ≤ col < c1 into the outputs.

        `threads` is at most how many threads work: helpers join where `runtime/schedule.py`
        predicts they pay, from this kernel's and the hand-off's measured costs (`min_parallel`
        elements until both are known).  `tile` and `min_parallel` default to the scene's; see
        `scaled_by_work`.
        """
        r0, r1, c0, c1 = window
        entry = self.lib.lib.symc_run
        args = (self.scalars, self.arrays, self.strides, n_rows, n_cols, r0, r1, c0, c1, self.outputs)
        elements = (r1 - r0) * (c1 - c0)
        native_hand_off, kernel, helpers = pool.available(), self.lib.path, min(threads - 1, pool.MAX_HELPERS)
        if threads == 1 or elements < schedule.MIN_ELEMENTS:
            alone = True
        else:
            alone = not schedule.share_out(kernel, elements, helpers, min_parallel, learnt=native_hand_off)
        if alone:
            start = time.perf_counter()
            status = entry(*args, 1, 1, self.lib.ffi.NULL)
            schedule.learn_alone(kernel, elements, time.perf_counter() - start)
            return _check(status)
        tile_rows, tile_cols = _tiles(r1 - r0, c1 - c0, tile)
        if native_hand_off:  # the hand-off in C (runtime/pool.py)
            fn, scalars, arrays, strides, outputs = self._native_arguments()
            status, *clocks = pool.module().run(fn, scalars, arrays, strides, n_rows, n_cols, r0, r1, c0, c1,
                                                outputs, tile_rows, tile_cols, helpers)
            schedule.learn_shared(kernel, elements, helpers, clocks)
            return _check(status)
        counter = self.lib.ffi.new("int64_t *", 0)
        pending = submit(threads - 1, threads - 1, entry, *args, tile_rows, tile_cols, counter)
        statuses = [entry(*args, tile_rows, tile_cols, counter)]
        for helper in pending:
            if not helper.cancel():
                statuses.append(helper.result())
        for status in statuses:
            _check(status)


def _released(work, *args):
    """A helper's job: `work(*args)` once it runs free (placed off the caller's CPU only to be woken)."""
    placement.module().release()
    return work(*args)


def _check(status: int) -> None:
    if status != 0:
        raise MemoryError("the kernel could not allocate its scratch memory")

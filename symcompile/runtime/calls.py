"""The one place that calls compiled kernels: a window of the loop, on threads.

Every kernel has the entry point of `emit/abi.py`.  `run` hands it numpy
buffers and, for more than one thread, a shared tile counter: the calling
thread and `threads − 1` helpers each make one call and claim tiles until
none are left, so no Python runs per tile.  The hand-off itself is one C
call (`runtime/pool.py`, native helper threads), and `share` hands Python
work (a supersampled frame's bands) to the same helpers: one thread runtime.
A helper that has not started by the time the work runs out is withdrawn,
not waited for: waking an idle core costs more than a small frame's work.
Where native hand-offs are unavailable (not Linux) everything runs on the
calling thread.
"""

from __future__ import annotations

import functools
import itertools
import os
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import cffi
import numpy as np

from symcompile.emit.abi import LOOP_FAULT
from symcompile.jit.build import Library
from symcompile.runtime import call_arrays, pool, sharing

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
    """`threads`: a positive whole number (any integer type), or None for all cores.

    `threads` is an upper bound: at most that many threads work, and never more than the cores this
    process may run on (`threads=10**6` on two cores started 255 helper threads that only waited).
    """
    if threads is None:
        return available_cores()
    if isinstance(threads, (bool, np.bool_)) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads: must be a positive integer, got {threads!r}")
    return min(int(threads), available_cores())


# --- one thread runtime: Python work on the native helpers ---------------------------------------------
# `share` hands a Python callable to the same native helpers as kernel calls: the pool calls this one
# cffi callback (the kernels' entry-point signature, emit/abi.py) on the caller and each helper that
# joins; the callback takes the GIL, finds its job by the number passed as the scalar pointer, and
# claims items until none are left.  Only one hand-off runs at a time (the pool's mutex), so a job's
# items never hand off again: a kernel call or `share` made inside one runs on its own thread.
_callbacks = cffi.FFI()
_jobs: dict[int, _Job] = {}
_job_numbers = itertools.count(1)
_inside = threading.local()


class _Job:
    """Items claimed one at a time under a lock; the first exception stops the claims and is kept."""

    def __init__(self, work: Callable[[Any], None], items: list) -> None:
        self.work, self.items, self.lock = work, iter(items), threading.Lock()
        self.error: BaseException | None = None

    def drain(self) -> int:
        _inside.job = True
        try:
            while True:
                with self.lock:
                    item = next(self.items, _DONE) if self.error is None else _DONE
                if item is _DONE:
                    return 0
                try:
                    self.work(item)
                except BaseException as err:  # re-raised by share() in the caller's thread
                    with self.lock:
                        self.error = self.error or err
        finally:
            _inside.job = False


_DONE = object()


@_callbacks.callback("int(const double *, const double *const *, const int64_t *, int64_t, int64_t, int64_t, "
                     "int64_t, int64_t, int64_t, void *const *, int64_t, int64_t, int64_t *)", error=1)
def _drain(job, *_unused) -> int:
    return _jobs[int(_callbacks.cast("uintptr_t", job))].drain()


_DRAIN = int(_callbacks.cast("uintptr_t", _drain))


def inside_shared_work() -> bool:
    """Whether this thread runs an item of `share` (whose hand-off holds the pool)."""
    return getattr(_inside, "job", False)


def share(work: Callable[[Any], None], items: Iterable, threads: int) -> None:
    """`work(item)` for every item, by this thread and up to `threads` − 1 of the native helpers (never more
    than the cores allow).

    Where native hand-offs are unavailable (not Linux), inside an item of
    another `share`, or while another thread's hand-off holds the helpers, the
    items run on this thread, one after another.  An exception in any item
    stops further claims and is raised here.
    """
    items = list(items)
    helpers = min(threads, len(items), available_cores(), pool.MAX_HELPERS + 1) - 1
    if helpers < 1 or not pool.available() or inside_shared_work() or pool.module().busy():
        for item in items:
            work(item)
        return
    job, number = _Job(work, items), next(_job_numbers)
    _jobs[number] = job
    try:
        status = pool.module().run(_DRAIN, number, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, helpers)[0]
    finally:
        del _jobs[number]
    if job.error is not None:
        raise job.error
    if status:
        raise RuntimeError(f"share: a helper's callback failed with status {status}")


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

        `threads` is at most how many threads work: helpers join where `runtime/sharing.py`
        predicts they pay, from this kernel's and the hand-off's measured costs (`min_parallel`
        elements until both are known).  `tile` and `min_parallel` default to the scene's; see
        `scaled_by_work`.
        """
        r0, r1, c0, c1 = window
        entry = self.lib.lib.symc_run
        args = (self.scalars, self.arrays, self.strides, n_rows, n_cols, r0, r1, c0, c1, self.outputs)
        elements = (r1 - r0) * (c1 - c0)
        native_hand_off, kernel, helpers = pool.available(), self.lib.path, min(threads - 1, pool.MAX_HELPERS)
        if (threads == 1 or elements < sharing.MIN_ELEMENTS or not native_hand_off or inside_shared_work()
                or pool.module().busy()):  # another thread's hand-off holds the helpers: do not wait for it
            alone = True
        else:
            alone = not sharing.share_out(kernel, elements, helpers, min_parallel)
        if alone:
            start = time.perf_counter()
            status = entry(*args, 1, 1, self.lib.ffi.NULL)
            sharing.learn_alone(kernel, elements, time.perf_counter() - start)
            return check_status(status, self.lib.info)
        tile_rows, tile_cols = _tiles(r1 - r0, c1 - c0, tile)
        fn, scalars, arrays, strides, outputs = self._native_arguments()
        status, *clocks = pool.module().run(fn, scalars, arrays, strides, n_rows, n_cols, r0, r1, c0, c1,
                                            outputs, tile_rows, tile_cols, helpers)
        sharing.learn_shared(kernel, elements, helpers, clocks)
        return check_status(status, self.lib.info)


def check_status(status: int, info: dict) -> None:
    """A kernel's nonzero status (emit/abi.py) as the error it stands for."""
    if status >= LOOP_FAULT and status - LOOP_FAULT < len(info.get("loops", ())):
        raise ValueError(f"{info['loops'][status - LOOP_FAULT]}: its bounds lo and hi must be finite integers, "
                         "and at some element they are not (docs/compile.md, Sums and products)")
    if status != 0:
        raise MemoryError("the kernel could not allocate its scratch memory")

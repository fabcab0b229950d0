"""`render()`: the compiled kernel over the whole image, on threads.

The only module that touches the compiled library.  The kernel writes into
numpy buffers allocated here (or an earlier result's, `out=`); each thread
makes one call that claims chunks of rows from a shared counter (cffi
releases the GIL for the call), so no Python runs per pixel or per chunk.
"""

from __future__ import annotations

import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from symcompile.jit.build import build
from symcompile.memory import check_render_memory, check_spp
from symcompile.result import Render, check_size
from symcompile.scene import Scene
from symcompile.variant import ASSEMBLIES, Variant

SUPERSAMPLE_BAND = 16  # output rows rendered at a time when spp > 1 (bounds memory)


def available_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def variant_of(scene: Scene, assembly: str = "regularized") -> Variant:
    if assembly not in ASSEMBLIES:
        raise ValueError(f"assembly: must be one of {ASSEMBLIES}, got {assembly!r}")
    return Variant(scene.model, scene.selftest, scene.depth, assembly)


def _check_threads(threads: int | None) -> int:
    if threads is None:
        return available_cores()
    if isinstance(threads, (bool, np.bool_)) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads: must be a positive integer, got {threads!r}")
    return int(threads)


def _check_spp(spp: int) -> int:
    """Samples per pixel: a k×k stratified grid, so spp must be a perfect square (at most MAX_SPP = 32²)."""
    return check_spp(spp)


class _Kernel:
    """One compiled variant bound to one parameter vector."""

    def __init__(self, variant: Variant, values: dict[str, float]):
        mod, _ = build(variant)
        self.ffi, self.lib = mod.ffi, mod.lib
        names = self.ffi.string(self.lib.symc_param_names()).decode().split()
        missing = [n for n in names if n not in values]
        if missing:
            raise RuntimeError(f"kernel expects parameters the scene lacks: {missing}")
        self.params = np.array([values[n] for n in names], dtype=np.float64)

    def _buffers(self, radiance: np.ndarray, pcode: np.ndarray, rcode: np.ndarray,
                 tvals: np.ndarray | None) -> tuple:
        ffi = self.ffi
        return (ffi.from_buffer("double[]", radiance, require_writable=True),
                ffi.from_buffer("uint8_t[]", pcode, require_writable=True),
                ffi.from_buffer("uint8_t[]", rcode, require_writable=True),
                ffi.NULL if tvals is None else ffi.from_buffer("double[]", tvals, require_writable=True))

    def rows(self, width: int, height: int, row0: int, row1: int, radiance: np.ndarray,
             pcode: np.ndarray, rcode: np.ndarray, tvals: np.ndarray | None) -> None:
        """Render rows row0..row1 of the image into buffers holding just those rows."""
        for a in (radiance, pcode, rcode, tvals):
            assert a is None or (a.flags.c_contiguous and a.shape[0] == row1 - row0)
        self.lib.symc_render(self.ffi.from_buffer("double[]", self.params), width, height, row0, row1,
                             *self._buffers(radiance, pcode, rcode, tvals))

    def shared_rows(self, width: int, height: int, radiance: np.ndarray, pcode: np.ndarray,
                    rcode: np.ndarray, tvals: np.ndarray | None, threads: int) -> None:
        """All rows, by this thread and `threads` − 1 pool threads claiming chunks from one counter.

        A pool thread that has not started by the time this thread runs out of
        rows is cancelled rather than waited for: a helper slow to wake (an idle
        core) then costs nothing, where waiting for it cost more than the work.
        """
        chunk = max(1, CHUNK_PIXELS // width)
        counter = self.ffi.new("int64_t *", 0)
        args = (self.ffi.from_buffer("double[]", self.params), width, height, 0, height, chunk, counter,
                *self._buffers(radiance, pcode, rcode, tvals))
        helpers = [_pool(threads - 1).submit(self.lib.symc_render_shared, *args) for _ in range(threads - 1)]
        self.lib.symc_render_shared(*args)
        for helper in helpers:
            if not helper.cancel():
                helper.result()


CHUNK_PIXELS = 4096  # rows claimed at a time: small enough that the last claims balance the threads
MIN_SPAN_PIXELS = 16_384  # below twice this an image is not worth handing to other threads


_pools: dict[int, ThreadPoolExecutor] = {}
_pools_lock = threading.Lock()


def _pool(threads: int) -> ThreadPoolExecutor:
    """One long-lived pool per thread count: starting threads per render costs milliseconds."""
    with _pools_lock:
        if threads not in _pools:
            _pools[threads] = ThreadPoolExecutor(threads, thread_name_prefix=f"symcompile-{threads}")
        return _pools[threads]


def _parallel(work, spans: list[tuple[int, int]], threads: int) -> None:
    if threads == 1 or len(spans) == 1:
        for span in spans:
            work(span)
    else:
        list(_pool(threads).map(work, spans))


def _buffers(width: int, height: int, with_t: bool,
             out: Render | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """Fresh output arrays, or `out`'s arrays once checked against this render's shapes and dtypes."""
    specs = [("radiance", (height, width, 3), np.float64), ("pcode", (height, width), np.uint8),
             ("rcode", (height, width), np.uint8)] + ([("t", (height, width, 2), np.float64)] if with_t else [])
    if out is None:
        arrays = [np.empty(shape, dtype) for _, shape, dtype in specs]
    elif not isinstance(out, Render):
        raise TypeError(f"out: must be a symcompile.Render from an earlier render, got {type(out).__name__}")
    elif with_t != (out.t is not None):
        raise ValueError(f"out: with_t={with_t} needs a Render {'with' if with_t else 'without'} t")
    else:
        arrays = [getattr(out, name) for name, _, _ in specs]
        for a, (name, shape, dtype) in zip(arrays, specs):
            if a.shape != shape or a.dtype != dtype or not a.flags.c_contiguous or not a.flags.writeable:
                raise ValueError(f"out: {name} must be a writable C-contiguous {np.dtype(dtype).name} array of "
                                 f"shape {shape}, got {a.dtype.name} {a.shape}")
    return arrays[0], arrays[1], arrays[2], arrays[3] if with_t else None


def render_values(variant: Variant, values: dict[str, float], width: int, height: int,
                  threads: int | None = None, spp: int = 1, with_t: bool = False,
                  out: Render | None = None) -> Render:
    """The kernel on a raw parameter dict, unvalidated (SPEC §10's mirrored scene, depth 3)."""
    width, height = check_size(width, height)
    threads, k = _check_threads(threads), _check_spp(spp)
    check_render_memory(width, height, k * k, with_t=with_t, threads=threads, outputs=out is None)
    radiance, pcode, rcode, tvals = _buffers(width, height, with_t, out)
    kernel = _Kernel(variant, values)

    def direct(span: tuple[int, int]) -> None:
        a, b = span
        kernel.rows(width, height, a, b, radiance[a:b], pcode[a:b], rcode[a:b],
                    None if tvals is None else tvals[a:b])

    def supersampled(span: tuple[int, int]) -> None:
        # the k×k strata of a pixel are the pixels of the k-times finer grid of the same window
        a, b = span
        n = b - a
        rad = np.empty((n * k, width * k, 3))
        pc = np.empty((n * k, width * k), dtype=np.uint8)
        rc = np.empty_like(pc)
        tv = np.empty((n * k, width * k, 2)) if with_t else None
        kernel.rows(width * k, height * k, a * k, b * k, rad, pc, rc, tv)
        radiance[a:b] = rad.reshape(n, k, width, k, 3).mean(axis=(1, 3))
        mid = k // 2  # codes and t of the stratum at (or right of) the pixel centre
        pcode[a:b], rcode[a:b] = pc[mid::k, mid::k], rc[mid::k, mid::k]
        if tv is not None:
            tvals[a:b] = tv[mid::k, mid::k]

    start = time.perf_counter()
    if k == 1 and (threads == 1 or width * height < 2 * MIN_SPAN_PIXELS):
        direct((0, height))
    elif k == 1:
        kernel.shared_rows(width, height, radiance, pcode, rcode, tvals, threads)
    else:
        bands = [(r, min(r + SUPERSAMPLE_BAND, height)) for r in range(0, height, SUPERSAMPLE_BAND)]
        _parallel(supersampled, bands, threads)
    return Render(radiance, pcode, rcode, tvals, "symbolic", time.perf_counter() - start, spp=k * k)


def render(scene: Scene, width: int = 256, height: int = 256, *, assembly: str = "regularized",
           threads: int | None = None, spp: int = 1, with_t: bool = False, out: Render | None = None) -> Render:
    """Render `scene` with the compiled kernel of its variant (built on first use).

    `spp` > 1 averages a k×k stratified grid of samples in each pixel (spp = k²);
    codes and `t` are then those of the stratum at the pixel centre.  `with_t`
    also returns the rays' parameters t, t' (`Render.t`; None otherwise).
    `out`, an earlier Render of the same size (and with_t), has its arrays
    overwritten and shared by the result, as numpy's `out=`: repeated frames
    then skip allocating and first-touching fresh memory.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: must be a symcompile.Scene, got {type(scene).__name__}")
    return render_values(variant_of(scene, assembly), scene.kernel_values(), width, height,
                         threads, spp, with_t, out).with_origin(scene, spp)

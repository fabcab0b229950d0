"""`render()`: the scene's compiled kernel over an image (or a window of it), on threads.

The kernel writes into numpy buffers allocated here (or an earlier result's,
`out=`) through the one loop runner (`runtime/calls.py`): the image's rows are
the loop's rows, its columns the elements.  A window of the image renders
exactly the pixels it covers with docs/scene.md §1's pixel arithmetic of the whole
frame, so a frame assembled from windows (Dask chunks) is the frame.
"""

from __future__ import annotations

import functools
import math
import sys
import time
from collections.abc import Iterator

import numpy as np

from symcompile.jit.build import Library
from symcompile.jit.scene_kernels import scene_library
from symcompile.locks import ProcessLock
from symcompile.memory import SUPERSAMPLE_BAND, check_render_memory, check_spp
from symcompile.result import Render, check_size
from symcompile.runtime import call_arrays
from symcompile.runtime.calls import TILE_ALIGN, TILE_ELEMENTS, Call, check_threads, share
from symcompile.scene import Scene
from symcompile.variant import ASSEMBLIES, Variant, check_filter

# Two threads from this many pixels (80²) until the process has measured the kernel and a hand-off;
# then runtime/sharing.py decides from those.  What a helper adds depends on how fast an idle CPU
# wakes (benchmarks/wake.py: 50–300 µs under a VM's host), and at 80² two threads pay at either end
# of that range (docs/performance.md).
PARALLEL_PIXELS = 6400
TILES_PER_FRAME = 16  # at least this many tiles (of up to TILE_ELEMENTS pixels), so the last claims balance


def _tile(pixels: int) -> int:
    return min(TILE_ELEMENTS, max(256, pixels // TILES_PER_FRAME // TILE_ALIGN * TILE_ALIGN))


def variant_of(scene: Scene, assembly: str = "regularized", filter: str | None = None) -> Variant:
    if assembly not in ASSEMBLIES:
        raise ValueError(f"assembly: must be one of {ASSEMBLIES}, got {assembly!r}")
    if filter is not None:
        check_filter(filter, assembly)
    return _variant(scene.model, scene.selftest, scene.depth, assembly, filter)


@functools.cache
def _variant(model: str, selftest: str, depth: int, assembly: str, filter: str | None) -> Variant:
    return Variant(model, selftest, depth, assembly, filter)  # one object per variant: validated once, hashed fast


def check_window(window: object, width: int, height: int) -> tuple[int, int, int, int]:
    """(row0, row1, col0, col1) of the image, whole numbers with 0 ≤ row0 < row1 ≤ height and likewise
    for columns (a float or a bool is refused, not truncated: 8.99 is not 8)."""
    try:
        parts = tuple(window)  # type: ignore[arg-type]
    except TypeError:
        parts = ()
    if len(parts) != 4 or not all(isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))
                                  for v in parts):
        raise ValueError(f"window: must be four whole numbers (row0, row1, col0, col1), got {window!r}")
    r0, r1, c0, c1 = (int(v) for v in parts)
    if not (0 <= r0 < r1 <= height and 0 <= c0 < c1 <= width):
        raise ValueError(f"window: rows must satisfy 0 <= row0 < row1 <= {height} and columns "
                         f"0 <= col0 < col1 <= {width}, got {(r0, r1, c0, c1)}")
    return r0, r1, c0, c1


def output_buffers(rows: int, cols: int, with_t: bool,
                   out: Render | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """Fresh output arrays, or `out`'s arrays once checked against this render's shapes and dtypes."""
    specs = [("radiance", (rows, cols, 3), np.float64), ("pcode", (rows, cols), np.uint8),
             ("rcode", (rows, cols), np.uint8)] + ([("t", (rows, cols, 2), np.float64)] if with_t else [])
    if out is None:
        arrays = _fresh(specs)
    elif not isinstance(out, Render):
        raise TypeError(f"out: must be a symcompile.Render from an earlier render, got {type(out).__name__}")
    elif with_t != (out.t is not None):
        raise ValueError(f"out: with_t={with_t} needs a Render {'with' if with_t else 'without'} t")
    else:
        # checked in C (runtime/call_arrays.py): in numpy, shapes, flags and may_share_memory cost ~11 µs a call
        arrays = [getattr(out, name) for name, _, _ in specs]
        checks = call_arrays.module()
        n = checks.first_unfit(tuple(arrays), tuple(shape for _, shape, _ in specs),
                               tuple(_KINDS[dtype] for _, _, dtype in specs))
        if n >= 0:
            a, (name, shape, dtype) = arrays[n], specs[n]
            raise ValueError(f"out: {name} must be a writable C-contiguous {np.dtype(dtype).name} array of "
                             f"shape {shape}, {call_arrays.unfit(a, shape, dtype)}")
        shared = checks.overlaps(tuple(arrays), ())
        if shared is not None:
            name, other = (specs[k][0] for k in shared)
            raise ValueError(f"out: {name} and {other} share memory; each output needs its own array")
    return arrays[0], arrays[1], arrays[2], arrays[3] if with_t else None


_KINDS = {np.float64: 0, np.uint8: 2}  # call_arrays.first_unfit's dtype codes


POOL_MIN_BYTES = 32 << 20  # frames at least this big reuse a dropped frame's arrays …
POOL_MAX_BYTES = 256 << 20  # … up to this big (the one kept frame is memory a dropped frame would have freed)
_pool: dict[tuple, list[np.ndarray]] = {}
_pool_lock = ProcessLock()


def _fresh(specs: list[tuple[str, tuple[int, ...], type]]) -> list[np.ndarray]:
    """New output arrays, or those of the last frame of this shape if nothing refers to them any more.

    Fresh memory above glibc's mmap threshold is page-faulted on every call (and
    a VM may return freed pages to its host), about a tenth of a large frame's
    render.  An array is reused only
    when the pool holds the last reference to it, so no caller ever sees its
    arrays change under it.
    """
    key = tuple((shape, np.dtype(dtype).str) for _, shape, dtype in specs)
    size = sum(math.prod(shape) * np.dtype(dtype).itemsize for _, shape, dtype in specs)
    if not POOL_MIN_BYTES <= size <= POOL_MAX_BYTES:
        return [np.empty(shape, dtype) for _, shape, dtype in specs]
    with _pool_lock:
        kept = _pool.get(key)
        # referents: the pool's list, the loop variable, getrefcount's argument
        if kept is not None and all(sys.getrefcount(a) <= 3 for a in kept):
            return list(kept)
        arrays = [np.empty(shape, dtype) for _, shape, dtype in specs]
        _pool.clear()  # one frame kept, the last one's shape
        _pool[key] = list(arrays)
        return arrays


def _parameters(lib: Library, values: dict[str, float]) -> np.ndarray:
    """The kernel's parameter vector: `values` in the order the library reads them."""
    names = lib.info["params"]
    try:
        return np.array(list(map(values.__getitem__, names)), dtype=np.float64)
    except KeyError:
        raise RuntimeError(f"kernel expects parameters the scene lacks: {[n for n in names if n not in values]}") \
            from None


def _scene_scalars(scene: Scene, lib: Library) -> np.ndarray:
    """The kernel's parameter vector of `scene`, made once per scene and kernel (~6 µs a call otherwise).

    Kept on the frozen scene beside its kernel values; read-only, since every render of it shares it.
    """
    memo = scene.__dict__.get("_kernel_scalars")
    if memo is None:
        memo = {}
        object.__setattr__(scene, "_kernel_scalars", memo)  # not a field: equality and repr ignore it
    scalars = memo.get(lib.path)
    if scalars is None:
        scalars = _parameters(lib, scene.kernel_values())
        scalars.flags.writeable = False
        memo[lib.path] = scalars
    return scalars


def render_values(variant: Variant, values: dict[str, float] | None, width: int, height: int,
                  threads: int | None = None, spp: int = 1, with_t: bool = False,
                  out: Render | None = None, window: tuple[int, int, int, int] | None = None,
                  library: Library | None = None, scene: Scene | None = None) -> Render:
    """The kernel on a raw parameter dict, unvalidated (docs/scene.md §10's mirrored scene, depth 3), or
    (`values` None) on `scene`'s own numbers.

    `window` (row0, row1, col0, col1) renders just those pixels of the
    width × height frame; the result's arrays then have the window's shape.
    `library` replaces the variant's own (a test's or benchmark's build of other C);
    `scene`, when given, labels the result (`Render.scene`) as a render of it.
    """
    width, height = check_size(width, height)
    threads, k = check_threads(threads), check_spp(spp)
    if not isinstance(with_t, (bool, np.bool_)):
        raise TypeError(f"with_t: must be True or False, got {type(with_t).__name__} {with_t!r:.20}")
    r0, r1, c0, c1 = (0, height, 0, width) if window is None else check_window(window, width, height)
    rows, cols = r1 - r0, c1 - c0
    check_render_memory(cols, rows, k * k, with_t=with_t, threads=threads, outputs=out is None)
    radiance, pcode, rcode, tvals = output_buffers(rows, cols, with_t, out)
    if values is None and scene is None:
        raise TypeError("render_values: needs the parameter values or the scene")
    lib = library or scene_library(variant)
    scalars = _scene_scalars(scene, lib) if values is None else _parameters(lib, values)  # type: ignore[arg-type]

    start = time.perf_counter()
    if k == 1:
        Call(lib, scalars, (), (), (radiance, pcode, rcode, tvals)).run(
            height, width, (r0, r1, c0, c1), threads, tile=_tile(rows * cols), min_parallel=PARALLEL_PIXELS)
    else:
        def band(a: int) -> None:
            # the k×k strata of a pixel are the pixels of the k-times finer grid of the same frame
            b = min(a + SUPERSAMPLE_BAND, r1)
            n = b - a
            rad = np.empty((n * k, cols * k, 3))
            pc = np.empty((n * k, cols * k), dtype=np.uint8)
            rc = np.empty_like(pc)
            tv = np.empty((n * k, cols * k, 2)) if with_t else None
            Call(lib, scalars, (), (), (rad, pc, rc, tv)).run(height * k, width * k, (a * k, b * k, c0 * k, c1 * k))
            radiance[a - r0:b - r0] = rad.reshape(n, k, cols, k, 3).mean(axis=(1, 3))
            mid = k // 2  # codes and t of the stratum at (or right of) the pixel centre
            pcode[a - r0:b - r0], rcode[a - r0:b - r0] = pc[mid::k, mid::k], rc[mid::k, mid::k]
            if tv is not None:
                tvals[a - r0:b - r0] = tv[mid::k, mid::k]

        share(band, range(r0, r1, SUPERSAMPLE_BAND), threads)
    return Render(radiance, pcode, rcode, tvals, "symbolic", time.perf_counter() - start, scene=scene, spp=k * k,
                  filter=variant.filter)


def render_bands(scene: Scene, width: int, height: int, window: tuple[int, int, int, int], out: Render, *,
                 spp: int = 1, assembly: str = "regularized", threads: int | None = 1,
                 filter: str | None = None) -> Iterator[tuple[int, Render]]:
    """`window` of the width × height frame in bands of `out`'s rows, each rendered into `out`'s arrays:
    yields (the band's first row within the window, a Render of the band: a view of `out`).

    The bands are the window's render bit for bit (each is a window of the frame),
    and each band's arrays are overwritten by the next: a caller that only reduces
    or converts the frame (symcompile.dask's rgb8 and sums) keeps it in cache and
    never holds the window's float64 radiance.  Arguments are checked once, and at
    spp 1 each band is one kernel call on a `Call` made once per band height: a
    band costs what its kernel does, not render()'s ~70-190 µs of checks a call.
    """
    width, height = check_size(width, height)
    threads, k = check_threads(threads), check_spp(spp)
    r0, r1, c0, c1 = check_window(window, width, height)
    if not isinstance(out, Render) or out.t is not None or out.radiance.ndim != 3 \
            or out.radiance.shape[1:] != (c1 - c0, 3):
        raise ValueError(f"out: must be a Render without t of the window's {c1 - c0} columns")
    step = out.radiance.shape[0]
    output_buffers(step, c1 - c0, False, out)  # checks its arrays (dtype, layout, no sharing)
    variant = variant_of(scene, assembly, filter)
    check_render_memory(c1 - c0, min(step, r1 - r0), k * k, threads=threads, outputs=False)
    lib = scene_library(variant)
    scalars = _scene_scalars(scene, lib)
    bands: dict[int, tuple[Render, Call]] = {}
    for a in range(r0, r1, step):
        n = min(step, r1 - a)
        if n not in bands:
            band = out if n == step else Render(out.radiance[:n], out.pcode[:n], out.rcode[:n], None, "symbolic",
                                                0.0, scene=scene, spp=k * k, filter=variant.filter)
            bands[n] = band, Call(lib, scalars, (), (), (band.radiance, band.pcode, band.rcode, None))
        band, call = bands[n]
        if k == 1:
            call.run(height, width, (a, a + n, c0, c1), threads, tile=_tile(n * (c1 - c0)),
                     min_parallel=PARALLEL_PIXELS)
            yield a - r0, band
        else:  # the supersampled path of render_values, into this band's views
            yield a - r0, render_values(variant, None, width, height, threads, k * k, False, band, (a, a + n, c0, c1),
                                        scene=scene)

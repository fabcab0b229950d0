"""Frames as lazy dask arrays, one kernel call per chunk; sweeps of whole frames as one task each.

A chunk is `render(scene, width, height, window=…)` of the pixels it covers,
with docs/scene.md §1's pixel arithmetic of the whole frame, so the assembled array is
the frame bit for bit (tests/test_dask.py holds it to that).  Only the Scene (a
frozen dataclass) and plain numbers travel in the graph: each worker builds or
loads the kernel from the committed C into its own cache, under the cache's
file lock, the first time one of its tasks needs it.

Fields that are not float64 radiance (rgb8, pcode, rcode) and the frame's sums
and mean (`frame_sums`, `frame_mean`) never hold a chunk of float64 radiance:
the task renders its window in bands of rows (`BAND_PIXELS`) into one reused
buffer per thread and reduces each band while it is in cache, in C
(`runtime/pixels.py`).  In numpy, a 2048² chunk's rgb8 conversion had cost
1.5× its kernel time and its float64 sum 0.7× (docs/dask.md, "Measured").

Threads: a task renders on `threads=1` by default, because the scheduler
already runs one task per core (dask's threaded scheduler: one thread per
core; a LocalCluster: workers × threads per worker = the cores).  More kernel
threads per task would only oversubscribe them; pass `threads=N` when a worker
runs a single task at a time on N cores of its own.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator, Sequence
from typing import Any

import dask
import dask.array as da
import numpy as np
from dask.base import tokenize

from symcompile.memory import USABLE_FRACTION, available_bytes, check_spp, human, render_bytes
from symcompile.rendering import render
from symcompile.result import Render, check_size
from symcompile.runtime import pixels
from symcompile.runtime.calls import check_threads
from symcompile.runtime.frame import render_bands as frame_bands
from symcompile.scene import Scene
from symcompile.variant import ASSEMBLIES

DEFAULT_CHUNK = 2048  # pixels a side: ~100 MB of float64 radiance per chunk, ~25 ms of kernel on 2 threads
TASK_THREADS = 1  # kernel threads inside one task (see the module docstring)
# field → (trailing shape, dtype, what it is)
FIELDS: dict[str, tuple[tuple[int, ...], type]] = {
    "radiance": ((3,), np.float64),  # unclipped, as render() returns it
    "image": ((3,), np.float64),  # clipped to [0, 1]; NaN stays NaN
    "rgb8": ((3,), np.uint8),  # what an image file holds: round(255 × clipped), NaN painted magenta
    "pcode": ((), np.uint8),
    "rcode": ((), np.uint8),
}
FIELD_BYTES = {"radiance": 0, "image": 24, "rgb8": 3, "pcode": 1, "rcode": 1}  # per pixel: the field's own array
BANDED = ("rgb8", "pcode", "rcode")  # fields made band by band, without the chunk's float64 radiance
# Pixels of one band: its radiance (24 B a pixel, 768 KiB) stays in a 1 MiB L2 until it is reduced.  On 2048
# columns (16 rows) a band's render call costs ~0.1 ms over its kernel's ~3 ms; 8-128 rows measured alike.
BAND_PIXELS = 32_768


def check_chunks(chunks: object) -> tuple[int, int]:
    """`chunks`: a positive int (square chunks) or a (rows, cols) pair of them."""
    def whole(value: object) -> bool:
        return not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, np.integer)) and value >= 1

    if whole(chunks):
        return int(chunks), int(chunks)  # type: ignore[call-overload]
    if isinstance(chunks, Sequence) and not isinstance(chunks, str) and len(chunks) == 2 \
            and all(whole(c) for c in chunks):
        return int(chunks[0]), int(chunks[1])
    raise ValueError(f"chunks: must be a positive integer or a (rows, cols) pair of them, got {chunks!r}")


def check_field(field: object) -> str:
    if field not in FIELDS:
        raise ValueError(f"field: must be one of {', '.join(FIELDS)}, got {field!r}")
    return field  # type: ignore[return-value]


def check_assembly(assembly: object) -> str:
    if assembly not in ASSEMBLIES:
        raise ValueError(f"assembly: must be one of {ASSEMBLIES}, got {assembly!r}")
    return assembly  # type: ignore[return-value]


def task_threads(threads: object) -> int:
    """Kernel threads per task: 1 unless asked (None means all cores of the worker's machine)."""
    return check_threads(threads)


def band_rows(cols: int) -> int:
    return max(1, BAND_PIXELS // cols)


def chunk_bytes(rows: int, cols: int, spp: int, field: str, threads: int) -> int:
    """Peak bytes of one chunk's task: the render's buffers (a band's, for a banded field) and the field's own."""
    own = rows * cols * FIELD_BYTES.get(field, 0)
    if field in BANDED or field == "sums":
        return render_bytes(cols, min(rows, band_rows(cols)), spp, threads=threads) + own
    return render_bytes(cols, rows, spp, threads=threads) + own


def _check_chunk_memory(rows: int, cols: int, spp: int, field: str, threads: int) -> None:
    """A chunk that cannot fit here is refused now, not on every worker (a proxy: workers are alike)."""
    need = chunk_bytes(rows, cols, spp, field, threads)
    have = available_bytes()
    if have is not None and need > USABLE_FRACTION * have[0]:
        raise ValueError(f"chunks: a {rows}x{cols} chunk at spp {spp} needs {human(need)}, but {human(have[0])} "
                         f"is available ({have[1]}): choose smaller chunks")


_bands = threading.local()  # per thread: the one band buffer its tasks reuse (a Render of BAND_PIXELS pixels)


def _band_buffer(rows: int, cols: int) -> Render:
    kept = getattr(_bands, "render", None)
    if kept is None or kept.radiance.shape[:2] != (rows, cols):
        kept = _bands.render = Render(np.empty((rows, cols, 3)), np.empty((rows, cols), np.uint8),
                                      np.empty((rows, cols), np.uint8), None, "symbolic", 0.0)
    return kept


def render_bands(scene: Scene, width: int, height: int, window: tuple[int, int, int, int], spp: int,
                 assembly: str, threads: int) -> Iterator[tuple[int, Render]]:
    """The window in bands of `band_rows` into this thread's reused buffer (runtime/frame.py::render_bands)."""
    cols = window[3] - window[2]
    return frame_bands(scene, width, height, window, _band_buffer(min(band_rows(cols), window[1] - window[0]), cols),
                       spp=spp, assembly=assembly, threads=threads)


def render_chunk(scene: Scene, width: int, height: int, spp: int, assembly: str, field: str, threads: int,
                 block_info: dict | None = None) -> np.ndarray:
    """One chunk of the frame: the task each block of `render_array` runs."""
    (r0, r1), (c0, c1) = block_info[None]["array-location"][:2]  # type: ignore[index]
    window = (r0, r1, c0, c1)
    if field not in BANDED:
        out = render(scene, width, height, assembly=assembly, threads=threads, spp=spp, window=window)
        return out.image if field == "image" else out.radiance
    tail, dtype = FIELDS[field]
    chunk = np.empty((r1 - r0, c1 - c0, *tail), dtype)
    for at, band in render_bands(scene, width, height, window, spp, assembly, threads):
        rows = slice(at, at + band.radiance.shape[0])
        if field == "rgb8":
            pixels.rgb8(band.radiance, chunk[rows])
        else:
            chunk[rows] = getattr(band, field)
    return chunk


def chunk_sums(scene: Scene, width: int, height: int, spp: int, assembly: str, threads: int, rows: int, cols: int,
               block_info: dict | None = None) -> np.ndarray:
    """A (1, 1, 3) block: the channel sums of the chunk at this block's place in the grid of chunks."""
    i, j = block_info[None]["chunk-location"][:2]  # type: ignore[index]
    window = (i * rows, min((i + 1) * rows, height), j * cols, min((j + 1) * cols, width))
    sums = [pixels.channel_sums(band.radiance)
            for _, band in render_bands(scene, width, height, window, spp, assembly, threads)]
    # the bands' pairwise sums added in order: error ≤ bands × 1.1e-16 of the sum (radiance is not negative)
    return np.sum(sums, axis=0).reshape(1, 1, 3)


def render_array(scene: Scene, width: int, height: int, chunks: int | tuple[int, int] = DEFAULT_CHUNK,
                 field: str = "radiance", spp: int = 1, assembly: str = "regularized",
                 threads: int | None = TASK_THREADS) -> da.Array:
    """The frame as a lazy dask array: (H, W, 3) for radiance/image/rgb8, (H, W) uint8 for pcode/rcode.

    Each chunk is one `render(..., window=…)` call when computed, on any
    scheduler (threads, processes, a distributed Client).  `chunks` is a side
    or a (rows, cols) pair; `threads` are the kernel threads inside one task.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: must be a symcompile.Scene, got {type(scene).__name__}")
    width, height = check_size(width, height)
    rows, cols = check_chunks(chunks)
    field, k = check_field(field), check_spp(spp)
    assembly, threads = check_assembly(assembly), task_threads(threads)
    rows, cols = min(rows, height), min(cols, width)
    _check_chunk_memory(rows, cols, k * k, field, threads)
    tail, dtype = FIELDS[field]
    blocks = (da.core.normalize_chunks(rows, (height,))[0], da.core.normalize_chunks(cols, (width,))[0])
    blocks += tuple((n,) for n in tail)
    token = tokenize(scene, width, height, blocks, field, k * k, assembly, threads)
    return da.map_blocks(render_chunk, chunks=blocks, dtype=dtype, meta=np.empty((0,) * (2 + len(tail)), dtype),
                         name=f"symcompile-{field}-{token}", scene=scene, width=width, height=height, spp=k * k,
                         assembly=assembly, field=field, threads=threads)


def frame_sums(scene: Scene, width: int, height: int, chunks: int | tuple[int, int] = DEFAULT_CHUNK, spp: int = 1,
               assembly: str = "regularized", threads: int | None = TASK_THREADS) -> da.Array:
    """The channel sums of every chunk of the frame, lazy: a (row chunks, column chunks, 3) float64 array.

    A task renders its chunk in bands into a reused buffer and sums each band in
    C, so no float64 radiance of a chunk is ever held; `.sum(axis=(0, 1))` is
    the frame's sum (dask reduces the blocks), and `frame_mean` divides it.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: must be a symcompile.Scene, got {type(scene).__name__}")
    width, height = check_size(width, height)
    rows, cols = check_chunks(chunks)
    k, assembly, threads = check_spp(spp), check_assembly(assembly), task_threads(threads)
    rows, cols = min(rows, height), min(cols, width)
    _check_chunk_memory(rows, cols, k * k, "sums", threads)
    grid = ((1,) * -(-height // rows), (1,) * -(-width // cols), (3,))
    token = tokenize(scene, width, height, rows, cols, k * k, assembly, threads)
    return da.map_blocks(chunk_sums, chunks=grid, dtype=np.float64, meta=np.empty((0, 0, 0)),
                         name=f"symcompile-sums-{token}", scene=scene, width=width, height=height, spp=k * k,
                         assembly=assembly, threads=threads, rows=rows, cols=cols)


def frame_mean(scene: Scene, width: int, height: int, chunks: int | tuple[int, int] = DEFAULT_CHUNK, spp: int = 1,
               assembly: str = "regularized", threads: int | None = TASK_THREADS) -> da.Array:
    """The frame's mean radiance (R, G, B), lazy (a (3,) dask array): `render_array(...).mean(axis=(0, 1))`
    without a chunk of float64 radiance (`frame_sums`); equal to it to summation order (~1e-15 relative)."""
    width, height = check_size(width, height)
    return frame_sums(scene, width, height, chunks, spp, assembly, threads).sum(axis=(0, 1)) / (width * height)


def render_frame(scene: Any, width: int, height: int, spp: int, assembly: str, with_t: bool,
                 threads: int, index: int) -> Render:
    """One frame of a sweep (the task of `render_many`); `scene` may arrive from an upstream task."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scenes[{index}]: must be a symcompile.Scene, got {type(scene).__name__}")
    return render(scene, width, height, assembly=assembly, threads=threads, spp=spp, with_t=with_t)


def _is_lazy(value: object) -> bool:
    """A dask collection (Delayed) or a distributed Future that will yield the scene."""
    from distributed import Future

    return dask.is_dask_collection(value) or isinstance(value, Future)


def render_many(scenes: Sequence[Any], width: int, height: int, client: Any = None, *, spp: int = 1,
                assembly: str = "regularized", with_t: bool = False,
                threads: int | None = TASK_THREADS) -> list[Render]:
    """Render every scene (a sweep), one task per frame; the Renders come back in the order given.

    `client` is a `distributed.Client`; None uses dask's current scheduler (a
    default Client if one exists, else threads).  A scene may also be a
    Delayed or Future that yields one: it is checked where it is rendered.
    """
    if isinstance(scenes, (Scene, str)) or not isinstance(scenes, Sequence):
        raise ValueError(f"scenes: must be a sequence of symcompile.Scene, got {type(scenes).__name__}")
    for n, scene in enumerate(scenes):
        if not isinstance(scene, Scene) and not _is_lazy(scene):
            raise TypeError(f"scenes[{n}]: must be a symcompile.Scene, got {type(scene).__name__}")
    width, height = check_size(width, height)
    k, assembly, threads = check_spp(spp), check_assembly(assembly), task_threads(threads)
    if not scenes:
        return []
    task = dask.delayed(render_frame, pure=True)
    frames = [task(scene, width, height, k * k, assembly, bool(with_t), threads, n,
                   dask_key_name=f"symcompile-frame-{n}-{tokenize(scene, width, height, k, assembly, with_t)}")
              for n, scene in enumerate(scenes)]
    if client is not None:
        return list(client.gather(client.compute(frames)))
    return list(dask.compute(*frames))

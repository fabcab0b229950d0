"""Beyond one machine: frames and sweeps on Dask, big frames to Zarr, compiled functions on dask arrays.

    import symcompile.dask as sd          # pip install -e '.[dask]' in the checkout
    arr = sd.render_array(scene, 16384, 16384, chunks=2048)   # lazy (H, W, 3) float64, a kernel call per chunk
    frames = sd.render_many(scenes, 512, 512, client=client)  # a sweep: a list of Render, in order
    mean = sd.frame_mean(scene, 16384, 16384).compute()      # (3,): no chunk of float64 radiance is held
    f = symcompile.compile(args, expr); f(dask_x, dask_y)     # lazy dask arrays, a kernel call per block

Any scheduler works (threads, processes, a distributed Client); tasks render
on one kernel thread each by default (see `frames`).
"""

from __future__ import annotations

try:
    import dask.array  # noqa: F401
    import distributed  # noqa: F401
except ImportError as err:  # pragma: no cover - depends on the environment
    raise ImportError(f"symcompile.dask needs the [dask] extra: pip install -e '.[dask]' in the checkout "
                      f"({err})") from err

from symcompile.dask.frames import (
    DEFAULT_CHUNK,
    FIELDS,
    TASK_THREADS,
    frame_mean,
    frame_sums,
    render_array,
    render_many,
)
from symcompile.dask.schedulers import compute, scheduler
from symcompile.dask.stores import write_zarr
from symcompile.function.on_dask import call_on_dask

__all__ = ["DEFAULT_CHUNK", "FIELDS", "TASK_THREADS", "call_on_dask", "compute", "frame_mean", "frame_sums",
           "scheduler",
           "render_array", "render_many", "write_zarr"]

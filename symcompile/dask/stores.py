"""A dask array streamed into a Zarr store, chunk by chunk, appearing under its name only when complete.

The chunks are written by the tasks that compute them (dask's `store`), so no
process holds the frame.  The store is built in a hidden folder beside the
target and renamed into place at the end: a run that fails or is interrupted
leaves no half-written store under the name (and an earlier store, replaced
only by a complete one, survives it).  Zarr chunks are the dask chunks, so no
two tasks write one Zarr chunk and no lock is needed.
"""

from __future__ import annotations

import os
import shutil
import uuid
from pathlib import Path
from typing import Any

import dask.array as da

from symcompile.dask.schedulers import compute

ZARR_MARKERS = ("zarr.json", ".zarray", ".zgroup")  # what a Zarr v3 or v2 store holds at its top


def is_zarr_store(path: Path) -> bool:
    return path.is_dir() and any((path / marker).exists() for marker in ZARR_MARKERS)


def check_zarr_target(path: str | os.PathLike[str], parameter: str = "path") -> Path:
    """A place a store may be written: a new name, or an earlier Zarr store (replaced), in a writable folder."""
    target = Path(path)
    if target.exists() and not is_zarr_store(target):
        raise ValueError(f"{parameter}: {target} exists and is not a Zarr store; it is not replaced")
    folder = target.absolute().parent
    if not folder.is_dir():
        raise ValueError(f"{parameter}: folder {folder} does not exist (create it first)")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{parameter}: folder {folder} is not writable")
    return target


def write_zarr(array: da.Array, path: str | os.PathLike[str], *, attrs: dict[str, Any] | None = None,
               client: Any = None, progress: bool = False, parameter: str = "path") -> Path:
    """Write `array` as a Zarr array at `path` (its chunks the dask chunks, `attrs` its attributes)."""
    import zarr

    target = check_zarr_target(path, parameter)
    staging = target.absolute().parent / f".{target.name}.partial-{uuid.uuid4().hex[:8]}"
    try:
        # write_empty_chunks: zarr otherwise compares every chunk with the fill value before encoding it, which
        # cost 65 ms of CPU a 2048² rgb8 chunk (its zstd 11 ms, its kernel 120 ms); a frame's chunks are not empty
        store = zarr.create_array(store=str(staging), shape=array.shape, chunks=array.chunksize, dtype=array.dtype,
                                  attributes=attrs or {}, config={"write_empty_chunks": True})
        compute([da.store(array, store, lock=False, compute=False)], client, progress)
        if target.exists():  # an earlier store: swapped out only now that the new one is complete
            old = staging.with_name(f".{target.name}.old-{uuid.uuid4().hex[:8]}")
            os.replace(target, old)
            os.replace(staging, target)
            shutil.rmtree(old)
        else:
            os.replace(staging, target)
    finally:
        if staging.exists():
            shutil.rmtree(staging)
    return target

"""Rendered pixels reduced in one C pass while they are in cache: 8-bit RGB, and the channels' sums.

A chunk of a big frame that is only stored as 8-bit RGB, or only averaged,
need not exist as float64 radiance: `symcompile.dask` renders it in bands of
rows into one reused buffer and hands each band to these.  In numpy the
conversion (`images.to_rgb8`: isnan, clip, scale, round, cast, in several
passes) took 174 ms for a 2048² chunk and its float64 sum over (rows, cols)
81 ms, against 120 ms of kernel on one thread; here a band costs a few
percent of its kernel time.  `rgb8` equals `images.to_rgb8` bit for bit
(tests/test_dask_reductions.py); `channel_sums` sums pairwise, as numpy does.
Compiled once per machine into the kernel cache by `jit/build.py::build_extension`.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np

from symcompile.jit.build import build_extension

SOURCE = Path(__file__).with_name("csrc") / "pixels.c"  # the C, shipped as package data


@functools.cache
def module() -> Any:
    """The built extension (built on first use, then from the cache); numpy's headers and version are in its key.

    -fno-trapping-math lets gcc vectorise the clip's selects (rgb8: 5 → 1 ns a value); it changes no result.
    """
    return build_extension("symc_pixels", SOURCE, (f"-I{np.get_include()}", f'-DSYMC_NUMPY_VERSION="{np.__version__}"',
                                                   "-fno-trapping-math"))


def rgb8(radiance: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """(…, 3) float64 radiance → (…, 3) uint8 RGB as `images.to_rgb8` makes it (NaN pixels magenta), into `out`."""
    if out is None:
        out = np.empty(np.shape(radiance), dtype=np.uint8)
    module().rgb8(radiance, out)
    return out


def channel_sums(radiance: np.ndarray) -> np.ndarray:
    """The (3,) sums of a C-contiguous (…, 3) float64 array over all its pixels (pairwise: ~log2(n) ulps)."""
    return np.array(module().channel_sums(radiance))

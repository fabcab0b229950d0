"""A kernel call's arrays in C: `out=` checks, their overlaps, and the pointer tables a kernel reads.

A function of many outputs paid per call for each of them in Python: checking
`out=` (shape, dtype, layout: ~2 µs an array), their overlaps (numpy's
byte_bounds, ~5 µs an array) and cffi's pointer conversions (~1 µs an array):
4.4 ms a call for the pendulum's 506 outputs, at any number of points.
`first_unfit`, `overlaps` and `pointers` do that in C (csrc/call_arrays.c); Python
still writes the error messages (`unfit`).  A render's four outputs gain too:
84 → 46 µs a small frame.  Compiled once per machine into the kernel cache by
`jit/build.py::build_extension`.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np

from symcompile.jit.build import build_extension

SOURCE = Path(__file__).with_name("csrc") / "call_arrays.c"  # the C, shipped as package data
FLOAT64, BOOL, UINT8, FLOAT32 = 0, 1, 2, 3  # first_unfit's dtype codes (csrc/call_arrays.c)


@functools.cache
def module() -> Any:
    """The built extension (built on first use, then from the cache); numpy's headers and version are in its key."""
    return build_extension("symc_call_arrays", SOURCE,
                           (f"-I{np.get_include()}", f'-DSYMC_NUMPY_VERSION="{np.__version__}"'))


def unfit(array: Any, shape: tuple[int, ...], dtype: Any) -> str:
    """What is wrong with an `out=` array `first_unfit` refused, in words (for the error message)."""
    if not isinstance(array, np.ndarray):
        return f"got {type(array).__name__}"
    wrong = [f"dtype {array.dtype}"] if array.dtype != np.dtype(dtype) else []
    wrong += [f"shape {array.shape}"] if array.shape != tuple(shape) else []
    wrong += ["not C-contiguous"] if not array.flags.c_contiguous else []
    wrong += ["read-only"] if not array.flags.writeable else []
    return "got " + ", ".join(wrong or [f"{array.dtype} {array.shape}"])

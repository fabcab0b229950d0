"""The runtime's C helpers: the one-state call, a call's tables and checks of its arrays, thread placement.

An ODE integrator calls a compiled right-hand side once per state with plain
floats.  In Python, checking and packing 44 floats, a cffi call and wrapping
two result arrays took ~7 µs around a kernel of 0.85 µs (the 10-link
pendulum); `call` does the same work in ~1 µs.  A function of many outputs
paid per call for each of them in Python: checking `out=` (shape, dtype,
layout: ~2 µs an array), their overlaps (numpy's byte_bounds, ~5 µs an
array) and cffi's pointer conversions (~1 µs an array): 4.4 ms a call for
the pendulum's 506 outputs, at any number of points.  `first_unfit`,
`overlaps` and `pointers` do that in C; Python still writes the error
messages (a render's four outputs too: 84 → 46 µs a small frame).  `place`
and `release` set the pool's threads' CPU affinity around a hand-off
(runtime/loop.py::helpers).

One hand-written CPython extension (not generated), compiled once per
machine into the kernel cache by `jit/build.py::build_extension`; it knows
nothing of sympy.  `call` takes a *spec* — the address of a kernel's
`symc_point`, the argument count, the output layout — and the call's tuple of
values; a value that is not exactly a Python float makes it return
NotImplemented, and the caller takes the general path (which checks,
broadcasts and names errors).
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np

from symcompile.jit.build import Library, build_extension

ONE_ARRAY, ARRAYS, SCALARS = 0, 1, 2  # the result: one array; a tuple of arrays; a tuple of numpy scalars

SOURCE = Path(__file__).with_name("csrc") / "native.c"


def unfit(array: Any, shape: tuple[int, ...], dtype: Any) -> str:
    """What is wrong with an `out=` array `first_unfit` refused, in words (for the error message)."""
    if not isinstance(array, np.ndarray):
        return f"got {type(array).__name__}"
    wrong = [f"dtype {array.dtype}"] if array.dtype != np.dtype(dtype) else []
    wrong += [f"shape {array.shape}"] if array.shape != tuple(shape) else []
    wrong += ["not C-contiguous"] if not array.flags.c_contiguous else []
    wrong += ["read-only"] if not array.flags.writeable else []
    return "got " + ", ".join(wrong or [f"{array.dtype} {array.shape}"])


@functools.cache
def module() -> Any:
    """The built extension (built on first use, then from the cache)."""
    return build_extension("symc_native", SOURCE, (f"-I{np.get_include()}", f'-DSYMC_NUMPY_VERSION="{np.__version__}"'))


def point_call() -> Any:
    """`call(spec, values)`: one state through a kernel's `symc_point`."""
    return module().call


def spec(library: Library, n_args: int, shapes: list[tuple[int, ...]], layout: int) -> tuple:
    """What `call` needs to know of one compiled function: its kernel's address and the result's layout.

    The library stays loaded for the life of the process (`jit/build.py` never
    unloads one), so the address stays valid.
    """
    if layout not in (ONE_ARRAY, ARRAYS, SCALARS) or layout == ONE_ARRAY and len(shapes) != 1:
        raise ValueError(f"layout: {layout} does not describe {len(shapes)} outputs")
    address = int(library.ffi.cast("uintptr_t", library.ffi.addressof(library.lib, "symc_point")))
    total = sum(int(np.prod(s, dtype=np.int64)) for s in shapes)
    return address, n_args, total, layout, tuple(tuple(int(d) for d in s) for s in shapes)

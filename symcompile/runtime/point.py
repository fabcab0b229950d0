"""The one-state call: a compiled function on plain floats, through its kernel's `symc_point`, in C.

An ODE integrator calls a compiled right-hand side once per state with plain
floats.  In Python, checking and packing 44 floats, a cffi call and wrapping
two result arrays took ~7 µs around a kernel of 0.85 µs (the 10-link
pendulum); `call` does the same work in ~1 µs.

`call` takes a *spec* — the address of a kernel's `symc_point`, the argument
count, the output layout — and the call's tuple of values; a value that is not
exactly a Python float makes it return NotImplemented, and the caller takes
the general path (which checks, broadcasts and names errors).  The extension
(csrc/point_call.h, hand-written, knows nothing of sympy) is a part of the
call_arrays extension (runtime/call_arrays.py), compiled once per machine into
the kernel cache by `jit/build.py::build_extension`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from symcompile.jit.build import Library
from symcompile.runtime import call_arrays

ONE_ARRAY, ARRAYS, SCALARS = 0, 1, 2  # the result: one array; a tuple of arrays; a tuple of numpy scalars
AS_LIST = 4  # a flag beside ARRAYS or SCALARS: a list rather than a tuple (lambdify's container for a list)
def module() -> Any:
    """The extension that holds `call` (call_arrays'): one build of the two helpers' C on a cold cache."""
    return call_arrays.module()


def point_call() -> Any:
    """`call(spec, values)`: one state through a kernel's `symc_point`."""
    return module().call


def spec(library: Library, n_args: int, shapes: list[tuple[int, ...]], layout: int) -> tuple:
    """What `call` needs to know of one compiled function: its kernel's address and the result's layout.

    The library stays loaded for the life of the process (`jit/build.py` never
    unloads one), so the address stays valid.
    """
    if layout not in (ONE_ARRAY, ARRAYS, SCALARS, ARRAYS | AS_LIST, SCALARS | AS_LIST) \
            or layout == ONE_ARRAY and len(shapes) != 1:
        raise ValueError(f"layout: {layout} does not describe {len(shapes)} outputs")
    address = int(library.ffi.cast("uintptr_t", library.ffi.addressof(library.lib, "symc_point")))
    total = sum(int(np.prod(s, dtype=np.int64)) for s in shapes)
    return address, n_args, total, layout, tuple(tuple(int(d) for d in s) for s in shapes)

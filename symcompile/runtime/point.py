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

from collections.abc import Sequence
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


def _address(library: Library) -> int:
    return int(library.ffi.cast("uintptr_t", library.ffi.addressof(library.lib, "symc_point")))


def spec(library: Library, n_args: int, shapes: list[tuple[int, ...]], layout: int,
         single: Library | None = None, read: Sequence[bool] | None = None) -> tuple:
    """What `call` needs to know of one compiled function: its kernel's address and the result's layout;
    `single`, the float32 kernel's library (None until a call needs it), and `read`, the arguments the
    expressions read (numpy's promotion sees those: function/arguments.py's `real_of`; None until a
    call has a float32: until then such a call returns NotImplemented).

    The library stays loaded for the life of the process (`jit/build.py` never
    unloads one), so the address stays valid.
    """
    if layout not in (ONE_ARRAY, ARRAYS, SCALARS, ARRAYS | AS_LIST, SCALARS | AS_LIST) \
            or layout == ONE_ARRAY and len(shapes) != 1:
        raise ValueError(f"layout: {layout} does not describe {len(shapes)} outputs")
    total = sum(int(np.prod(s, dtype=np.int64)) for s in shapes)
    mask = bytes(bool(r) for r in read) if read is not None else None
    if mask is not None and len(mask) != n_args:
        raise ValueError(f"read: one truth value per argument ({n_args}), got {len(mask)}")
    return (_address(library), n_args, total, layout, tuple(tuple(int(d) for d in s) for s in shapes),
            0 if single is None else _address(single), mask)

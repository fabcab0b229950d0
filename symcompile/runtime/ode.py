"""An ODE right-hand side M(y)·ẏ = F(y) in one C call: the kernel's M and F, then the solve, in C.

PyDy's generated right-hand side evaluates M and F in C and solves with
numpy.linalg.solve per call: for one state the solve and its Python around
it cost several times the evaluation.  Here one C call (csrc/ode.c,
hand-written, knows nothing of sympy) reads the state, calls a compiled
kernel's `symc_point` for G, A and b (function/ode.py: the rows of M that
are constant unit rows give their derivatives G directly; A·x = b is the
rest), factors A by LU with partial pivoting, solves, and returns ẏ as a
new float64 array — for a state (n,) or each column of (n, k).  `jac` also
solves for ∂ẏ/∂y from the kernel's forward-mode derivatives.

A call returns NotImplemented when a value is not in the plain form (a
float64 C-contiguous y, float constants): the caller checks and converts,
then calls again.  A failure comes back as a tuple (what, column, index,
value), what indexing FAILURES, for the caller to name the time and state.
Compiled once per machine into the kernel cache by
`jit/build.py::build_extension`.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from symcompile.jit.build import Library, build_extension

SOURCE = Path(__file__).with_name("csrc") / "ode.c"  # the C, shipped as package data
# what a failure tuple's first entry names (csrc/ode.c's enum, from 1)
FAILURES = (None, "G", "A", "b", "singular", "ydot", "jac", "scratch")


@functools.cache
def module() -> Any:
    """The built extension (built on first use, then from the cache); numpy's headers and version are in its key."""
    return build_extension("symc_ode", SOURCE, (f"-I{np.get_include()}", f'-DSYMC_NUMPY_VERSION="{np.__version__}"'))


def plan(library: Library, has_time: bool, n_states: int, n_constants: int, known: Sequence[int],
         rest: Sequence[int], derivatives: bool) -> Any:
    """The capsule `rhs`/`jac` take: the kernel's `symc_point` (inputs [t] y constants; outputs G, A, b
    and, with `derivatives`, their Jacobians wrt the states), and which state each G entry and each of
    A's columns is.  The library stays loaded for the life of the process, so the address stays valid."""
    address = int(library.ffi.cast("uintptr_t", library.ffi.addressof(library.lib, "symc_point")))
    return module().plan(address, has_time, n_states, n_constants, list(known), list(rest), derivatives)


def rhs_call() -> Any:
    """`rhs(plan, t, y, constants)`: ẏ of shape y.shape, NotImplemented, or a failure tuple."""
    return module().rhs


def jac_call() -> Any:
    """`jac(plan, t, y, constants)`: ∂ẏ/∂y (n, n) for y of shape (n,), NotImplemented, or a failure tuple."""
    return module().jac

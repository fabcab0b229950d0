"""Runtimes over compiled kernels: the scene's plain render (`frame.py`) and the loop runner all share.

Only `runtime/calls.py` calls a compiled library; the runtimes prepare numpy
buffers and arguments for it.
"""

from symcompile.runtime import call_arrays, ode, pixels, pool
from symcompile.runtime.calls import available_cores
from symcompile.runtime.frame import render_values, variant_of

__all__ = ["available_cores", "build_helpers", "render_values", "variant_of"]


def build_helpers() -> None:
    """The runtime's C extensions (a kernel call's array checks and tables, the one-state call, the
    ODE right-hand side's solve, a frame's pixel conversions and sums, the hand-off to threads), built into
    the kernel cache now rather than on first use."""
    call_arrays.module()  # the one-state call's C (runtime/point.py) is a part of it
    ode.module()
    pixels.module()
    if pool.available():
        pool.module()

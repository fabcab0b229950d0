"""Runtimes over compiled kernels: the scene's plain render (`frame.py`) and the loop runner all share.

Only `runtime/loop.py` calls a compiled library; the runtimes prepare numpy
buffers and arguments for it.
"""

from symcompile.runtime import native, pool
from symcompile.runtime.frame import render_values, variant_of
from symcompile.runtime.loop import available_cores

__all__ = ["available_cores", "build_helpers", "render_values", "variant_of"]


def build_helpers() -> None:
    """The runtime's C extensions (every kernel call packs its output table in one; hand-offs to threads
    run in the other), built into the kernel cache now rather than on the first render."""
    native.module()
    if pool.available():
        pool.module()

"""Runtimes over compiled kernels: `render` (the scene) and the loop runner they share.

Only `runtime/loop.py` calls a compiled library; the runtimes prepare numpy
buffers and arguments for it.
"""

from symcompile.runtime.frame import render, render_values, variant_of
from symcompile.runtime.loop import available_cores

__all__ = ["available_cores", "render", "render_values", "variant_of"]

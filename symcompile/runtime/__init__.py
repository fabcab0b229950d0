"""Runtimes over compiled kernels: `render` (the scene) and the loop runner they share.

Only `runtime/loop.py` calls a compiled library; the runtimes prepare numpy
buffers and arguments for it.
"""

from symcompile.runtime.loop import available_cores
from symcompile.runtime.render import render, render_values, variant_of

__all__ = ["available_cores", "render", "render_values", "variant_of"]

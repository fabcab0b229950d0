"""symcompile — SymPy expressions compiled to fast C kernels.

The public API: `compile` (a user's expressions → a threaded, SIMD numpy
callable), and the chapter-4 scene built on the same core: `Scene`, `render`
(compiled kernel), `render_numeric` (numpy oracle) and `ledger` (SPEC §9's two
numbers).  Importing the package does not import sympy: the scene's runtime
never needs it, and `compile` loads it on first use.
"""

from __future__ import annotations

from typing import Any

from symcompile.ledger import Ledger, ledger
from symcompile.oracle.numeric import render_numeric
from symcompile.rendering import render
from symcompile.result import Render
from symcompile.scene import Scene, SceneError

__version__ = "0.2.0"
__all__ = ["compile", "CompileError", "Scene", "SceneError", "render", "render_numeric", "ledger", "Render", "Ledger",
           "fit"]


def compile(args: Any, expr: Any, wrt: Any = None) -> Any:
    """Compile SymPy expressions into a numpy callable: see `symcompile.expressions.function.compile`."""
    from symcompile.expressions.function import compile as _compile

    return _compile(args, expr, wrt)


def fit(target: Any, scene: Scene, free: Any, spp: int = 1, **options: Any) -> Any:
    """Fit scene parameters to a target image (Gauss–Newton with the compiled Jacobian; needs scipy, the
    `[fit]` extra): see `symcompile.gradients.fit.fit`."""
    from symcompile.gradients.fit import fit as _fit

    return _fit(target, scene, free, spp, **options)


def __getattr__(name: str) -> Any:
    if name == "CompileError":  # without importing sympy at package import
        from symcompile.expressions.front import CompileError

        return CompileError
    raise AttributeError(f"module 'symcompile' has no attribute {name!r}")

"""symcompile — SymPy expressions compiled to fast C kernels.

The public API: `compile` (a user's expressions → a threaded, SIMD numpy
callable), and the chapter-4 scene built on the same core: `Scene`, `render`
(compiled kernel), `render_numeric` (numpy oracle) and `ledger` (docs/scene.md §9's two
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


def compile(args: Any, expr: Any, wrt: Any = None, order: int = 1) -> Any:
    """Compile SymPy expressions of `args` into a threaded, SIMD, cached numpy callable.

    Parameters
    ----------
    args : a Symbol, or a sequence of them, as lambdify takes it
        The arguments, in the order the call takes them (distinct symbols;
        nested lists/tuples, MatrixSymbols, Matrices of Symbols, IndexedBases,
        f(t) and Derivatives too: docs/compile.md).
    expr : expression, (nested) list/tuple of expressions and Matrices, or a sympy Matrix
        What to compute.  Relationals and And/Or/Not give truth values.
    wrt : sequence of sympy.Symbol, optional
        Symbols of `args` to differentiate by: the call then returns
        ``(values, jacobian)``, each Jacobian with a trailing axis of len(wrt),
        by forward-mode differentiation of the expression DAG.
    order : 1 or 2
        With 2 (and `wrt`), ``(values, jacobian, hessian)``: each Hessian has
        two trailing axes of len(wrt) (forward over forward on the DAG).

    Returns
    -------
    f(*values, threads=None, out=None)
        Broadcasts numpy arrays and numbers by numpy's rules and returns one
        float64 ndarray (bool for truth values) per output: an expression gives
        an array of the broadcast shape, a Matrix shape + (m, n), a list a
        list and a tuple a tuple of them (lambdify's containers).  A call of plain numbers returns numpy scalars.
        ``threads`` caps the threads (default: all cores); ``out`` takes
        arrays of the result's structure to write into.  Dask arrays give lazy
        dask arrays (the ``[dask]`` extra).  ``f.c_source`` is the generated C,
        ``f.census`` its op counts.

    Raises
    ------
    CompileError (a ValueError)
        Naming what cannot be compiled (an unsupported function, a symbol not
        in `args`, …) and listing what is supported.

    Nothing is generated or built until the first call; the C is cached on
    disk, so another process skips sympy.  The full reference, with the
    supported functions and the semantics against `sympy.lambdify`, is
    docs/compile.md.

    Example
    -------
    >>> import sympy as sp, symcompile
    >>> x, y = sp.symbols("x y")
    >>> f = symcompile.compile([x, y], sp.sin(x) * y)
    >>> float(f(0.5, 2.0))  # doctest: +ELLIPSIS
    0.958851077208...
    """
    from symcompile.function.compiled import compile as _compile

    return _compile(args, expr, wrt, order)


def fit(target: Any, scene: Scene, free: Any, spp: int = 1, **options: Any) -> Any:
    """Fit the `free` scene parameters so that a render of `scene` matches `target` (inverse rendering).

    Scipy's trust-region least squares (`least_squares(method="trf")`, the `[fit]`
    extra) with the compiled Jacobian of the render: see `symcompile.gradients.fit.fit`
    for every option and docs/gradients.md for the method.
    """
    from symcompile.gradients.fit import fit as _fit

    return _fit(target, scene, free, spp, **options)


def __getattr__(name: str) -> Any:
    if name == "CompileError":  # without importing sympy at package import
        from symcompile.expressions.front import CompileError

        return CompileError
    raise AttributeError(f"module 'symcompile' has no attribute {name!r}")

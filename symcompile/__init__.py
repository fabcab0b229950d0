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
__all__ = ["compile", "CompileError", "c_function", "ode_function", "Scene", "SceneError", "render", "render_numeric",
           "ledger", "Render", "Ledger", "fit"]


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


def c_function(name: str, c_source: str, nargs: int = 1) -> Any:
    """A sympy function that `compile` evaluates as your C: `double name(double, …)` defined in `c_source`.

    The C is pasted into each kernel that calls it (make it `static inline`; libm is there) and the SIMD
    loop calls it lane by lane; a compile error in it comes back with the compiler's message on the first
    call.  Not differentiable (`wrt=` is refused) and real only.  Example::

        sq = c_function("sq", "static inline double sq(double x) { return x * x; }")
        f = compile(x, sq(x) + 1)

    Reference: docs/compile.md, "Your own C functions".
    """
    from symcompile.carried import c_function as _c_function

    return _c_function(name, c_source, nargs)


def ode_function(M: Any, F: Any, states: Any, constants: Any = (), *, time: Any = None, jac: bool = False) -> Any:
    """The right-hand side of M(y)·ẏ = F(y) as ``rhs(t, y, *constants)``, for scipy.integrate.solve_ivp.

    Parameters
    ----------
    M, F : sympy Matrix
        The mass matrix (n × n) and the forcing (n × 1), as KanesMethod's or
        LagrangesMethod's ``mass_matrix_full`` and ``forcing_full``.
    states : sequence (or Matrix) of q(t), u(t) dynamicsymbols or Symbols
        In the order of ``y``.
    constants : sequence of Symbols (or specified inputs f(t), held for a call)
        In the order the call takes their values.
    jac : bool
        Also compile ``rhs.jac(t, y, *constants)``, the Jacobian ∂ẏ/∂y, for
        implicit solvers (``solve_ivp(..., jac=rhs.jac)``).

    Returns
    -------
    rhs(t, y, *constants)
        ẏ as a new float64 array: ``y`` of shape (n,) or (n, k) (solve_ivp's
        ``vectorized=True``); the constants as numbers, one array of them
        (``args=(p,)``) or a mapping.  M and F are evaluated and solved (LU with
        partial pivoting) in one C call.  A singular or non-finite M, or a
        non-finite F or ẏ, raises ValueError naming the time and the state.

    Raises CompileError (a ValueError) naming the parameter and the rule for a
    malformed system; docs/ode.md is the reference.
    """
    from symcompile.function.ode import ode_function as _ode_function

    return _ode_function(M, F, states, constants, time=time, jac=jac)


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

"""Functions a kernel carries (symcompile/carried.py): Sums and Products of symbolic bounds as loops in C, and
a user's C function — against lambdify and SymPy's own evaluation (docs/compile.md, "Sums and products",
"Your own C functions")."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from symcompile import CompileError, c_function, compile

x, k, m, n = sp.symbols("x k m n")


def test_a_sum_of_symbolic_bounds_is_a_loop_in_c_and_agrees_with_lambdify():
    series = sp.Sum(x**k / sp.factorial(k), (k, 0, n))
    f, ref = compile([x, n], series), sp.lambdify([x, n], series)  # lambdify loops in Python
    v = np.linspace(-2, 2, 13)
    for bound in (0.0, 1.0, 7.0, 20.0):
        got = f(v, bound)
        want = np.array([ref(float(a), int(bound)) for a in v])
        np.testing.assert_allclose(got, want, rtol=1e-14, atol=0)
    assert f(1.0, 25.0) == pytest.approx(math.e, rel=1e-15)
    np.testing.assert_array_equal(f(v, np.arange(13.0)), [ref(float(a), b) for a, b in zip(v, range(13))])


def test_products_nested_loops_and_empty_ranges():
    nested = sp.Sum(sp.Product(x + k, (k, 1, m)), (m, 0, n))  # the inner bound is the outer index
    f = compile([x, n], nested)
    for a, b in ((0.5, 3), (-1.25, 5), (2.0, 0)):
        want = float(nested.subs({x: sp.Rational(a), n: b}).doit())
        assert f(a, float(b)) == pytest.approx(want, rel=1e-14)
    empty = compile([x, n], [sp.Sum(x, (k, 1, n)), sp.Product(x, (k, 1, n))])
    assert empty(2.0, 0.0) == [0.0, 1.0]  # hi < lo: no terms, as lambdify's range
    twice = compile([x, n], sp.Sum(k * x, (k, 1, n), (m, 1, n)))  # two limits: loops nested
    assert twice(1.0, 3.0) == 18.0


def test_bounds_that_are_not_finite_integers_raise_a_value_error_naming_the_loop():
    """lambdify's range raises on them; the kernel's loop flags them per thread and the call names the loop."""
    empty = compile([x, n], [sp.Sum(x, (k, 1, n)), sp.Product(x, (k, 1, n))])
    with pytest.raises(ValueError, match=r"Sum\(x, \(k, lo, hi\)\): its bounds lo and hi must be finite integers"):
        empty(2.0, 2.5)  # the one-state path
    assert empty(2.0, 2.0) == [4.0, 4.0]  # the flag does not outlive its call
    series = compile([x, n], sp.Sum(x**k / sp.factorial(k), (k, 0, n)))
    bounds = np.full(50_000, 4.0)
    for bad in (0.5, np.inf, -np.inf, np.nan):
        bounds[31_337] = bad  # one element among many, on helper threads too
        for threads in (1, 2):
            with pytest.raises(ValueError, match="at some element they are not"):
                series(np.ones_like(bounds), bounds, threads=threads)
    bounds[31_337] = 4.0
    np.testing.assert_array_equal(series(np.ones_like(bounds), bounds, threads=2), np.full(50_000, series(1.0, 4.0)))
    nested = compile([x, n], sp.Sum(sp.Product(x + k, (k, 1, m / 2)), (m, 0, n)))  # the inner bound m/2
    assert nested(1.0, 0.0) == 1.0
    with pytest.raises(ValueError, match=r"Product\(k \+ x, \(k, lo, hi\)\): its bounds"):
        nested(1.0, 1.0)  # m = 1: the inner loop's bound is 1/2


def test_loops_are_refused_where_they_cannot_be_compiled():
    with pytest.raises(CompileError, match="the free symbol y is not in args"):
        compile([x, n], sp.Sum(x * sp.Symbol("y"), (k, 0, n)))
    with pytest.raises(CompileError, match=r"wrt: symc_sum_\w+ .* has no derivative"):
        compile([x, n], sp.Sum(x**k, (k, 0, n)), wrt=[x])


def test_a_user_c_function_is_inlined_and_called_lane_by_lane():
    sq = c_function("sq", "static inline double sq(double x) { return x * x; }")
    f = compile(x, sq(x) + sp.sin(x))
    v = np.linspace(-3, 3, 11)
    np.testing.assert_array_equal(f(v), v * v + compile(x, sp.sin(x))(v))
    assert f(2.0) == 4.0 + math.sin(2.0)
    two = c_function("mix", "static inline double mix(double a, double b) { return a - 2.0 * b; }", nargs=2)
    assert compile([x, n], two(x, n))(5.0, 1.0) == 3.0
    other = c_function("sq", "static inline double sq(double x) { return x * x * x; }")  # same name, other C
    assert compile(x, other(x))(2.0) == 8.0 and compile(x, sq(x))(2.0) == 4.0  # its text is its identity
    with pytest.raises(TypeError, match="mix takes exactly 2 arguments"):  # SymPy checks nargs itself
        two(x)
    with pytest.raises(CompileError, match="wrt: sq .* has no derivative"):
        compile(x, sq(x), wrt=[x])


def test_c_function_checks_its_arguments_and_reports_the_compilers_message():
    for name in ("2x", "double", "a-b", ""):
        with pytest.raises(ValueError, match="name: must be a C identifier"):
            c_function(name, f"double {name}(double x) {{ return x; }}")
    with pytest.raises(ValueError, match=r"c_source: must be C text that defines g\(…\)"):
        c_function("g", "static double h(double x) { return x; }")
    with pytest.raises(ValueError, match="nargs: must be an integer from 1 to 64"):
        c_function("g", "static double g(double x) { return x; }", nargs=0)
    broken = c_function("broken", "static double broken(double x) { return x +; }")
    with pytest.raises(Exception, match="(?s)command: .*error"):
        compile(x, broken(x))(1.0)

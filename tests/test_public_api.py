"""The public surface documents itself: help() on it is the reference, and its example runs."""

from __future__ import annotations

import doctest

import pytest

import symcompile
from symcompile.cli import main


def test_help_of_compile_is_the_reference_and_its_example_runs():
    doc = symcompile.compile.__doc__
    for part in ("Parameters", "args :", "expr :", "wrt :", "Returns", "threads", "out", "Raises", "CompileError",
                 "docs/compile.md"):
        assert part in doc, part
    failures, tried = doctest.testmod(symcompile, verbose=False)
    assert tried >= 3 and failures == 0


def test_fit_says_the_method_it_uses(capsys):
    """`fit --help` said Gauss-Newton while the README said scipy's trf (issue 28 item 6)."""
    assert "trf" in symcompile.fit.__doc__ and "Gauss" not in symcompile.fit.__doc__
    with pytest.raises(SystemExit) as exit_:
        main(["--help"])
    listing = capsys.readouterr().out
    assert exit_.value.code == 0 and "least_squares, method trf" in " ".join(listing.split())


def test_a_float_constant_is_its_correctly_rounded_double_not_rounded_twice():
    """Floats were printed as 17 decimal digits and rounded again by C: this one, just past the halfway
    point between 1 and the next double, came out as 1.0 where float() and lambdify give 1.0000000000000002
    (issue 28 item 19)."""
    import numpy as np
    import sympy as sp

    x = sp.Symbol("x")
    for digits in ("1.00000000000000011102230246251565404236316680908203126",
                   "0.100000000000000005551115123125782702118158340454101563"):
        v = sp.Float(digits, 60)
        f = symcompile.compile([x], v * x)
        expected = sp.lambdify([x], v * x)(1.0)
        assert float(v) == expected and f(1.0) == expected and f(np.ones(3))[0] == expected
    g = symcompile.compile([x], sp.Float(0.85) * x)  # an ordinary Float keeps sympy's text
    assert "(0.84999999999999998)*in0" in g.c_source


def test_integer_powers_below_minus_eight_keep_their_subnormal_results():
    """x**-1024 at 2 was 0 (1/x**1024 overflows first) where numpy gives 5.56e-309 (issue 28 item 14)."""
    import numpy as np
    import sympy as sp

    x = sp.Symbol("x")
    for n, v in [(-1024, 2.0), (-1025, 2.0), (-1025, -2.0), (-9, 1e35), (-9, 3.0), (-12, -1.5), (-300, 1.5)]:
        f = symcompile.compile([x], x**n)
        want = np.power(v, float(n))
        assert f(v) == want, (n, v)  # libm's pow, as numpy's
        np.testing.assert_array_max_ulp(f(np.full(9, v)), np.full(9, want), maxulp=4)  # libmvec: within 4 ulp


def test_a_one_state_call_of_numpy_numbers_takes_the_c_path_with_the_general_paths_results(monkeypatch):
    """`f(*y)` inside scipy.integrate passes numpy float64 scalars: that call was 63x the Python-float call
    (the general path's conversions), float32, int and bool scalars and 0-d arrays alike (issue 28 item 1).
    benchmarks/one_state.py measures the speed; here: the same results, without the general path.  numpy's
    promotion picks the kernel in C as the general path does (float32 states: tests/test_float32.py)."""
    from fractions import Fraction

    import numpy as np
    import sympy as sp

    import symcompile.function.compiled as fn

    x, y, z = sp.symbols("x y z")
    exprs = [sp.sin(x) * y + z, sp.Matrix([[x * y, z], [y / z, sp.exp(-x)]])]
    states = [(np.float64(0.3), np.float64(-1.25), np.float64(2.0)), (np.float32(0.3), np.int64(-2), np.int32(3)),
              (np.array(0.3), np.array(-1.25), np.array(2)), (np.bool_(True), 0.5, 7), (True, 2, -1.5)]
    for values in states:
        fresh = symcompile.compile([x, y, z], exprs)  # numpy numbers in the very first call, too
        want = fresh(*(np.asarray(v, dtype=np.float64).reshape(1) for v in values))  # the general path
        general = fn.prepare
        monkeypatch.setattr(fn, "prepare", lambda *a: pytest.fail("the one-state call took the general path"))
        got = fresh(*values)
        monkeypatch.setattr(fn, "prepare", general)
        assert type(got) is list and type(got[0]) is np.float64 and got[1].shape == (2, 2)  # lambdify's list
        assert got[0] == want[0][0] and np.array_equal(got[1], want[1][0]), values
    f = symcompile.compile([x, y, z], exprs)
    f(0.1, 0.2, 0.3)
    one = f(0.1, 0.2, np.complex128(1j))  # a complex number takes the general path: complex128 results
    assert isinstance(one[0], np.complex128) and one[0] == np.sin(0.1) * 0.2 + 1j
    for bad, message in [(np.ma.masked_array(1.0), "masked array"), (Fraction(1, 3), "must be a real number"),
                         (10**400, "the integer 1000.* lies beyond float64's range")]:
        with pytest.raises(ValueError, match=f"^z: .*{message}"):
            f(0.1, 0.2, bad)


def test_arguments_python_ints_in_range_dimensions_and_threads(monkeypatch):
    """Python ints 2**64 … were refused as 'not within float64's range'; 33-dimensional arrays raised
    numpy's RuntimeError; threads=10**6 started 255 helper threads on two cores (issue 28 item 18)."""
    import numpy as np
    import sympy as sp

    from symcompile.runtime import calls, pool

    x, y = sp.symbols("x y")
    f = symcompile.compile([x, y], x * y)
    for big in (2**64, 2**70, 10**308, -(2**63) - 1):
        assert np.array_equal(f(big, np.ones(3)), np.full(3, float(big))) and f(big, 1.0) == float(big)
    with pytest.raises(ValueError, match=r"^x: the integer 1000.* lies beyond float64's range"):
        f(10**400, np.ones(3))
    with pytest.raises(ValueError, match="^x: has 33 dimensions; at most 32 are supported"):
        f(np.zeros((1,) * 33), 1.0)
    assert f(np.zeros((1,) * 32), 1.0).shape == (1,) * 32
    assert calls.check_threads(10**6) == calls.available_cores() == calls.check_threads(None)
    if pool.available():
        f(np.ones((400, 400)), 2.0, threads=10**6)
        assert len(pool.module().helper_ids()) <= max(calls.available_cores() - 1, 1)


_INHERITED: list = []  # set before the fork: the child finds the parent's very object, lock and all


def _first_call_in_child() -> float:
    return float(_INHERITED[0](0.5, 2.0))


def test_a_child_forked_while_another_thread_builds_a_function_does_not_hang():
    """A fork while another thread was inside a function's first call (holding its lock) left a child that
    blocked forever on that lock (issue 28 item 15); the store's and the builder's locks likewise."""
    import multiprocessing
    import time

    import sympy as sp

    from symcompile.jit import build, store

    x, y = sp.symbols("x y")
    f = symcompile.compile([x, y], sp.sin(x) * y + x**3 + time.time_ns())  # no cache holds it: the child builds
    _INHERITED[:] = [f]
    with f._lock, store._memo_lock, build._lock:  # as that thread would hold them at the moment of the fork
        with multiprocessing.get_context("fork").Pool(1) as workers:
            got = workers.apply_async(_first_call_in_child).get(timeout=120)
    assert got == float(f(0.5, 2.0))


def test_special_values_follow_mpmath_where_scipy_differs_and_the_docs_say_so():
    """loggamma(5e-324) and gamma(-171.5): symcompile agrees with mpmath, scipy does not; the contract
    "as numpy/scipy give them" must say where and why it differs (issue 28 item 21)."""
    from pathlib import Path

    import mpmath
    import sympy as sp

    x = sp.Symbol("x")
    with mpmath.workdps(50):  # not mp.dps = 50: later tests (sympy's own, in the parity harness) assume 15
        for function, at, reference in ((sp.loggamma, 5e-324, mpmath.loggamma), (sp.gamma, -171.5, mpmath.gamma)):
            assert symcompile.compile([x], function(x))(at) == float(reference(mpmath.mpf(at)))
    page = (Path(__file__).resolve().parents[1] / "docs" / "compile.md").read_text()
    assert "`loggamma(5e-324)` is 744.44 and `gamma(−171.5)` is" in page and "scipy.special.gammaln" in page


def test_an_output_does_not_change_with_the_other_outputs_beside_it():
    """compile([x], x**-2)(1e155) is 1e-310, as numpy's; beside x**2, joint cse made it 1/(x*x), 0.0
    (issue 28 item 13: 158 points over 25 pairs).  Sharing may save work, not change a rounding."""
    import numpy as np
    import sympy as sp

    x, y = sp.symbols("x y")
    pairs = [(x**2, x**-2), (x**3, x**-3), ((x + y) ** 2, (x + y) ** -2), (x**2.0, x**-2.0), (x**5, x**-5),
             (sp.sqrt(x), 1 / sp.sqrt(x)), ((x * y) ** 4, (x * y) ** -4), (x**2 + y, y / x**2)]
    points = np.array([1e-160, 1e-120, 1e-60, 1e-3, 0.7, 3.0, 1e60, 1e103, 1e155, 1e200])
    for shared, alone in pairs:
        together = symcompile.compile([x, y], [shared, alone])
        single = symcompile.compile([x, y], alone)
        got, want = together(points, 0.5)[1], single(points, 0.5)
        assert np.array_equal(got.view(np.uint64), want.view(np.uint64)), (shared, alone)
        assert all(together(float(p), 0.5)[1] == single(float(p), 0.5) or np.isnan(single(float(p), 0.5))
                   for p in points)


def test_division_is_ieee_division_numpys_bits():
    """x/y was x·(1/y): 0.9999999999999999 at x = y = 49 (so floor(x/y), x/y >= 1 and Eq(x/y, 1) were wrong),
    NaN at 0/5e-324, inf at 1e-300/1e-310; x/7 differed from numpy's bits for 722 of x = 1…1999 (item 12)."""
    import numpy as np
    import sympy as sp

    x, y = sp.symbols("x y")
    f = symcompile.compile([x, y], [x / y, sp.floor(x / y), x / y >= 1, sp.Eq(x / y, 1)])
    assert f(49.0, 49.0) == [1.0, 1.0, True, True]
    for a, b in ((0.0, 5e-324), (1e-300, 1e-310), (1.0, 3.0), (-7.5, 1e-320)):
        with np.errstate(over="ignore"):  # -7.5/1e-320 overflows to -inf, as IEEE division does
            want = np.divide(a, b)
        assert f(a, b)[0] == want and f(np.full(5, a), b)[0][0] == want
    xs = np.arange(1.0, 2000.0)
    for q in (3, 7, 10, 1000):
        assert np.array_equal(symcompile.compile([x], x / q)(xs), xs / q), q
    assert np.array_equal(symcompile.compile([x], 3 * x / 7)(xs), 3 * xs / 7)
    rng = np.random.default_rng(5)
    a, b = rng.uniform(-1e3, 1e3, 4099), rng.uniform(-1e3, 1e3, 4099)  # a vector tail too
    for expr, want in (((x + 1) / (y - 2), (a + 1) / (b - 2)), (x * y / (x + y), a * b / (a + b)),
                       (1 / y, 1 / b), (x / (y * y), a / (b * b))):
        assert np.array_equal(symcompile.compile([x, y], expr)(a, b), want), expr


def test_print_census_shows_each_outputs_figures():
    """The README promised per-output figures; print(f.census) showed totals only (issue 28 item 8)."""
    import sympy as sp

    x, y = sp.symbols("x y")
    f = symcompile.compile([x, y], [sp.sin(x * y) + sp.cos(x * y), (x * y) ** 3, x + y])
    c = f.census
    lines = str(c).splitlines()
    assert lines[0].startswith("3 outputs: ") and len(lines) == 4
    for k in range(3):
        assert lines[k + 1] == f"  output {k}: {c.tree_ops[k]} ops as a tree, {c.dag_ops[k]} after cse (its own DAG)"
    assert c.dag_ops[0] < c.tree_ops[0]  # sin and cos share x*y
    many = symcompile.compile([x], [x**k for k in range(2, 40)]).census
    assert str(many).splitlines()[-1] == "  … 26 more outputs (Census.tree_ops, Census.dag_ops)"


def test_a_bare_symbol_is_one_argument_as_lambdify_takes_it():
    """lambdify(x, expr) is the commonest call in SymPy's own lambdify tests (436 of their 913 cases); compile()
    refused a bare Symbol as args (issue 24, calling conventions)."""
    import numpy as np
    import sympy as sp

    x = sp.Symbol("x")
    d = sp.Dummy("d")
    for arg, expr in ((x, sp.sin(x) * x), (d, sp.exp(-d**2)), (x, [x, x**2])):
        f, reference = symcompile.compile(arg, expr), sp.lambdify(arg, expr, "numpy")
        values = np.linspace(-2.0, 2.0, 9)
        for got, want in zip(np.atleast_1d(f(values)) if not isinstance(expr, list) else f(values),
                             np.atleast_1d(reference(values)) if not isinstance(expr, list) else reference(values)):
            np.testing.assert_allclose(got, want, rtol=1e-15)
        assert f.args == (arg,)
    value, jac = symcompile.compile(x, x**3, wrt=x)(2.0)
    assert value == 8.0 and jac.tolist() == [12.0]
    assert symcompile.compile("x", "x**2 + 1")(3.0) == 10.0  # strings, sympified as lambdify takes them
    with pytest.raises(ValueError, match="^args: must be a sympy Symbol or a sequence of them, got int"):
        symcompile.compile(3, x)

"""Complex numbers through compile(): arithmetic in real lanes, functions through numpy's and scipy's own
complex loops, complex128 results — against lambdify on the same values (docs/compile.md, "Complex numbers")."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from symcompile import CompileError, compile

x, y = sp.symbols("x y")
RTOL = 1e-12


def _close(ours: np.ndarray, theirs: np.ndarray) -> None:
    """Same dtype kind and shape; values to RTOL of their magnitude; NaN where NaN, inf where inf."""
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    assert ours.dtype.kind == theirs.dtype.kind, (ours.dtype, theirs.dtype)
    assert ours.shape == theirs.shape, (ours.shape, theirs.shape)
    finite = np.isfinite(theirs)
    np.testing.assert_array_equal(np.isfinite(ours), finite)
    np.testing.assert_array_equal(ours[~finite], theirs[~finite])  # the same infinities and NaNs
    assert np.all(np.abs(ours[finite] - theirs[finite]) <= RTOL * np.abs(theirs[finite]) + 1e-300)


def _points(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-3, 3, n) + 1j * rng.uniform(-2, 2, n)


ARITHMETIC = [x * y, x / y, x + 2 * y - 1, x**2, x**3, x**-2, x**7 / y, 1 / (x + y), sp.I * x - y / 3,
              (x + sp.I) * (y - 2 * sp.I), sp.conjugate(x) * y, x**y, sp.sqrt(x) + y**0.5]
FUNCTIONS = [sp.exp(x), sp.log(x), sp.sin(x), sp.cos(x), sp.tan(x), sp.sinh(x), sp.cosh(x), sp.tanh(x),
             sp.asin(x), sp.acos(x), sp.atan(x), sp.asinh(x), sp.acosh(x), sp.atanh(x), sp.exp(sp.I * x) * y]
PARTS = [sp.re(x), sp.im(x), sp.Abs(x), sp.arg(x), sp.re(x * y) + sp.im(y)]  # real results of complex values


@pytest.mark.parametrize("exprs", [ARITHMETIC, FUNCTIONS, PARTS], ids=["arithmetic", "functions", "parts"])
def test_complex_arrays_agree_with_lambdify(exprs):
    ours, theirs = compile([x, y], exprs), sp.lambdify([x, y], exprs)
    a, b = _points(37, 1), _points(37, 2)  # 37: the SIMD loop's partial block too
    for values in [(a, b), (a, 0.75), (a[:, None], b[None, :5]), (1.5 - 0.5j, b), (1 + 2j, -0.5 + 0.25j)]:
        for got, want in zip(ours(*values), theirs(*values)):
            _close(got, np.broadcast_to(want, np.broadcast_shapes(*(np.shape(v) for v in values))))


def test_real_values_into_expressions_with_i_give_complex128():
    f = compile([x, y], [x + sp.I * y, sp.exp(sp.I * x), sp.re(sp.exp(sp.I * x)), x * y])
    v = np.linspace(-2, 2, 9)
    got, want = f(v, 0.5), sp.lambdify([x, y], [x + sp.I * y, sp.exp(sp.I * x), sp.re(sp.exp(sp.I * x)), x * y])(v, 0.5)
    assert [g.dtype for g in got] == [np.complex128, np.complex128, np.float64, np.float64]
    for g, w in zip(got, want):
        _close(g, np.broadcast_to(w, v.shape))
    one = f(0.25, 0.5)  # one state: numpy scalars, complex where the value is
    assert isinstance(one[0], np.complex128) and one[0] == 0.25 + 0.5j and isinstance(one[3], np.float64)


def test_special_values_are_numpys_own():
    """The transcendentals run numpy's complex loops: infinities, NaNs, signed zeros and branch cuts as numpy."""
    edge = np.array([0, -0.0, np.inf, -np.inf, np.nan, 1j * np.inf, -1 + 0j, -1 - 0j, complex(-2, -0.0),
                     complex(np.inf, np.nan), complex(0, np.nan), 1e308 + 1e308j], dtype=complex)
    exprs = [sp.exp(x), sp.log(x), sp.sqrt(x), sp.asin(x), sp.atanh(x), sp.cosh(x)]
    with np.errstate(all="ignore"):
        want = sp.lambdify(x, exprs)(edge)
    for got, w in zip(compile(x, exprs)(edge), want):
        np.testing.assert_array_equal(got.view(np.float64), w.view(np.float64))  # bit for bit, parts and all


def test_special_functions_of_complex_arguments_are_scipys():
    scipy_special = pytest.importorskip("scipy.special")
    z = _points(23, 3)
    n = sp.Symbol("n")  # a symbolic degree: legendre(3, x) would be SymPy's explicit polynomial
    exprs = [sp.erf(x), sp.erfc(x), sp.gamma(x), sp.Ei(x), sp.Si(x), sp.Ci(x), sp.besselj(1.5, x),
             sp.besselk(0.5, x), sp.legendre(n, x), sp.jacobi(n - 1, 0.5, 1.5, x)]
    got = compile([x, n], exprs)(z, 3.0)
    want = [scipy_special.erf(z), scipy_special.erfc(z), scipy_special.gamma(z), scipy_special.expi(z),
            scipy_special.sici(z)[0], scipy_special.sici(z)[1], scipy_special.jv(1.5, z), scipy_special.kv(0.5, z),
            scipy_special.eval_legendre(3, z), scipy_special.eval_jacobi(2, 0.5, 1.5, z)]
    for g, w in zip(got, want):
        np.testing.assert_array_equal(g, w)  # the same loop on the same values: the same bits


def test_lambertw_is_complex_of_real_arguments_as_scipys():
    scipy_special = pytest.importorskip("scipy.special")
    k = sp.Symbol("k")
    v = np.array([1.0, -0.2, 0.0, -1 / np.e, 2.5, 10.0, -1.0, np.inf, np.nan])
    with np.errstate(all="ignore"):
        want = [scipy_special.lambertw(v), scipy_special.lambertw(v, -1), scipy_special.lambertw(v + 1j, 1)]
    got = compile([x, k], [sp.LambertW(x), sp.LambertW(x, -1), sp.LambertW(x + sp.I, k)])(v, 1.0)
    for g, w in zip(got, want):
        assert g.dtype == np.complex128
        np.testing.assert_array_equal(g.view(np.float64), w.view(np.float64))  # scipy's loop: its bits


def test_out_takes_complex128_arrays_and_names_a_wrong_one():
    f = compile([x, y], [x * y, sp.Abs(x)])
    a, b = _points(8, 4), _points(8, 5)
    out = [np.empty(8, np.complex128), np.empty(8)]
    assert f(a, b, out=out) is out
    _close(out[0], a * b)
    _close(out[1], np.abs(a))
    with pytest.raises(ValueError, match=r"out: array 0 must be a writable C-contiguous complex128 array of shape "
                                         r"\(8,\) \(that output is complex\)"):
        f(a, b, out=[np.empty(8), np.empty(8)])


def test_what_has_no_complex_form_is_refused_by_name():
    with pytest.raises(ValueError, match=r"an ordering \(<, <=, >, >=\) of a complex value has no complex form"):
        compile([x, y], sp.Piecewise((x, x > y), (y, True)))(1j, 2.0)
    with pytest.raises(ValueError, match="floor of a complex value has no complex form"):
        compile(x, sp.floor(x))(np.array([1j]))
    with pytest.raises(CompileError, match="wrt: derivatives of complex values"):
        compile([x], sp.I * x, wrt=[x])
    with pytest.raises(ValueError, match="arguments: complex values have no derivatives here"):
        compile([x], x**2, wrt=[x])(np.array([1j]))
    da = pytest.importorskip("dask.array")
    with pytest.raises(ValueError, match="arguments: complex values are not taken with dask arrays yet"):
        compile([x], x**2)(da.ones(4, dtype=complex))


def test_a_real_function_links_no_complex_loop():
    f = compile([x, y], sp.exp(x) * y)
    assert "cx_" not in f.c_source and "symc_scipy_set" not in f.c_source
    g = compile([x], sp.exp(x))
    assert "cx_" not in g.source() and "symc_cx_np_exp_loop" in g.source(mask=(True,))


# --- random complex expressions against lambdify (and, where they differ, SymPy at 50 digits) ------------------
hypothesis = pytest.importorskip("hypothesis")
st = hypothesis.strategies
_LEAVES = st.sampled_from([x, y, x, y, sp.I, sp.Integer(2), sp.Rational(-1, 3), sp.Float(0.75), 1 + 2 * sp.I])
_UNARY = [sp.exp, sp.sin, sp.cos, sp.conjugate, lambda u: sp.sqrt(u + 3), lambda u: sp.log(u + 4), sp.re, sp.im,
          sp.Abs, lambda u: u**2, lambda u: u**3, lambda u: 1 / (u + 5), lambda u: sp.atan(u / 8), sp.tanh]
_BINARY = [lambda a, b: a + b, lambda a, b: a - b, lambda a, b: a * b, lambda a, b: a / (b + 6),
           lambda a, b: sp.I * a - b, lambda a, b: (a + 2)**sp.Rational(1, 2) * b]


@st.composite
def _expressions(draw, depth: int = 3) -> sp.Basic:
    if depth == 0 or draw(st.integers(0, 3)) == 0:
        return draw(_LEAVES)
    if draw(st.booleans()):
        return draw(st.sampled_from(_UNARY))(draw(_expressions(depth - 1)))
    return draw(st.sampled_from(_BINARY))(draw(_expressions(depth - 1)), draw(_expressions(depth - 1)))


@hypothesis.settings(max_examples=8, deadline=None, derandomize=True,
                     suppress_health_check=[hypothesis.HealthCheck.too_slow])
@hypothesis.given(st.lists(_expressions(), min_size=3, max_size=5))
def test_random_complex_expressions_agree_with_lambdify(exprs):
    a, b = _points(11, 7) / 2, _points(11, 8) / 2
    ours = compile([x, y], exprs)(a, b)
    with np.errstate(all="ignore"):
        theirs = sp.lambdify([x, y], exprs)(a, b)
    for expr, got, want in zip(exprs, ours, theirs):
        want = np.broadcast_to(np.asarray(want), got.shape)
        assert got.dtype.kind == want.dtype.kind or not np.iscomplexobj(want), (expr, got.dtype, want.dtype)
        off = np.abs(got - want) > RTOL * np.maximum(np.abs(want), 1e-300)
        for n in np.flatnonzero(off):  # a difference must be lambdify's rounding, not ours: SymPy at 50 digits
            truth = complex(expr.subs({x: sp.Float(a[n].real, 30) + sp.I * sp.Float(a[n].imag, 30),
                                       y: sp.Float(b[n].real, 30) + sp.I * sp.Float(b[n].imag, 30)}).evalf(50))
            assert abs(got[n] - truth) <= max(abs(want[n] - truth), RTOL * abs(truth)) * 1.01, (expr, a[n], b[n])

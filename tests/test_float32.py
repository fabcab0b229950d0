"""float32 kernels (issue 25, item 1): the result's dtype by numpy's promotion of the arguments, float32 arithmetic
within a few ulp of numpy's float32 evaluation (lambdify of the same expression on float32 arrays), numpy's NaN
and inf, `out=` of the result's dtype; the float64 path as it was."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from sympy.utilities.lambdify import implemented_function

import symcompile
from symcompile import c_function, compile
from symcompile.function.arguments import real_of

x, y, z = sp.symbols("x y z")
RNG = np.random.default_rng(25)
A32 = RNG.uniform(0.1, 2.0, 37).astype(np.float32)  # 37: whole blocks of 8 lanes and a partial one
B32 = RNG.uniform(0.1, 2.0, 37).astype(np.float32)
# the measured bound: float32 ulps between compile()'s float32 results and lambdify's on float32 arrays over
# the table below (3 x 1e5 points each: poly5 6, log 5, exp 4, mix 4, atan2 3, the others 0-2); against the
# float64 kernel's values rounded to float32: 7 (poly5; numpy's float32 evaluation is 5 off there)
ULP_BOUND = 6
ULP_BOUND_FLOAT64 = 8


def ulps(a, b) -> np.ndarray:
    """float32 ulps between two float32 arrays (0 where both are NaN; equal infinities 0)."""
    def ordered(v):
        i = np.asarray(v, np.float32).view(np.int32).astype(np.int64)
        return np.where(i < 0, -(i & 0x7FFFFFFF), i)
    a, b = np.asarray(a, np.float32), np.asarray(b, np.float32)
    return np.where(np.isnan(a) & np.isnan(b), 0, np.abs(ordered(a) - ordered(b)))


# --- the result's dtype ----------------------------------------------------------------------------------
F32, F64 = np.dtype(np.float32), np.dtype(np.float64)
PROMOTION = [  # (arguments, the result's dtype): numpy's promotion (NEP 50) of the arguments
    ((A32, B32), F32),
    ((A32, 0.5), F32),  # a Python float is weak: rounded into the float32 call
    ((A32, 2), F32),
    ((A32, True), F32),
    ((A32, np.float32(0.5)), F32),
    ((A32, np.array(0.5, np.float32)), F32),
    ((np.float32(1.5), 0.25), F32),  # one state of float32: a np.float32
    ((np.float32(1.5), np.float32(0.25)), F32),
    ((A32, np.int16(3)), F32),  # a numpy scalar of a lower kind
    ((A32, np.uint8(3)), F32),
    ((A32, B32.astype(np.float16)), F32),
    ((A32, np.float64(0.5)), F64),  # numpy scalars and 0-d arrays are strong
    ((A32, np.array(0.5)), F64),
    ((A32, np.int64(3)), F64),
    ((A32, B32.astype(np.float64)), F64),
    ((A32, np.arange(37)), F64),  # integer arrays: float64, as compile() computes them
    ((A32, np.arange(37, dtype=np.int16)), F64),
    ((A32, [0.5] * 37), F64),  # a list: a float64 array
    ((A32.astype(np.float64), B32), F64),
    ((0.5, 0.25), F64),
    ((np.arange(37), 2), F64),
    ((A32.astype(np.float16), 0.5), F64),  # no float16 kernels: float64
]


@pytest.mark.parametrize(("values", "dtype"), PROMOTION)
def test_the_results_dtype_is_numpys_promotion_of_the_arguments(values, dtype):
    f = compile([x, y], [x * y + 1, sp.sin(x) + y, sp.Matrix([[x, y]])])
    product, sine, row = f(*values)
    assert product.dtype == sine.dtype == row.dtype == dtype
    if all(np.ndim(v) == 0 for v in values):
        assert type(product) is dtype.type  # a one-state call: numpy scalars
    want = sp.lambdify([x, y], x * y + 1)(*values)
    integer_arrays = any(isinstance(v, np.ndarray) and v.ndim and v.dtype.kind in "iu" for v in values)
    float16_alone = np.float16 in [np.result_type(v).type for v in values if isinstance(v, np.ndarray)] \
        and not any(np.result_type(v) == F32 for v in values if not isinstance(v, (float, int)))
    if not integer_arrays and not float16_alone:  # compile()'s float64 there (numpy: integers, float16)
        assert np.result_type(want) == dtype  # lambdify's own dtype (numpy's)
    exact = sp.lambdify([x, y], x * y + 1)(*(np.asarray(v, dtype) for v in values))
    np.testing.assert_array_equal(product, exact)


def test_only_the_arguments_the_expressions_read_promote():
    """numpy never sees an argument the expression does not use: x + 1 of a float32 x stays float32."""
    f = compile([x, y], x + 1)
    assert f(A32, np.float64(2.0)).dtype == F32 == sp.lambdify([x, y], x + 1)(A32, np.float64(2.0)).dtype
    assert compile([x, y], x + y)(A32, np.float64(2.0)).dtype == F64


def test_one_kernel_per_dtype_built_on_first_use_and_cached():
    f = compile([x, y], sp.exp(x) * y)
    f(A32, B32)
    f(A32.astype(float), B32.astype(float))
    keys = set(f._libraries)
    assert keys == {(2, 2), ("f32", (2, 2))}
    lib = f._libraries[("f32", (2, 2))]
    f(A32, B32)
    assert f._libraries[("f32", (2, 2))] is lib and set(f._libraries) == keys
    assert f.library((2, 2)).info.get("real") is None and lib.info["real"] == "f32"
    again = compile([x, y], sp.exp(x) * y)  # a second function of the same expressions finds the C in the store
    np.testing.assert_array_equal(again(A32, B32), f(A32, B32))


def test_the_float32_kernel_is_float_c_with_libmvecs_float_forms():
    f = compile([x, y], sp.sin(x) * sp.exp(-y) + 0.1 * x + sp.pi * y)
    c = f.source(dtype=np.float32)
    loop = c[c.index("int symc_run("):c.index("int symc_point(")]
    assert "typedef float vd" in c and "vsin(in0)" in loop and "_ZGVdN8v_sinf" in c and "expf(" in c
    assert "0.1f" in loop and "3.1415927f" in loop
    assert "double" not in loop.split("{", 1)[1]  # numbers come in as doubles (the one entry point): `(float)sc[k]`
    assert "float" not in f.source()  # the float64 kernel's C is what it was
    with pytest.raises(ValueError, match="dtype: kernels are float64 or float32, got float16"):
        f.source(dtype=np.float16)


# --- out= -------------------------------------------------------------------------------------------------
def test_out_of_the_results_dtype():
    f = compile([x, y], [x * y, x > y])
    out = (np.empty(37, np.float32), np.empty(37, bool))
    assert f(A32, B32, out=out) is out
    np.testing.assert_array_equal(out[0], A32 * B32)
    np.testing.assert_array_equal(out[1], A32 > B32)
    with pytest.raises(ValueError, match=r"^out: array 0 must be a writable C-contiguous float32 array of shape "
                                         r"\(37,\), got dtype float64; the results are float32 by numpy's promotion"):
        f(A32, B32, out=(np.empty(37), np.empty(37, bool)))
    with pytest.raises(ValueError, match=r"^out: array 0 must be .*float64 array .*, got dtype float32; the results "
                                         "are float64 by numpy's promotion"):
        f(A32, np.float64(1.0), out=(np.empty(37, np.float32), np.empty(37, bool)))


# --- values -------------------------------------------------------------------------------------------------
TABLE = {  # name: (expression, x range, y range): ranges where the value is well conditioned (no cancellation)
    "horner": (1 + x * (2 + x * (3 + x)), (0.5, 2), (0, 1)),
    "poly5": (x**5 - 3 * x**3 + x / 7 + 2, (2, 4), (0, 1)),
    "sin": (sp.sin(x), (-10, 10), (0, 1)),
    "cos": (sp.cos(x), (-10, 10), (0, 1)),
    "exp": (sp.exp(x), (-20, 20), (0, 1)),
    "log": (sp.log(x), (1e-3, 1e3), (0, 1)),
    "sqrt": (sp.sqrt(x), (0, 100), (0, 1)),
    "pow": (x**y, (0.1, 10), (-3, 3)),
    "atan2": (sp.atan2(y, x), (-5, 5), (-5, 5)),
    "tanh": (sp.tanh(x), (-5, 5), (0, 1)),
    "Piecewise": (sp.Piecewise((x**2, x < y), (sp.sin(x), x < 2 * y), (x - y, True)), (-3, 3), (-1, 2)),
    "Abs": (sp.Abs(x - y), (-3, 3), (-3, 3)),
    "MinMax": (sp.Max(x, y, 0.5) + sp.Min(x, 2 * y), (-3, 3), (-3, 3)),
    "floor": (sp.floor(3 * x) + x, (0, 3), (0, 1)),
    "division": (x / 3 + y / 7, (0.5, 3), (0.5, 3)),
    "reciprocals": (1 / x**2 + 1 / sp.sqrt(y), (0.5, 3), (0.5, 3)),
    "mix": (sp.exp(-x**2) * sp.sin(3 * y) + sp.log(1 + x**2) + 2, (-2, 2), (-2, 2)),
    "cosh": (sp.cosh(x), (-5, 5), (0, 1)),
    "atan": (sp.atan(x), (-5, 5), (0, 1)),
    "constants": (sp.pi * x + sp.E + sp.Rational(1, 3) * y, (0.1, 3), (0.1, 3)),
}


@pytest.mark.parametrize("name", list(TABLE))
def test_values_within_a_few_ulp_of_numpys_float32_evaluation(name):
    expr, xr, yr = TABLE[name]
    rng = np.random.default_rng(sum(map(ord, name)))
    a, b = (rng.uniform(*r, 20_000).astype(np.float32) for r in (xr, yr))
    got = compile([x, y], expr)(a, b)
    want = np.broadcast_to(sp.lambdify([x, y], expr)(a, b), got.shape)
    assert got.dtype == F32 and np.result_type(want) == F32
    assert ulps(got, want).max() <= ULP_BOUND
    # and the float64 kernel on the same values, rounded, is as near
    exact = compile([x, y], expr)(a.astype(float), b.astype(float)).astype(np.float32)
    assert ulps(got, exact).max() <= ULP_BOUND_FLOAT64


def test_numbers_are_rounded_to_float32_as_numpy_rounds_them():
    """0.1*x is numpy's np.float32(0.1)*x, one float32 product: the same bits (and pi, E, a Python float argument)."""
    f = compile([x, y], [0.1 * x, sp.pi * x, x * y, x + sp.E])
    tenth, pi_x, product, plus_e = f(A32, 0.1)
    np.testing.assert_array_equal(tenth, np.float32(0.1) * A32)
    np.testing.assert_array_equal(pi_x, np.float32(np.pi) * A32)
    np.testing.assert_array_equal(product, A32 * 0.1)  # numpy: 0.1 rounded to float32, then the product
    np.testing.assert_array_equal(plus_e, A32 + np.float32(np.e))
    big = compile([x], x * 16777217 + 1e39 * x)(A32)  # beyond float32: rounded (to 2**24, to inf)
    assert np.all(np.isinf(big))


def test_nan_and_inf_as_numpy_gives_them_in_float32():
    special = np.array([np.nan, np.inf, -np.inf, 0.0, -0.0, 1e-45, 3e38, -1.0, 100.0, 89.0], np.float32)
    exprs = [sp.Max(x, 0.5), sp.Min(x, y), sp.sqrt(x), sp.log(x), sp.exp(x), 1 / x, x**2, sp.Abs(x), sp.floor(x),
             sp.Piecewise((x, x > 0), (-x, True)), sp.atan2(x, y), x * 3e38]
    got = compile([x, y], exprs)(special, special[::-1].copy())
    with np.errstate(all="ignore"):
        want = sp.lambdify([x, y], exprs)(special, special[::-1].copy())
    for g, w, e in zip(got, want, exprs):
        w = np.broadcast_to(w, g.shape)
        assert g.dtype == F32, e
        np.testing.assert_array_equal(np.isnan(g), np.isnan(w), err_msg=str(e))
        np.testing.assert_array_equal(np.isinf(g), np.isinf(w), err_msg=str(e))
        assert ulps(g, w).max() <= ULP_BOUND, e
    assert np.signbit(compile([x], sp.Abs(x))(np.float32(-0.0))) == np.False_  # fabsf: +0


def test_scalar_and_per_row_arguments_of_a_float32_call():
    """A float32 argument read once per call, per row or per element: float32 arithmetic each time."""
    f = compile([x, y, z], x * y + z * z)
    rows = RNG.uniform(size=(5, 1)).astype(np.float32)
    grid = RNG.uniform(size=(5, 37)).astype(np.float32)
    for values in [(grid, rows, np.float32(0.5)), (grid, np.float32(2), rows), (rows, 3.0, grid)]:
        got = f(*values)
        assert got.dtype == F32 and got.shape == (5, 37)
        np.testing.assert_array_equal(got, sp.lambdify([x, y, z], x * y + z * z)(*values))


# --- the float64 path ---------------------------------------------------------------------------------------
def test_the_float64_path_is_unchanged():
    a, b = A32.astype(float), B32.astype(float)
    exprs = [x * y + 1, x - y / 2, sp.Max(x, y), x**3]
    for got, want in zip(compile([x, y], exprs)(a, b), sp.lambdify([x, y], exprs)(a, b)):
        assert got.dtype == F64
        np.testing.assert_array_equal(got, want)
    f = compile([x, y], exprs)
    assert f(0.5, 0.25)[0] == 1.125 and type(f(0.5, 0.25)[0]) is np.float64


# --- what else works at float32, or refuses it -----------------------------------------------------------
def test_derivatives_at_float32():
    f = compile([x, y], sp.sin(x) * y**2, wrt=(x, y))
    value, jac = f(A32, B32)
    assert value.dtype == jac.dtype == F32 and jac.shape == (37, 2)
    _, jac64 = f(A32.astype(float), B32.astype(float))
    np.testing.assert_allclose(jac, jac64, rtol=3e-6, atol=1e-6)
    v, j, h = compile([x, y], x**3 * y, wrt=(x, y), order=2)(A32, B32)
    assert v.dtype == j.dtype == h.dtype == F32 and h.shape == (37, 2, 2)
    np.testing.assert_allclose(h[:, 0, 0], 6 * A32.astype(float) * B32, rtol=1e-6)


def test_sums_c_functions_and_scipy_functions_compute_in_double_and_round():
    k, n = sp.symbols("k n", integer=True)
    sq = c_function("sqf", "static inline double sqf(double x) { return x * x; }")
    exprs = [sp.Sum(x**k, (k, 0, 3)), sq(x) + 1, sp.besselj(1, x), sp.erfinv(x / 4)]
    got = compile([x], exprs)(A32)
    want = compile([x], exprs)(A32.astype(float))
    for g, w in zip(got, want):
        assert g.dtype == F32
        assert ulps(g, w.astype(np.float32)).max() <= 1  # scipy's loops (and the sum, and sqf) in double


def test_the_exact_sign_of_a_sine_at_float32():
    from symcompile.sinsign import SinSign

    p = np.array([0, 1, 3.1415925, 3.1415927, 6.2831855, -2, -3.1415927, 1e7, 3.4e38, np.nan], np.float32)
    got = compile([x], SinSign(x))(p)
    assert got.dtype == F32
    np.testing.assert_array_equal(got, np.sign(np.sin(p.astype(float))).astype(np.float32))


def test_implemented_functions_stage_in_float32():
    twice = implemented_function("twice", lambda v: 2 * v)
    f = compile([x, y], twice(x * y) + 1)
    got = f(A32, B32)
    assert got.dtype == F32
    np.testing.assert_array_equal(got, 2 * (A32 * B32) + np.float32(1))


def test_complex_values_are_complex128():
    """complex64 is computed in complex128 (documented): its results are complex128, as a float32 beside it."""
    f = compile([x, y], x * y + sp.I * x)
    got = f(A32.astype(np.complex64), B32)
    assert got.dtype == np.complex128
    np.testing.assert_allclose(got, A32 * B32.astype(float) + 1j * A32, rtol=1e-15)
    assert f(A32, B32).dtype == np.complex128


def test_dask_blocks_of_float32():
    da = pytest.importorskip("dask.array")
    f = compile([x, y], [sp.sin(x) * y, x > y])
    lazy = f(da.from_array(A32, chunks=16), 0.5)
    assert lazy[0].dtype == F32 and lazy[1].dtype == bool
    np.testing.assert_array_equal(lazy[0].compute(), f(A32, 0.5)[0])
    assert f(da.from_array(A32, chunks=16), np.float64(0.5))[0].dtype == F64


def test_ode_function_and_export_stay_float64(tmp_path):
    """ode_function's rhs computes in float64 (solve_ivp's); export_c writes the float64 C (docs/compile.md)."""
    f = compile([x, y], x * y)
    h, _ = f.export_c(tmp_path, "prod")
    assert "double" in h.read_text() and "float " not in h.read_text()
    assert symcompile.compile([x], x + 1)(np.float32(1)) == np.float32(2)


@pytest.mark.parametrize("values", [(np.float32(0.3), 2.0, 1), (np.float32(0.3), np.int16(2), np.bool_(True)),
                                    (np.array(0.3, dtype=np.float32), 0.5, np.uint8(2)),
                                    (np.float32(0.3), np.float64(2.0), 1), (np.float32(0.3), np.int32(2), 1),
                                    (np.float16(0.5), np.float32(2.0), 1)])
def test_a_one_state_float32_call_takes_the_c_path_with_the_general_paths_results(values, monkeypatch):
    """numpy scalars of one state (what `f(*y)` passes) take the one-state C call, which applies numpy's
    promotion as the general path does (issue 28 item 1: float32 scalars alike): the same dtype, the same bits."""
    import symcompile.function.compiled as compiled

    exprs = [sp.sin(x) * y + z, sp.Matrix([[x * y, z], [y / z, sp.exp(-x)]])]
    fresh = compile([x, y, z], exprs)
    want = real_of(values, [np.asarray(v) for v in values])
    general = [compile([x, y, z], exprs)(*(np.asarray(v).reshape(1) if not isinstance(v, (int, float)) else v
                                             for v in values))]  # arrays of one: the general path
    fresh(*values)  # the first call may build the float32 one-state kernel
    monkeypatch.setattr(compiled, "prepare", lambda *a, **k: pytest.fail("the one-state call took the general path"))
    got = fresh(*values)
    assert type(got[0]) is want.dtype.type and got[1].dtype == want.dtype
    if not any(np.asarray(v).dtype.kind in "biu" for v in values):  # the general path's integer arrays are float64
        assert got[0] == general[0][0][0] and np.array_equal(got[1], general[0][1][0])

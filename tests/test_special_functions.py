"""The functions of the one table (symcompile/mathfunctions.py) against lambdify(modules=["scipy", "numpy"]).

Each group of functions is one compiled function (one gcc build); every call runs the SIMD element loop
on rows whose length (23) is not a multiple of the vector width, and the one-state path on plain floats.
Where compile calls the same C function as lambdify (scipy.special's loops, numpy's helpers) the values
must be the same bits; elsewhere (libmvec against numpy's libm) within 1e-12 relative; NaN and ±inf alike.
"""

from __future__ import annotations

import os
import subprocess
import sys
import warnings

import numpy as np
import pytest
import sympy as sp
from sympy.codegen import cfunctions as cf
from sympy.codegen import numpy_nodes as nn
from sympy.codegen.scipy_nodes import cosm1, powm1

from symcompile import CompileError, compile

special = pytest.importorskip("scipy.special")

x, y, z, w = sp.symbols("x y z w")
RTOL = 1e-12
X = np.array([-np.inf, -7.5, -3, -2, -1.5, -1, -0.5, -1e-300, -0.0, 0.0, 1e-300, 0.25, 0.5, 0.9, 1, 1.5, 2, 3,
              7.5, 20, 100, np.inf, np.nan])  # 23 values: blocks of 4 or 8 and a partial one
ORDERS = np.array([-2.5, -2, -1, 0, 0.5, 1, 2, 3, 5.5, np.nan])[:, None]  # per row


def lambdified(args, expr):
    return sp.lambdify(args, expr, modules=["scipy", "numpy"])


def lambdified_with_elliptic(args, expr):
    """lambdify's printer leaves elliptic_k/e/f as they are: scipy's ellipk, ellipe(inc), ellipkinc (the same m)."""
    elliptic = {"elliptic_k": special.ellipk, "elliptic_f": special.ellipkinc,
                "elliptic_e": lambda *a: special.ellipe(*a) if len(a) == 1 else special.ellipeinc(*a)}
    return sp.lambdify(args, expr, modules=[elliptic, "scipy", "numpy"])


def assert_agrees(name, ours, ref, bits):
    ours, ref = np.broadcast_arrays(np.asarray(ours, dtype=float), np.asarray(ref, dtype=float))
    if bits:
        assert np.array_equal(ours, ref, equal_nan=True), (name, ours[ours != ref], ref[ours != ref])
        return
    assert np.array_equal(np.isnan(ours), np.isnan(ref)), (name, "NaN where the reference is not, or not where it is")
    finite = np.isfinite(ref)
    assert np.array_equal(ours[~finite & ~np.isnan(ref)], ref[~finite & ~np.isnan(ref)]), (name, "±inf")
    scale = np.where(ref[finite] == 0, 1.0, np.abs(ref[finite]))
    worst = np.max(np.abs(ours[finite] - ref[finite]) / scale, initial=0.0)
    assert worst <= RTOL, (name, worst)


def evaluate(reference, *values):
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return reference(*values)


# name: (expression, reference — None for lambdify's — and whether the values must be the same bits)
ONE = {
    "airyai": (sp.airyai(x), None, True), "airyaiprime": (sp.airyaiprime(x), None, True),
    "airybi": (sp.airybi(x), None, True), "airybiprime": (sp.airybiprime(x), None, True),
    "Ei": (sp.Ei(x), None, True), "Si": (sp.Si(x), None, True), "Ci": (sp.Ci(x), None, True),
    "Shi": (sp.Shi(x), lambda v: special.shichi(v)[0], True), "Chi": (sp.Chi(x), lambda v: special.shichi(v)[1], True),
    "fresnels": (sp.fresnels(x), None, True), "fresnelc": (sp.fresnelc(x), None, True),
    "erfinv": (sp.erfinv(x / 8), None, True), "erfcinv": (sp.erfcinv(x / 8 + 1), None, True),
    "erfi": (sp.erfi(x), None, True), "digamma": (sp.digamma(x), None, True), "zeta": (sp.zeta(x), None, True),
    "factorial": (sp.factorial(x), None, True), "harmonic": (sp.harmonic(x), None, True),
    "cosm1": (cosm1(x), None, True), "elliptic_k": (sp.elliptic_k(x), special.ellipk, True),
    "elliptic_e": (sp.elliptic_e(x), special.ellipe, True), "sinc": (sp.sinc(x), None, True),
    "expm1": (cf.expm1(x), None, False), "log1p": (cf.log1p(x), None, False), "exp2": (cf.exp2(x), None, False),
    "log2": (cf.log2(x), None, False), "log10": (cf.log10(x), None, False), "Cbrt": (cf.Cbrt(x), np.cbrt, False),
    "Sqrt": (cf.Sqrt(x), None, True),
}

TWO = {
    "besselj": (sp.besselj(y, x), None, True), "bessely": (sp.bessely(y, x), None, True),
    "besseli": (sp.besseli(y, x), None, True), "besselk": (sp.besselk(y, x), None, True),
    "jn": (sp.jn(y, x), None, True), "yn": (sp.yn(y, x), None, True),
    "polygamma": (sp.polygamma(y, x), None, True), "zeta2": (sp.zeta(y, x), None, True),
    "beta": (sp.beta(y, x), None, True), "uppergamma": (sp.uppergamma(y, x), None, True),
    "lowergamma": (sp.lowergamma(y, x), None, True), "RisingFactorial": (sp.RisingFactorial(x, y), None, True),
    "FallingFactorial": (sp.FallingFactorial(x, y), None, True), "legendre": (sp.legendre(y, x), None, True),
    "chebyshevt": (sp.chebyshevt(y, x), None, True), "chebyshevu": (sp.chebyshevu(y, x), None, True),
    # scipy's eval_hermite has an integer loop only (lambdify raises TypeError on a float degree)
    "hermite": (sp.hermite(y, x), lambda a, b: np.where(np.floor(b) == b, special.eval_hermite(
        np.where(np.floor(b) == b, b, 0).astype(int), a), np.nan), True),
    "laguerre": (sp.laguerre(y, x), None, True), "powm1": (powm1(x, y), None, True),
    "harmonic2": (sp.harmonic(x, y), None, True), "elliptic_f": (sp.elliptic_f(x, y), special.ellipkinc, True),
    "elliptic_e2": (sp.elliptic_e(x, y), special.ellipeinc, True),
    "hypot": (cf.hypot(x, y), None, True), "Mod": (sp.Mod(x, y), None, True),
    "logaddexp": (nn.logaddexp(x, y), None, True), "logaddexp2": (nn.logaddexp2(x, y), None, True),
    "minimum": (nn.minimum(x, y), None, True), "maximum": (nn.maximum(x, y), None, True),
    "erf2": (sp.erf2(x, y), None, False),
    "binomial": (sp.binomial(x, y), None, False), "fma": (cf.fma(x, y, x), lambda a, b: np.vectorize(
        lambda p, q: float(sp.Float(p, 60) * sp.Float(q, 60) + sp.Float(p, 60)) if np.isfinite(p * q + p)
        else p * q + p)(a, b), True),
}

MANY = {
    "assoc_laguerre": sp.assoc_laguerre(y, z, x), "gegenbauer": sp.gegenbauer(y, z, x),
    "jacobi": sp.jacobi(y, z, w, x), "assoc_legendre": sp.assoc_legendre(y, z, x),
    "betainc": sp.betainc(y, z, w, x), "betainc_regularized": sp.betainc_regularized(y, z, w, x),
}


def test_one_argument_functions_agree_with_lambdify_on_arrays_and_one_state():
    f = compile([x], [e for e, _, _ in ONE.values()])
    values = f(X)
    for (name, (expr, ref, bits)), ours in zip(ONE.items(), values):
        assert_agrees(name, ours, evaluate(ref or lambdified([x], expr), X), bits)
    for v in X[::2]:  # the one-state path: scalar C, the loops on one element
        for (name, (expr, ref, bits)), ours in zip(ONE.items(), f(float(v))):
            assert isinstance(ours, np.float64)
            assert_agrees(f"{name}({v})", ours, evaluate(ref or lambdified([x], expr), np.array([v]))[0], bits)


@pytest.mark.parametrize("orders", ["per row", "per element"])
def test_two_argument_functions_agree_with_lambdify(orders):
    f = compile([x, y], [e for e, _, _ in TWO.values()])
    xs, ys = (X[None, :], ORDERS) if orders == "per row" else np.broadcast_arrays(X[None, :], ORDERS)
    for (name, (expr, ref, bits)), ours in zip(TWO.items(), f(xs, ys)):
        assert ours.shape == (len(ORDERS), len(X))
        assert_agrees(name, ours, evaluate(ref or lambdified([x, y], expr), xs, ys), bits)


def test_three_and_four_argument_functions_agree_with_lambdify():
    f = compile([x, y, z, w], list(MANY.values()))
    ys, zs = ORDERS, np.array([-0.5, 0.5, 1.0, 2.0, 3.5])[:, None, None]
    ws = np.array([0.3, 1.0, 2.5])[:, None, None, None]
    for xs in (X, np.linspace(0, 1, 23)):  # everywhere, and the incomplete beta function's interval
        for (name, expr), ours in zip(MANY.items(), f(xs, ys, zs, ws)):
            assert_agrees(name, ours, evaluate(lambdified([x, y, z, w], expr), xs, ys, zs, ws), True)


def test_spherical_bessel_order_is_cast_and_reflected_as_scipy_does():
    """scipy's spherical_jn casts the order to a long and reflects z < 0 with the sign of the order as
    given: jn(0.5, -7.5) is −j0(7.5), not j0(−7.5)."""
    f = compile([y, x], sp.jn(y, x))
    assert f(0.5, -7.5) == special.spherical_jn(0.5, -7.5) == -special.spherical_jn(0, 7.5)
    assert np.isnan(f(-1.0, 2.0)) and np.isnan(f(np.nan, 2.0))


# --- derivatives --------------------------------------------------------------------------------------------
DERIVED = [sp.besselj(2, x) * sp.bessely(1.5, x), sp.gamma(x), sp.loggamma(x), sp.erfinv(x / 4), sp.polygamma(1, x),
           sp.elliptic_k(x / 4), sp.jn(2, x), sp.Ei(x) + sp.Si(x), sp.zeta(3, x), sp.airyai(x), sp.legendre(3.5, x),
           sp.sinc(x), sp.Mod(x, 1.5), nn.logaddexp(x, 2 * x), cf.expm1(x), sp.uppergamma(2.5, x)]


def test_derivatives_agree_with_lambdify_of_sympy_diff():
    xs = np.array([0.3, 0.7, 1.1, 1.9, 2.6, 3.3, 0.45])  # away from the poles and the jumps
    f = compile([x], DERIVED, wrt=[x])
    values, jacs = f(xs)
    for expr, value, jac in zip(DERIVED, values, jacs):
        assert_agrees(str(expr), value, evaluate(lambdified_with_elliptic([x], expr), xs), False)
        d = sp.diff(expr, x)
        if expr.has(sp.jn, sp.Mod):  # sympy's diff of jn is the other recurrence; of Mod, a Derivative
            d = {sp.jn(2, x): sp.jn(1, x) - 3 * sp.jn(2, x) / x, sp.Mod(x, 1.5): sp.S.One}[expr]
        ref = evaluate(lambdified_with_elliptic([x], d), xs)
        np.testing.assert_allclose(jac[:, 0], ref, rtol=1e-9, err_msg=str(expr))


PARTIALS = [sp.beta(x, y), cf.hypot(x, y), sp.elliptic_f(x, y / 4), sp.elliptic_e(x, y / 4),
            sp.RisingFactorial(x, y), powm1(x, y), sp.assoc_legendre(3, 1, x / 4) * y, sp.Mod(x, y)]


def test_functions_of_two_arguments_have_both_partial_derivatives():
    xs, ys = np.array([0.3, 0.7, 1.1, 1.9, 2.6]), np.array([1.3, 0.6, 2.2, 1.7, 3.1])
    _, jacs = compile([x, y], PARTIALS, wrt=[x, y])(xs, ys)
    for expr, jac in zip(PARTIALS, jacs):
        rf = sp.RisingFactorial(x, y)
        by_hand = {  # sympy's diff leaves these a Derivative
            sp.Mod(x, y): [sp.S.One, -sp.floor(x / y)],
            rf: [rf * (sp.digamma(x + y) - sp.digamma(x)), rf * sp.digamma(x + y)]}
        for k, v in enumerate((x, y)):
            d = by_hand[expr][k] if expr in by_hand else sp.diff(expr, v)
            ref = evaluate(lambdified_with_elliptic([x, y], d), xs, ys)
            np.testing.assert_allclose(jac[:, k], ref, rtol=1e-9, err_msg=f"d{expr}/d{v}")


@pytest.mark.parametrize(("expr", "match"), [
    (sp.besselj(y, x), "besselj has no derivative with respect to its order"),
    (sp.legendre(y, x), "legendre has no derivative with respect to its degree"),
    (sp.zeta(y), "zeta: scipy_riemann_zeta has no derivative with respect to its argument s"),
    (sp.uppergamma(y, x), r"uppergamma: scipy_gammaincc has no derivative with respect to its first argument \(a\)"),
])
def test_a_derivative_without_a_rule_is_refused_at_compile_time(expr, match):
    with pytest.raises(CompileError, match=f"wrt: {match}"):
        compile([x, y], expr, wrt=[y])
    compile([x, y], expr, wrt=[x])  # with respect to the argument it has a rule for


def test_ite_is_lambdifys_select_as_a_truth_value():
    f = compile([x, y, z], sp.ITE(x > 0, y > 0, z > 0))
    xs, ys, zs = np.array([-1.0, 0, 1, np.nan, 2]), np.array([1.0, -1, 2, 1, -1]), np.array([1.0, 1, -1, -1, 1])
    ref = lambdified([x, y, z], sp.ITE(x > 0, y > 0, z > 0))(xs, ys, zs)  # select(...): 1.0 / 0.0
    assert f(xs, ys, zs).dtype == bool and np.array_equal(f(xs, ys, zs), ref.astype(bool))


def test_a_special_function_of_scalar_arguments_is_computed_once_per_call():
    """hoist.recompute_cheap_invariants puts a one-operation invariant back into the element loop: not a
    scipy loop's call, which would then run again in every block."""
    c = compile([x, y], sp.besselj(y, y) * x).source((2, 0))
    assert "symc_sp_jv(" in c and "vsp_jv(" not in c


# --- what is refused, and what a kernel links ----------------------------------------------------------------
@pytest.mark.parametrize(("expr", "match"), [
    (nn.amin(x), "amin.*reduces over the whole array"),
    (sp.elliptic_pi(x, y), "elliptic_pi.*third kind"),
])
def test_refused_functions_say_why(expr, match):
    with pytest.raises(CompileError, match=match):
        compile([x, y], expr)


def test_without_scipy_a_special_function_is_a_compile_error_naming_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "scipy", None)  # `import scipy` now fails, as where it is not installed
    with pytest.raises(CompileError, match=r"expr: besselj is computed by scipy.special.*symcompile\[special\]"):
        compile([x, y], sp.besselj(y, x) + 1)
    with pytest.raises(CompileError, match=r"expr: factorial is computed by scipy"):
        compile([x], sp.factorial(x))
    with pytest.raises(CompileError, match=r"wrt: the derivative of gamma is computed by scipy"):
        compile([x], sp.gamma(x), wrt=[x])
    compile([x], sp.gamma(x) + cf.expm1(x))  # libm's: no scipy needed


def test_a_kernel_without_special_functions_has_no_pointer_table_and_imports_no_scipy(tmp_path):
    code = ("import sys, sympy as sp; from symcompile import compile; x = sp.Symbol('x');"
            "f = compile([x], sp.gamma(x) + sp.Mod(x, 3) + sp.sinc(x)); f([0.5, 1.5]); f(0.5);"
            "assert 'symc_scipy_set' not in f.c_source and 'symc_sp_' not in f.c_source, 'pointer table';"
            "assert 'scipy' not in sys.modules, 'scipy was imported'")
    env = {**os.environ, "SYMCOMPILE_CACHE": str(tmp_path)}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr


def test_a_kernel_with_special_functions_lists_its_loops_and_sets_them_once():
    f = compile([x, y], [sp.besselj(y, x), sp.airyai(x), sp.airybi(x), sp.besselj(y, 2 * x)])
    c = f.c_source
    assert c.count("static void (*symc_sp_airy_loop)") == 1 and c.count("static void (*symc_sp_jv_loop)") == 1
    assert "int symc_scipy_set(int64_t n, void *const *loops, void *const *data)" in c
    assert f.library((2, 2)).info["scipy"] == [["scipy.special", "jv", "dd->d"], ["scipy.special", "airy", "d->dddd"]]
    assert c == compile([x, y], [sp.besselj(y, x), sp.airyai(x), sp.airybi(x), sp.besselj(y, 2 * x)]).c_source


def test_a_ufunc_loop_is_checked_against_what_the_kernel_expects():
    from symcompile.jit.scipy_loops import ScipyLoopError, loop

    fn, _ = loop("scipy.special", "gamma", "d->d")
    assert fn
    with pytest.raises(ScipyLoopError, match=r"scipy.special.gamma: no dd->d loop in scipy [0-9.]+, numpy"):
        loop("scipy.special", "gamma", "dd->d")
    with pytest.raises(ScipyLoopError, match=r"scipy.special.no_such: not found"):
        loop("scipy.special", "no_such", "d->d")

"""symcompile.compile against sympy.lambdify: values, NaN/inf, shapes, threads, derivatives, errors.

Agreement rule (issue 13): finite results within 1e-12 relative of lambdify's.
Where a random expression is ill-conditioned, two float64 evaluations in a
different order can differ by more than that; there the test asks the 50-digit
mpmath evaluation which one is right, and symcompile must be at least as close
to it as lambdify is.
"""

from __future__ import annotations

import functools
import math
import re

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sympy.printing.numpy import SciPyPrinter

from symcompile import CompileError, compile
from symcompile.emit.printer import SymcompileCPrinter

x, y, z = sp.symbols("x y z")
xr, yr = sp.symbols("x y", real=True)
RTOL = 1e-12
RNG = np.random.default_rng(20261213)
N = 37  # not a multiple of any vector width
X, Y, Z = (RNG.uniform(-3, 3, N) for _ in range(3))


class _Printer(SciPyPrinter):
    """lambdify's printer with numpy.heaviside (NaN stays NaN) instead of its select(…, default) form."""

    def _print_Heaviside(self, expr):
        return f"numpy.heaviside({self._print(expr.args[0])}, {self._print(expr.args[1])})"


def reference(args, expr):
    return sp.lambdify(args, expr, modules=[{"functools": functools}, "scipy", "numpy"], printer=_Printer)


def assert_agrees(ours, ref, exprs, args, values):
    """NaN and ±inf where lambdify has them; finite values within RTOL, or closer to mpmath's truth."""
    ours, ref = np.asarray(ours, dtype=float), np.asarray(ref, dtype=float)
    assert ours.shape == ref.shape
    assert np.array_equal(np.isnan(ours), np.isnan(ref)), "NaN in other places"
    assert np.array_equal(np.isposinf(ours), np.isposinf(ref)) and np.array_equal(np.isneginf(ours), np.isneginf(ref))
    finite = np.isfinite(ref)
    off = finite & (np.abs(ours - ref) > RTOL * np.abs(ref))
    if not off.any():
        return
    exact = sp.lambdify(args, exprs, "mpmath")
    inputs = [np.broadcast_to(v, ours.shape) for v in values]
    for index in zip(*np.nonzero(off)):
        point = [mpmath.mpf(float(v[index])) for v in inputs]
        with mpmath.workdps(50):  # not mp.dps = 50, which later tests would inherit
            truth = exact(*point)
        assert isinstance(truth, mpmath.mpf), f"no real value at {point}"
        t = float(truth)
        assert abs(ours[index] - t) <= max(abs(ref[index] - t), RTOL * abs(t)) * 1.01, \
            f"{exprs} at {point}: symcompile {ours[index]!r}, lambdify {ref[index]!r}, exact {t!r}"


# --- random expressions over the supported set ------------------------------------------------------------
_LEAVES = st.sampled_from([x, y, z, x, y, z, sp.Integer(2), sp.Integer(-3), sp.Rational(1, 2), sp.Float(0.25),
                           sp.pi, sp.E])
_COND = st.sampled_from([x > y, x < sp.Rational(3, 10), y >= z, sp.And(x > 0, y < 1), sp.Or(z < -1, x > 2),
                         sp.Not(y > 0), sp.Eq(sp.floor(x), 1)])

# Functions wrapped so that their arguments stay in a tame, well-conditioned range: NaN semantics have their
# own test, and near a singular edge (acos of 1 − 1e-4) a last-ulp difference in the argument (libmvec's
# functions are within 4 ulp, numpy's libm within 1) is amplified ~10⁴ times, past 1e-12.
_UNARY = [sp.sin, sp.cos, sp.atan, sp.tanh, sp.erf, sp.erfc, sp.Abs, sp.sign, sp.floor, sp.ceiling, sp.cbrt,
          sp.asinh, lambda u: sp.exp(-u**2), lambda u: sp.sqrt(u**2 + 1), lambda u: sp.log(u**2 + 1),
          lambda u: sp.tan(sp.atan(u) / 2), lambda u: sp.asin(sp.tanh(u) / 2), lambda u: sp.acos(sp.tanh(u) / 2),
          lambda u: sp.acosh(u**2 + 1), lambda u: sp.atanh(sp.tanh(u) / 2), lambda u: sp.sinh(sp.atan(u)),
          lambda u: sp.cosh(sp.atan(u)), lambda u: sp.gamma(sp.atan(u) + 2), lambda u: sp.loggamma(u**2 + 1),
          lambda u: sp.cot(sp.atan(u) / 2 + 1), lambda u: sp.sec(sp.atan(u) / 2), lambda u: sp.csc(sp.atan(u) + 2),
          lambda u: sp.acot(u), lambda u: sp.coth(u**2 + 1), lambda u: sp.sech(u), lambda u: sp.Heaviside(u),
          lambda u: sp.Heaviside(u, 1), lambda u: sp.asec(u**2 + 1), lambda u: sp.acsc(u**2 + 2)]
_BINARY = [lambda a, b: a + b, lambda a, b: a - b, lambda a, b: a * b, lambda a, b: a / (b**2 + 1),
           lambda a, b: a**2 * b, lambda a, b: b * a**3, lambda a, b: (a**2 + 1)**(b / 4),
           lambda a, b: (a**2 + 1)**sp.Rational(3, 2), lambda a, b: a**11, lambda a, b: sp.atan2(a, b),
           lambda a, b: sp.Min(a, b), lambda a, b: sp.Max(a, b, 0), lambda a, b: sp.Piecewise((a, x > y), (b, True))]


@st.composite
def expressions(draw, depth: int = 3) -> sp.Basic:
    if depth == 0 or draw(st.integers(0, 3)) == 0:
        return draw(_LEAVES)
    kind = draw(st.integers(0, 3))
    if kind == 0:
        return draw(st.sampled_from(_UNARY))(draw(expressions(depth - 1)))
    if kind == 1:
        return draw(st.sampled_from(_BINARY))(draw(expressions(depth - 1)), draw(expressions(depth - 1)))
    if kind == 2:
        cond = draw(_COND)
        return sp.Piecewise((draw(expressions(depth - 1)), cond), (draw(expressions(depth - 1)), True))
    return sp.Add(*(draw(expressions(depth - 1)) for _ in range(draw(st.integers(2, 4)))))


@settings(max_examples=6, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(expressions(), min_size=4, max_size=6))
def test_random_expressions_agree_with_lambdify(exprs):
    f, ref = compile([x, y, z], exprs), reference([x, y, z], exprs)
    for values in ((X, Y, Z), (X, 0.7, Z[:1])):  # all arrays; a scalar and a broadcast one-element array
        ours = f(*values)
        expected = ref(*(np.broadcast_to(v, (N,)) for v in values))
        for n, (a, b) in enumerate(zip(ours, expected)):
            assert_agrees(a, np.broadcast_to(b, (N,)), exprs[n], [x, y, z], values)


def test_nan_and_inf_where_numpy_gives_them():
    exprs = [sp.log(x), sp.sqrt(x), sp.asin(x), 1 / x, x / x, sp.acosh(x), sp.atanh(x), sp.gamma(x), sp.loggamma(x),
             x**-2, sp.exp(x * 400), sp.Max(x, 0), sp.Min(x, y), sp.sign(x), sp.Heaviside(x), sp.Abs(x), x**y,
             sp.atan2(x, y), x**sp.Float(0.5)]  # numpy takes x**0.5 as a square root: NaN at -inf (C's pow: +inf)
    values = np.array([-2.0, -1.0, -0.0, 0.0, 0.5, 1.0, 2.0, 3.0, np.inf, -np.inf, np.nan])
    other = np.array([1.0, np.nan, 0.0, -0.0, np.inf, 2.0, 0.5, -1.0, np.inf, 1.0, 0.0])
    f, ref = compile([x, y], exprs), reference([x, y], exprs)
    with np.errstate(all="ignore"):
        expected = ref(values, other)
    for expr, a, b in zip(exprs, f(values, other), expected):
        assert_agrees(a, np.broadcast_to(b, a.shape), expr, [x, y], (values, other))


def test_max_and_min_with_a_number_first_are_one_instruction_with_numpy_semantics(monkeypatch):
    """Max(0, x) is vmaxpd(0, x): x where x is NaN or either zero's tie, as numpy.maximum/minimum (and the
    one-lane build's NaN-propagating helpers) give, bit for bit, -0.0 and NaN signs included."""
    exprs = [sp.Max(0, x), sp.Min(sp.Rational(5, 2), x), sp.Max(x, y, 0), sp.Max(sp.Float(-1.5), x)]
    values = np.array([-2.0, -0.0, 0.0, 2.5, 3.0, np.inf, -np.inf, np.nan, -np.nan, 1e-310])
    other = np.array([0.0, -0.0, -1.0, np.nan, 5.0, 1.0, -np.inf, 2.0, 0.0, -0.0])
    got = compile([x, y], exprs)(values, other)
    with np.errstate(invalid="ignore"):
        want = [np.maximum(0.0, values), np.minimum(2.5, values), np.maximum(np.maximum(0.0, values), other),
                np.maximum(-1.5, values)]
    for n, (a, b) in enumerate(zip(got, want)):
        assert np.array_equal(np.isnan(a), np.isnan(b)), n
        assert np.array_equal(a[~np.isnan(a)].view(np.uint64), b[~np.isnan(b)].view(np.uint64)), n
    assert np.array_equal(np.signbit(got[0]), np.signbit(values) & (np.isnan(values) | (values == 0)))
    source = compile([x], sp.Max(0, x)).source((2,))
    assert "vmaxn(VB(0), in0)" in source.split("int symc_run")[1]
    assert "vmaxn(" not in compile([x, y], sp.Max(x, y)).c_source.split("int symc_run")[1]  # x may be NaN
    monkeypatch.setenv("SYMCOMPILE_CFLAGS", "-DSYMC_W=1")
    one = compile([x, y], exprs)(values, other)
    assert all(np.array_equal(a.view(np.uint64), b.view(np.uint64)) for a, b in zip(got, one))


def test_selects_onto_zero_are_one_and_and_a_case_on_the_negated_condition_ends_the_chain(monkeypatch):
    """Piecewise((a, m), (0, True)) is vkeep (vandpd) and Piecewise((0, m), (b, True)) vdrop (vandnpd): the
    bits of numpy.where, NaN payloads and -0.0 included.  A case on the literal Not of the case before it is
    always taken where reached (what follows is never printed); an inverted relational is not a Not (a NaN
    satisfies neither x < 0 nor x >= 0) and keeps the chain."""
    both = sp.And(x > 0, y > 0)
    exprs = [sp.Piecewise((x, y > 0), (0, True)), sp.Piecewise((0, y > 0), (x, True)),
             sp.Piecewise((1.5, both), (2.5, sp.Not(both)), (x, True))]
    values = np.array([-2.0, -0.0, 0.0, 2.5, np.nan, -np.nan, np.inf, 1e-310, 3.0, -1.0])
    other = np.array([1.0, 2.0, -1.0, 5.0, 1.0, -3.0, 2.0, 7.0, np.nan, -0.0])
    got = compile([x, y], exprs)(values, other)
    with np.errstate(invalid="ignore"):
        want = [np.where(other > 0, values, 0.0), np.where(other > 0, 0.0, values),
                np.where((values > 0) & (other > 0), 1.5, 2.5)]
    for n, (a, b) in enumerate(zip(got, want)):
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), n
    source = compile([x, y], exprs).c_source
    assert " = vkeep(" in source and " = vdrop(" in source
    # the cut, printed inline (SymPy itself drops a case after x < 0 on x >= 0; unevaluated, the printer keeps it)
    kept = sp.Piecewise((1.5, x < 0), (2.5, x >= 0), (y, True), evaluate=False)
    assert SymcompileCPrinter().code(kept) == "(x < 0 ? 1.5 : (x >= 0 ? 2.5 : y))"
    assert SymcompileCPrinter().code(exprs[2]) == "(x > 0 && y > 0 ? 1.5 : 2.5)"
    monkeypatch.setenv("SYMCOMPILE_CFLAGS", "-DSYMC_W=1")
    one = compile([x, y], exprs)(values, other)
    assert all(np.array_equal(a.view(np.uint64), b.view(np.uint64)) for a, b in zip(got, one))


def test_piecewise_branch_not_taken_leaks_no_nan_and_unmatched_conditions_give_nan():
    f = compile([x], [sp.Piecewise((sp.log(x), x > 0), (-x, True)), sp.Piecewise((x, x > 1), (2 * x, x < -1))])
    ok, partial = f(np.array([-2.0, 0.0, 0.5, 3.0]))
    np.testing.assert_allclose(ok, [2.0, -0.0, math.log(0.5), math.log(3.0)], rtol=4e-16)
    assert not np.isnan(ok).any()
    assert np.array_equal(partial[[0, 3]], [-4.0, 3.0]) and np.isnan(partial[[1, 2]]).all()


def test_integer_powers_are_multiplications_and_sizes_of_every_kind_work():
    f = compile([x], [x**2, x**7, x**-3, x**40])
    assert "pow(" not in f.c_source.split("int symc_run")[1]
    v = np.linspace(0.5, 1.5, 13)
    for got, want in zip(f(v), (v**2, v**7, v**-3.0, v**40)):
        np.testing.assert_allclose(got, want, rtol=1e-14)


def test_negative_integer_powers_are_powers_of_the_reciprocal_at_the_ends_of_the_range():
    """1/(x*x) gave 0 at x = 1e155 (x*x overflowed) where numpy's pow gives the subnormal 1e-310, and lost bits
    where x*x is a subnormal (8e-155): the powers of 1/x stay within the range wherever x**n does."""
    powers = (-2, -3, -8)
    f = compile([x], [x**n for n in powers])
    v = np.array([1e155, 1e103, 1e39, 1e-154, 8e-155, 3.0, -2.5, 0.0, -0.0, np.inf, -np.inf, np.nan, 0.999])
    v = np.concatenate([v, np.random.default_rng(5).uniform(-3, 3, 200)])
    with np.errstate(all="ignore"):
        for k, (got, n) in enumerate(zip(f(v), powers)):
            want = np.power(v, float(n))
            assert np.array_equal(np.isnan(got), np.isnan(want)) and np.array_equal(np.signbit(got), np.signbit(want))
            np.testing.assert_allclose(got, want, rtol=1e-15, atol=0)  # subnormals too: within a few of their ulps
            assert np.array_equal([f(float(a))[k] for a in v[:13]], got[:13], equal_nan=True)


def test_integer_powers_beyond_1024_are_pow_and_any_integer_exponent_builds():
    """Binary powering's relative error grows with the exponent (x**10**6: 1.7e-11 against numpy's pow), so
    integer exponents beyond 1024 are pow(); exponents beyond C's int (2**31, 10**30, -(2**62) - 1) built
    only for scalar calls: the vector printer called the scalar pow() on a vector."""
    v = np.random.default_rng(3).uniform(0.5, 1.5, 41)
    tight = compile([x], [x**1024, x**1025, x**12345, x**10**6])
    loop = tight.c_source.split("int symc_run")[1]
    assert "vpowi(in0, 1024)" in loop and "vpowv(in0, VB(1025))" in loop
    with np.errstate(over="ignore", under="ignore"):
        for got, n in zip(tight(v), (1024, 1025, 12345, 10**6)):
            np.testing.assert_allclose(got, np.power(v, float(n)), rtol=1e-13 if n <= 1024 else 4e-16)
        for n in (2**31, 10**30, -(2**62) - 1):
            f = compile([x], x**n)
            w = np.array([1.0, 1.0000000001, 0.5, -1.0])
            want = np.power(w, float(n))
            assert np.array_equal(f(w), want, equal_nan=True), n
            assert np.array_equal([f(float(a)) for a in w], want, equal_nan=True), n


def test_numbers_beyond_two_to_the_53_are_correctly_rounded_doubles_and_beyond_the_range_infinite():
    """A Rational was printed p.0/q.0: both rounded first (1.0000000000000002 for 2**60+1 over 3, say), inf/inf
    (NaN) for 10**400 + 1 over 10**400; an Integer beyond 2**1024 was printed as the C token `inf`."""
    from fractions import Fraction

    numbers = [sp.Rational(10**400 + 1, 10**400), sp.Rational(2**1100, 2**1100 + 1), sp.Rational(2**60 + 1, 3),
               sp.Rational(-(10**30) - 7, 10**29), sp.Rational(1, 10**400), sp.Integer(2**60 + 1),
               sp.Integer(10**400), -sp.Integer(10**400), sp.Rational(10**310, 3)]
    f = compile([x], [x + q for q in numbers])
    want = []
    for q in numbers:
        try:
            want.append(float(Fraction(int(q.p), int(q.q))))
        except OverflowError:
            want.append(math.copysign(math.inf, q))
    got = f(np.zeros(3))
    for q, a, b in zip(numbers, got, want):
        assert np.array_equal(a, np.full(3, b)), q
    assert [float(v) for v in f(0.0)] == want


def test_a_function_of_hundreds_of_arguments_and_a_damaged_cache_record(tmp_path, monkeypatch):
    """The pattern of argument levels went into file names a digit per argument: 149 arguments overflowed
    a file name's 255 bytes.  A cached record of the wrong shape ("c" not text) is rebuilt, not a crash."""
    from symcompile.jit import store

    monkeypatch.setenv("SYMCOMPILE_CACHE", str(tmp_path))
    many = sp.symbols("s0:300")
    f = compile(many, [sum(many), many[0] * many[-1]])
    values = [np.full(3, k / 7) for k in range(300)]
    total, product = f(*values)
    np.testing.assert_allclose(total, np.full(3, sum(k / 7 for k in range(300))), rtol=1e-14)
    assert np.array_equal(product, values[0] * values[-1])
    assert float(f(*[k / 7 for k in range(300)])[1]) == 0.0
    assert all(len(p.name) <= 255 for p in tmp_path.rglob("*"))
    g = compile([x], sp.sin(x) + 1)
    g(np.ones(2))
    records = list((tmp_path / "sources" / "functions").glob("*.json"))
    assert records
    for record in records:
        record.write_text('{"c": 5, "sha256": 7}')
    monkeypatch.setattr(store, "_memo", {})  # a new process, as far as the store knows
    again = compile([x], sp.sin(x) + 1)
    np.testing.assert_allclose(again(np.ones(2)), np.sin(1.0) + 1, rtol=1e-15)


# --- shapes, broadcasting, outputs --------------------------------------------------------------------
def _binary_powering(x: np.ndarray, n: int) -> np.ndarray:
    """x**n as symc_pow documents it: result = 1.0, then per bit of n from the lowest, result *= base
    where the bit is set and base *= base (IEEE products, so numpy gives the same bits)."""
    result, base = np.ones_like(x), x.copy()
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        while n:
            if n & 1:
                result = result * base
            base = base * base
            n >>= 1
    return result


def test_a_symbolic_integer_exponent_is_binary_powering_bit_for_bit_per_element_and_per_call():
    k = sp.Symbol("k")
    f = compile([x, k], x**k)
    assert "vpow(" in f.source((2, 0)) and "symc_pow(" in f.source((0, 0))
    xs = np.concatenate([RNG.uniform(-3, 3, 37), [0.0, -0.0, 1.0, -1.0, np.inf, -np.inf, np.nan, 5e-324, 1e300]])
    for n in (1, 2, 3, 5, 6, 16, 17, 31, 32, 100, 1023, 1024):
        want = _binary_powering(xs, n)
        assert f(xs, float(n)).tobytes() == want.tobytes(), n  # the element loop (vpow)
        assert f(float(xs[3]), float(n)) == want[3]  # one state (symc_pow)
    np.testing.assert_array_max_ulp(f(np.abs(xs[:37]), 2.5), np.abs(xs[:37]) ** 2.5, maxulp=1)  # pow()


def test_broadcasting_follows_numpy():
    f, ref = compile([x, y, z], x * y + z), sp.lambdify([x, y, z], x * y + z)
    a = RNG.uniform(size=(4, 1, 3))
    b = RNG.uniform(size=(5, 1))
    c = RNG.uniform(size=(3,))
    cases = [(a, b, c), (a, 2.0, 1), (b, b, b), (c, 3.0, 4), (a.transpose(1, 0, 2), 2.0, c[::-1]),
             (np.arange(6).reshape(2, 3), np.float32(1.5), np.int64(2)), ([1, 2, 3], [[1], [2]], True),
             (RNG.uniform(size=(6, 8))[::2, ::3], 1.0, 2.0), (np.zeros((0, 3)), 1.0, 2.0)]
    for values in cases:
        got, want = f(*values), ref(*(np.asarray(v, dtype=float) for v in values))
        assert got.shape == np.shape(want) and got.dtype == np.float64
        np.testing.assert_allclose(got, want, rtol=1e-15)
    assert f(1.0, 2.0, 3.0).shape == () and float(f(1.0, 2.0, 3.0)) == 5.0


def test_list_matrix_and_bool_outputs():
    m = sp.Matrix([[x, x * y], [sp.sin(y), 2]])
    f = compile([x, y], [x + y, x > y, m, sp.And(x > 0, y > 0)])
    a, b = RNG.uniform(-1, 1, (3, 5)), RNG.uniform(-1, 1, 5)
    s, gt, mat, both = f(a, b)
    assert s.shape == (3, 5) and gt.dtype == bool and mat.shape == (3, 5, 2, 2) and both.dtype == bool
    assert np.array_equal(gt, a > b) and np.array_equal(both, (a > 0) & (b > 0))
    np.testing.assert_allclose(mat[..., 0, 1], a * b, rtol=1e-15)
    assert np.array_equal(mat[..., 1, 1], np.full((3, 5), 2.0))
    g = compile([x, y], m)
    assert g(a, b).shape == (3, 5, 2, 2) and g(0.5, 2.0).shape == (2, 2)
    np.testing.assert_allclose(g(0.5, 2.0), np.array(m.subs({x: 0.5, y: 2.0}), dtype=float), rtol=1e-15)


def test_one_state_paths_give_the_same_bits():
    """Floats (symc_point), 0-d numpy values (symc_run of the per-call kernel), 1-element arrays (the loop)."""
    exprs = [x + y, sp.Matrix([[x * y, x / y], [sp.sqrt(x - y), 2]]), sp.Piecewise((x**2, x > y), (y**3, True)),
             sp.Max(x, y) * sp.Abs(y)]
    f = compile([x, y], exprs)
    point = f(0.75, -1.5)
    zero_d = f(np.float64(0.75), np.float64(-1.5))
    one = f(np.array([0.75]), np.array([-1.5]))
    for p, z, o in zip(point, zero_d, one):
        assert np.shape(p) == np.shape(z) == np.shape(o)[1:]
        assert np.array_equal(p, z) and np.array_equal(p, o[0])
    assert np.array_equal(point[1], [[0.75 * -1.5, 0.75 / -1.5], [np.sqrt(2.25), 2.0]])
    g = compile([x, y], [x > y, sp.And(x > 0, y < 0), x - y])  # truth values: the per-call kernel's byte stores
    gt, both, diff = g(np.float64(0.75), np.float64(-1.5))
    assert gt.dtype == bool and bool(gt) and bool(both) and float(diff) == 2.25
    assert [bool(v) for v in g(-0.75, -1.5)[:2]] == [True, False]


def test_batches_of_floats_and_same_shaped_arrays_take_the_lean_path_with_the_same_bits():
    """Arrays of one shape beside plain floats skip the general path's conversions (arguments.uniform);
    they must land on the levels the general path picks, since per-row and per-element code compute
    sin and exp with different libraries.  A 0-d array as the scalar forces the general path."""
    from symcompile.function.arguments import prepare, uniform

    f = compile([x, y], sp.sin(x) * y + sp.exp(-x * y))
    rng = np.random.default_rng(7)
    for shape in [(41,), (5, 7), (41, 1), (3, 4, 9), (1, 9), (2,)]:
        a = rng.uniform(-2, 2, shape)
        for scalar in (2.5, np.float64(-0.5)):
            lean, general = prepare((a, scalar), "xy"), prepare((a, np.array(scalar)), "xy")
            assert (uniform((a, scalar)) is not None) == (shape[-1] > 1)
            assert lean.pattern == general.pattern and lean.shape == general.shape
            assert np.array_equal(f(a, scalar), f(a, np.array(scalar)))
            assert np.array_equal(f(scalar, a), f(np.array(scalar), a))
    b = rng.uniform(-2, 2, (5, 7))
    assert np.array_equal(f(b, np.asfortranarray(b)), f(b, b))  # Fortran order: the general path, same bits


def _leaves(result: object) -> list:
    """A result's arrays and numbers, its (nested) lists and tuples flattened."""
    if isinstance(result, (tuple, list)):
        return [leaf for part in result for leaf in _leaves(part)]
    return [result]


def test_one_state_in_c_keeps_every_layout_and_falls_back_for_other_values():
    """runtime/point.py: the same objects as the general path gives, for each way a result is laid out."""
    cases = [(x * y + 1, lambda r: isinstance(r, np.float64)),
             (sp.Matrix([[x, y], [x * y, 1]]), lambda r: r.shape == (2, 2)),
             ([x + y, x * y], lambda r: all(isinstance(v, np.float64) for v in r)),
             ([x + y], lambda r: isinstance(r, list) and isinstance(r[0], np.float64)),  # lambdify's list
             ((x + y,), lambda r: isinstance(r, tuple) and isinstance(r[0], np.float64)),
             ([x + y, (x, [y])], lambda r: isinstance(r, list) and isinstance(r[1], tuple)
              and isinstance(r[1][1], list) and r[1][1][0] == -1.5),
             ([x - y, sp.Matrix([x, y])], lambda r: isinstance(r[0], np.float64) and r[1].shape == (2, 1))]
    for expr, layout in cases:
        f = compile([x, y], expr)
        first, again = f(0.75, -1.5), f(0.75, -1.5)  # the first call builds, the second runs in C
        assert f._fast_spec is not None and layout(again)
        general = f(np.float64(0.75), np.array(-1.5))
        for a, b, c in zip(*map(_leaves, (first, again, general))):
            assert np.array_equal(a, b) and np.array_equal(b, c) and np.shape(b) == np.shape(c)
            assert type(a) is type(b) is type(c)  # numpy scalars for scalar outputs, whatever the argument types
        listed = isinstance(again, (tuple, list))
        assert np.array_equal(np.asarray(f(3, -1.5)[0] if listed else f(3, -1.5)),
                              np.asarray(f(3.0, -1.5)[0] if listed else f(3.0, -1.5)))
        with pytest.raises(ValueError, match="arguments: takes 2 values"):
            f(0.75)
        with pytest.raises(ValueError, match="threads: must be a positive integer"):
            f(0.75, -1.5, threads=0)
    g = compile([x, y], x * y, wrt=(x,))  # derivatives: packaged in Python, not by the C call
    (value, jac), _ = g(2.0, 3.0), g(2.0, 3.0)
    assert g._fast_spec is None and float(value) == 6.0 and jac.shape == (1,) and jac[0] == 3.0


def test_out_writes_into_given_arrays_and_threads_give_identical_bits(helpers_join):
    f = compile([x, y], [sp.sin(x) * sp.exp(-y**2) + sp.Abs(x - y), sp.Matrix([x, y * x])])
    a, b = RNG.uniform(-2, 2, (301, 129)), RNG.uniform(-2, 2, 129)  # several tiles, shared out
    one, two = f(a, b, threads=1), f(a, b, threads=2)
    many = f(a, b, threads=7)
    for k in range(2):
        assert np.array_equal(one[k], two[k]) and np.array_equal(one[k], many[k])
    out = (np.empty((301, 129)), np.empty((301, 129, 2, 1)))
    assert f(a, b, out=out) is out and np.array_equal(out[0], one[0]) and np.array_equal(out[1], one[1])


def test_scalars_are_hoisted_out_of_the_element_loop():
    f = compile([x, y], sp.exp(sp.sin(y) ** 2) * x)
    text = f.source((2, 0))
    element = text.split("for (int64_t col = ca")[1]
    assert "vexp" not in element and "exp(" in text.split("/* per call */")[1].split("for (int64_t t")[0]


def test_element_code_reads_per_call_scalars_from_vector_copies_made_once_per_call():
    """GCC re-broadcast a scalar operand at each use in the element loop; a copy is made per call."""
    f = compile([x, y], sp.exp(sp.sin(y) ** 2) * x + y * x**2)
    text = f.source((2, 0))
    per_call, element = text.split("/* per call */")[1].split("for (int64_t col = ca")
    copies = re.findall(r"const vd (\w+)_vb = VB\(\1\);", per_call)
    assert copies and all(f"{name}_vb" in element for name in copies)
    xs = np.linspace(-2.0, 2.0, 11)
    np.testing.assert_array_equal(f(xs, 0.7), np.exp(np.sin(0.7) ** 2) * xs + 0.7 * xs**2)


def test_a_scalar_negative_zero_keeps_its_sign_through_a_select():
    """A scalar widened to a vector was (vd){0} + k, and +0 + -0 is +0: the select gave +0 where
    numpy gives -0.  Widened as k - (+0), every k keeps its bits."""
    k = sp.Symbol("k")
    f = compile([x, k], sp.Piecewise((k, x > 0), (1, True)))
    xs = np.array([1.0, 2.0, -1.0, 0.5, 3.0, 4.0, -2.0])
    for value in (-0.0, np.array(-0.0), np.full_like(xs, -0.0)):
        got, expected = f(xs, value), np.where(xs > 0, -0.0, 1.0)
        np.testing.assert_array_equal(got, expected)
        np.testing.assert_array_equal(np.signbit(got), np.signbit(expected))


# --- derivatives ------------------------------------------------------------------------------------------
def test_wrt_matches_sympy_diff_and_finite_differences():
    exprs = [sp.sin(x) * sp.exp(y) + x**3 / (1 + y**2), sp.atan2(y, x) * sp.log(x**2 + 1),
             sp.Piecewise((x * y, x > y), (sp.cos(x + y), True)), sp.Max(x, y**2, 0.5) + sp.Min(x, -y),
             sp.Abs(x - y) * sp.sqrt(x**2 + y**2 + 1), sp.gamma(x + 3) + sp.loggamma(y**2 + 1) + sp.erf(x * y),
             sp.tanh(x) * sp.asinh(y) + sp.acos(sp.tanh(x)) + x**y]
    g = compile([x, y], exprs, wrt=(x, y))
    a, b = RNG.uniform(0.2, 2, 41), RNG.uniform(-2, 2, 41)
    values, jac = g(a, b)
    for n, e in enumerate(exprs):
        assert jac[n].shape == (41, 2)
        np.testing.assert_allclose(values[n], reference([x, y], e)(a, b), rtol=1e-12, atol=1e-15)
        real = {x: xr, y: yr}  # sympy differentiates Abs only of real symbols
        for k, w in enumerate((xr, yr)):
            d = sp.diff(e.subs(real).rewrite(sp.Piecewise) if e.has(sp.Max, sp.Min) else e.subs(real), w)
            want = np.broadcast_to(reference([xr, yr], d)(a, b), (41,))
            np.testing.assert_allclose(jac[n][:, k], want, rtol=1e-11, atol=1e-13)
            h = 1e-6
            dx, dy = (h, 0) if k == 0 else (0, h)
            fn = reference([x, y], e)
            fd = (fn(a + dx, b + dy) - fn(a - dx, b - dy)) / (2 * h)
            np.testing.assert_allclose(jac[n][:, k], fd, rtol=1e-5, atol=1e-6)


def test_values_with_wrt_are_those_without_bit_for_bit():
    """Cse over the values and their tangents together reordered a value's products: (x + y)(x + z)(y + z) with
    wrt=(x, y, z) was 7.1e-15 from the same function without wrt= (another rounding)."""
    exprs = [(x + y) * (y + z) * (z + x), sp.sin(x) * sp.exp(y) + x**3 / (1 + y**2) + x * y * z,
             sp.Piecewise((x * y + x + z, x > y), (sp.cos(x + y) + x * y, True)), sp.atan2(y, x + y * z)]
    a, b, c = RNG.uniform(0.2, 2, (3, 1001))
    plain = compile([x, y, z], exprs)(a, b, c)
    values, _ = compile([x, y, z], exprs, wrt=(x, y, z))(a, b, c)
    assert all(np.array_equal(p.view(np.uint64), v.view(np.uint64)) for p, v in zip(plain, values))


def test_power_tangents_reuse_their_primal_and_call_no_pow():
    """d/dx of 1/sqrt(u), sqrt(u), 1/u from the named value p (−p³/2, 1/(2p), −p²), as sympy.diff says."""
    exprs = [x / sp.sqrt(x**2 + y**2), sp.sqrt(x * y + 3), 1 / (x + y**2)]
    g = compile([x, y], exprs, wrt=(x, y))
    element = g.source().split("for (int64_t col = ca")[1]
    assert "pow" not in element and element.count("vsqrt(") == 2  # one sqrt per primal, none in the tangents
    a, b = RNG.uniform(0.2, 2, 41), RNG.uniform(0.2, 2, 41)
    _, jac = g(a, b)
    for n, e in enumerate(exprs):
        for k, w in enumerate((x, y)):
            want = np.broadcast_to(reference([x, y], sp.diff(e, w))(a, b), (41,))
            np.testing.assert_allclose(jac[n][:, k], want, rtol=1e-12)


def test_wrt_of_a_matrix_has_a_trailing_axis():
    g = compile([x, y, z], sp.Matrix([[x * y, z], [sp.sin(x), y**2]]), wrt=[y, x])
    v, j = g(np.array([0.5, 1.0]), 2.0, 3.0)
    assert v.shape == (2, 2, 2) and j.shape == (2, 2, 2, 2)
    np.testing.assert_allclose(j[1], [[[1.0, 2.0], [0.0, 0.0]], [[0.0, math.cos(1.0)], [4.0, 0.0]]], rtol=1e-15)


# --- scale and the cache -----------------------------------------------------------------------------------
def test_a_chain_deeper_than_any_recursion_limit_and_a_wide_sum_compile():
    e = x
    for k in range(4000):  # 12 000 ops, 4000 deep: lambdify and sympy's printers recurse on depth
        e = sp.Mul(sp.Add(sp.Mul(e, y, evaluate=False), sp.Integer(k % 7 + 1), evaluate=False), sp.Float(0.5),
                   evaluate=False)
    with pytest.raises(RecursionError):
        sp.lambdify([x, y], e)
    a = np.array([0.3, 1.1, -0.7])
    want = a.copy()
    for k in range(4000):
        want = (want * 0.9 + (k % 7 + 1)) * 0.5
    chain = compile([x, y], e)
    np.testing.assert_allclose(chain(a, 0.9), want, rtol=1e-12)
    # one state: the per-call kernel in segment functions, its values written straight out
    assert chain(0.3, 0.9) == chain(np.array([0.3]), 0.9)[0] == chain(np.float64(0.3), np.float64(0.9))
    terms = [sp.Mul(k % 5 + 1, x**2 + k * y, evaluate=False) for k in range(3000)]  # split into partial sums
    wide = compile([x, y], sp.Add(*terms, evaluate=False))
    want = sum((k % 5 + 1) * (a**2 + k * 0.9) for k in range(3000))
    np.testing.assert_allclose(wide(a, 0.9), want, rtol=1e-12)


def test_many_outputs_of_a_segmented_kernel_are_stored_through_tables():
    """> 64 one-value outputs go through pointer tables, and in segment functions through loops over slots
    and numbers: element values, per-call values and constants, whole and partial blocks, both paths."""
    chain = [x]
    for k in range(800):  # ~2300 assignments: more than one segment function
        chain.append(sp.sin(chain[-1]) * y + (k % 5))
    exprs = [chain[8 * k] for k in range(100)] + [sp.Integer(k % 3) for k in range(40)] + \
        [y * z + k for k in range(30)] + [sp.Rational(1, 3)]
    f = compile([x, y, z], exprs)
    a = RNG.uniform(-1, 1, N)
    got = f(a, 0.5, 0.25)
    want = [a]
    for k in range(800):
        want.append(np.sin(want[-1]) * 0.5 + (k % 5))
    for n in range(100):
        np.testing.assert_allclose(got[n], want[8 * n], rtol=1e-12, atol=1e-12)
    for n in range(40):
        assert np.array_equal(got[100 + n], np.full(N, float(n % 3)))
    for n in range(30):
        assert np.array_equal(got[140 + n], np.full(N, 0.5 * 0.25 + n))
    assert np.array_equal(got[170], np.full(N, 1 / 3))
    element = f.source((2, 0, 0)).split("for (int64_t col = ca")[1]
    assert "symc_seg_element_1(" in element and "VB(from_number[i])" in element
    assert "vstore(dst[to_S2[i]] + at, S2[from_S2[i]])" in element
    out = tuple(np.empty(N) for _ in exprs)
    assert f(a, 0.5, 0.25, out=out) is out and all(np.array_equal(o, g) for o, g in zip(out, got))
    # one state: the same kernel with every argument per call (its values function imports every slot)
    point, zero_d = f(0.3, 0.5, 0.25), f(np.float64(0.3), np.float64(0.5), np.float64(0.25))
    assert all(np.array_equal(p, z) for p, z in zip(point, zero_d))
    np.testing.assert_allclose(np.array(point, dtype=float), [g[0] for g in f(np.array([0.3]), 0.5, 0.25)],
                               rtol=1e-12)


def test_a_second_process_loads_the_cached_kernel_without_sympy_work(tmp_path, monkeypatch):
    import subprocess
    import sys

    monkeypatch.setenv("SYMCOMPILE_CACHE", str(tmp_path / "cache"))
    code = ("import sympy as sp, numpy as np; from symcompile import compile; x, y = sp.symbols('x y');"
            "f = compile([x, y], [sp.sin(x) * y, sp.Matrix([x, x * y])]); r = f(np.arange(5.0), 2.0);"
            "f(0.5, 2.0); import sys; emitted = {'symcompile.emit.emitter', 'symcompile.passes.pipeline'};"
            "print(not f._optimised, float(r[0][3]), not emitted & set(sys.modules))")
    first = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    second = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert first[0] == "False" and second[0] == "True" and first[1] == second[1]  # front end skipped, same numbers
    assert first[2] == "False" and second[2] == "True"  # nor are the passes and the emitter imported (~0.1 s)


def test_generated_c_is_deterministic():
    import subprocess
    import sys

    code = ("import sympy as sp, sys; from symcompile import compile; x, y = sp.symbols('x y');"
            "f = compile([x, y], [sp.sin(x) * y + sp.cos(x * y), sp.Max(x, y), sp.besselj(y, x) + sp.polygamma(2, x)],"
            "            wrt=[x]);"
            "g = compile([x, y], [x > y, sp.Piecewise((x, x < y), (y, True))]);"
            "sys.stdout.write(f.source((2, 0)) + g.source((0, 2)))")
    texts = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                            env={"PYTHONHASHSEED": seed, "PATH": "", "SYMCOMPILE_CACHE": "/nonexistent/x"}).stdout
             for seed in ("1", "2")}
    assert len(texts) == 1


def test_census_counts_tree_and_dag():
    shared = sp.sin(x) * sp.cos(y) + 1
    f = compile([x, y], [shared**2 + shared, shared * 3])
    c = f.census
    assert c.tree_ops == (10, 5) and c.total_dag_ops < c.total_tree_ops  # sin, cos, ×, + = 4 in `shared`
    assert len(c.dag_ops) == 2 and "after cse" in str(c)


# --- errors -------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("args", "expr", "match"), [
    ([x], sp.Function("f")(x), "undefined function f"),
    ([x], x + sp.zoo, "complex infinity"),
    ([x], sp.Integral(x, x), "unevaluated Integral"),
    ([x], sp.Derivative(sp.sin(x * y), x), r"unevaluated Derivative \(.*\) is not supported \(call .doit\(\) on it"),
    ([x], x + y, "free symbol y is not in args"),
    ([x, x], x, "x appears twice"),
    ([sp.MatrixSymbol("A", y, 2)], x, r"args\[0\]: the MatrixSymbol A has a symbolic shape"),
    ([x], sp.MatrixSymbol("A", 2, 2), r"the matrix entry A\[0, 0\]: A is not in args"),
    ([x], sp.MatrixSymbol("A", 2, 2)[0, 1] * x, r"the matrix entry A\[0, 1\]: A is not in args"),
    ([x], sp.IndexedBase("a")[1] * x, r"the indexed element a\[1\]: a is not in args"),
    ([sp.IndexedBase("a")], sp.IndexedBase("a")[x], r"the indexed element a\[x\]: .*integer indices"),
    ([x, [y, (x,)]], x, r"args\[1\]\[1\]\[0\]: x appears twice \(also as args\[0\]\)"),
    ([x, 2], x, r"args\[1\]: must be a Symbol, a nested list/tuple"),
    ([x], "x + (", "expr: the string 'x \\+ \\(' is not a SymPy expression"),
    (3, x, "args: must be a sympy Symbol or a sequence of them"),
    ([x], sp.li(x), "li.*not supported.*symcompile compiles"),
    ([x, y], sp.Eq(x > 0, y > 0), "mixes truth values and numbers"),
])
def test_compile_errors_name_the_offending_node(args, expr, match):
    with pytest.raises(CompileError, match=match):
        compile(args, expr)


def test_wrt_errors():
    with pytest.raises(CompileError, match="wrt: z is not one of the args"):
        compile([x, y], x * y, wrt=[z])
    with pytest.raises(CompileError, match="wrt: truth values have no derivatives"):
        compile([x, y], [x * y, x > y], wrt=[x])
    with pytest.raises(CompileError, match="^wrt: must hold sympy Symbols from args, got str 'x'"):
        compile([x, y], x * y, wrt=["x"])


@pytest.mark.parametrize(("values", "kwargs", "match"), [
    ((1.0,), {}, r"arguments: takes 2 values \(x, y\), got 1"),
    ((np.ones(3), np.ones(4)), {}, "arguments: shapes do not broadcast: x \\(3,\\), y \\(4,\\)"),
    ((np.array(["a"]), 1.0), {}, "x: must be real numbers, got an array of dtype <U1"),
    ((np.array(["a"]), 1.0), {}, "x: must be real numbers"),
    ((1.0, None), {}, "y: must be a real number"),
    ((10**400, 1.0), {}, r"x: the integer 1000.* lies beyond float64's range \(±1.8e308\)"),
    ((sp.Rational(1, 3), 1.0), {}, r"x: must be a real number .* got Rational 1/3"),
    ((np.ma.masked_array([1.0, 2.0], [0, 1]), 1.0), {}, "x: a masked array's mask would be ignored"),
    ((np.ones(3), 1.0), {"threads": 0}, "threads: must be a positive integer"),
    ((np.ones(3), 1.0), {"out": np.empty(4)},
     r"out: array 0 must be a writable C-contiguous float64 array of shape \(3,\), got shape \(4,\)$"),
    ((np.ones(3), 1.0), {"out": np.empty(3, np.float32)},
     "out: array 0 must be .*, got dtype float32; the results are float64 by numpy's promotion"),
    ((np.ones(3), 1.0), {"out": np.empty(6)[::2]}, "out: array 0 must be .*, got not C-contiguous$"),
    ((np.ones(3), 1.0), {"out": np.empty(3, ">f8")},  # byte order
     "out: array 0 must be .*, got dtype >f8; the results are float64"),
    ((np.ones(3), 1.0), {"out": np.broadcast_to(np.empty(1), (3,))}, "out: array 0 must be a writable .*read-only$"),
    ((np.ones(3), 1.0), {"out": [0.0, 0.0, 0.0]}, "out: array 0 must be .* got list"),
])
def test_call_errors_name_the_argument(values, kwargs, match):
    f = compile([x, y], x * y)
    with pytest.raises(ValueError, match=match):
        f(*values, **kwargs)


def test_out_may_not_overlap_an_argument():
    f = compile([x, y], x * y)
    a = np.ones(8)
    with pytest.raises(ValueError, match="out: array 0 shares memory with an argument"):
        f(a, a[::-1].copy(), out=a)


def test_out_overlaps_are_found_among_many_outputs_and_arguments():
    """The sorted-extent check: distinct views of one buffer pass, any overlap is named."""
    f = compile([x, y], [x * y + k for k in range(300)])
    a, b = np.linspace(0, 1, 16), np.linspace(1, 2, 16)
    buf = np.empty((300, 16))
    adjacent = tuple(buf)  # 300 adjacent rows of one array: no two share a byte
    assert f(a, b, out=adjacent) is adjacent
    np.testing.assert_array_equal(buf, np.stack([a * b + k for k in range(300)]))
    rows = list(buf)
    rows[211] = buf.reshape(-1)[7 * 16 + 8: 8 * 16 + 8]  # straddles rows 7 and 8
    with pytest.raises(ValueError, match="out: arrays 7 and 211 share memory"):
        f(a, b, out=tuple(rows))
    joined = np.empty(300 * 16 + 16)
    rows = [joined[16 * k:16 * k + 16] for k in range(300)]
    with pytest.raises(ValueError, match="out: array 123 shares memory with an argument"):
        f(joined[123 * 16 + 3:123 * 16 + 19], b, out=tuple(rows))
    assert [float(v) for v in f(0.5, 2.0)[:3]] == [1.0, 2.0, 3.0]  # one state: numpy scalars
    assert all(isinstance(v, np.float64) for v in f(0.5, 2.0))


def test_kernels_storing_many_matrix_values_one_by_one_are_built_at_O1(monkeypatch):
    """GCC's -O3 spent 53 s on the 20-link pendulum's [M, F] (1806 values stored line by line), -O1 11 s, at
    the same speed; one-value outputs go through tables and keep -O3.  (The threshold is lowered here.)"""
    import symcompile.function.compiled as fm
    from symcompile.jit import store

    seen = []

    def spy(name, source, extra=()):
        seen.append(tuple(extra))
        return real(name, source, extra)

    real = store.build
    monkeypatch.setattr(store, "build", spy)
    monkeypatch.setattr(store, "_memo", {})  # built here, with the lowered threshold
    monkeypatch.setattr(fm, "LOW_OPT_UNROLLED", 50)
    a = np.linspace(0.1, 1.0, 9)
    big = compile([x, y], sp.Matrix(8, 8, lambda i, j: x * (i + 1) + y * j))  # 64 values
    np.testing.assert_array_equal(big(a, 2.0)[:, 4, 5], a * 5 + 10)
    small = compile([x, y], sp.Matrix(5, 5, lambda i, j: x * (i + 1) + y * j))
    np.testing.assert_array_equal(small(a, 2.0)[:, 4, 3], a * 5 + 6)
    listed = compile([x, y], [x * k + y for k in range(70)])  # through tables
    np.testing.assert_array_equal(listed(a, 2.0)[69], a * 69 + 2)
    assert seen == [("-O1",), (), ()]


@pytest.mark.parametrize("state", [(0.75, 2.0), (np.float64(0.75), 2.0), (np.array(0.75), np.array(2.0)), (1, 2),
                                   (np.float32(0.75), 2), (np.float32(0.75), np.float64(2))])
def test_a_one_state_call_gives_numpy_scalars_for_scalar_outputs_whatever_the_argument_types(state):
    """As numpy's functions return 0-d results: np.float64 (np.float32 where numpy's promotion of the arguments
    gives float32; np.bool_ for truth values), lists and single outputs alike; matrices stay arrays,
    derivatives stay arrays of len(wrt)."""
    real = np.result_type(*state).type if np.float32 in map(type, state) else np.float64
    single, listed = compile([x, y], x * y + 1), compile([x, y], [x * y, x > y, sp.Matrix([x, y])])
    value = single(*state)
    assert type(value) is real and value == float(state[0]) * float(state[1]) + 1
    product, greater, column = listed(*state)
    assert type(product) is real and type(greater) is np.bool_ and column.shape == (2, 1) and column.dtype == real
    (v, jac) = compile([x, y], x * y, wrt=(x,))(*state)
    assert type(v) is real and jac.shape == (1,) and jac[0] == float(state[1]) and jac.dtype == real

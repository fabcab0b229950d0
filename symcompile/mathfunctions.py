"""The one table of the functions symcompile compiles: `TABLE`, one `Function` per sympy class.

Each entry says how its class is compiled, so that adding a function touches this file alone:

- `arity`: the numbers of arguments the class may have;
- `c`: the scalar C function the printer calls (libm's, or one of our helpers in emit/csrc/scalar/), or
  `scipy`: a loop of one of scipy.special's ufuncs, `(module, ufunc, loop types, output)`, the very C
  function `lambdify(modules=["scipy", "numpy"])` ends in (emit/printer.py prints `symc_sp_<ufunc>`,
  the kernel's table of loop pointers is set when the library is loaded: jit/scipy_loops.py);
- `vector`: the form on SIMD blocks (emit/vector.py): `"mvec"` glibc's libmvec where the build has it,
  else libm lane by lane; `"lanes"` the scalar function lane by lane; `"own"` the hand-written helper
  `vc` (emit/csrc/vector/); `"scipy"` the ufunc loop called once on the block's lanes;
- `rewrite`: instead of a C form, the expression lambdify's printer evaluates in its place, over
  other entries (`cot(x)` is `1/tan(x)`, `factorial(x)` scipy's `gamma(x + 1)` with its special
  values), lowered in its place by the front end (expressions/front.py);
- `partials`: the derivative rule (passes/derivatives.py): `(f, *args) → one partial derivative per
  argument`, each an expression over entries of this table, or None where there is no rule (a
  Bessel function's order); `ZERO` for the step functions; no rule at all means SymPy's own
  `fdiff`, when what it gives is made of entries of this table;
- `c_args`: the arguments as the C form takes them (Heaviside's default 1/2, lpmv's order).

Classes symcompile refuses on purpose are in `REFUSED`, with the reason the error gives.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib.util
import sys
from collections.abc import Callable

import sympy as sp
from sympy.codegen import cfunctions as cf
from sympy.codegen import numpy_nodes as nn
from sympy.codegen import scipy_nodes as sn
from sympy.functions.elementary.piecewise import ExprCondPair

from symcompile.sinsign import SinSign


@dataclasses.dataclass(frozen=True)
class Function:
    cls: type
    arity: tuple[int, ...] = (1,)
    c: str = ""
    vector: str = ""  # "mvec", "lanes", "own" (`vc`), "scipy"; "" for a rewrite
    vc: str = ""
    scipy: tuple[str, str, str, int] | None = None  # (module, ufunc, loop types "dd->d", output)
    rewrite: Callable[..., sp.Basic] | None = None
    partials: Callable[..., tuple[sp.Basic | None, ...]] | None = None
    c_args: Callable[[tuple[sp.Basic, ...]], tuple[sp.Basic, ...]] | None = None

    @property
    def name(self) -> str:
        return self.cls.__name__


def ZERO(f: sp.Basic, *args: sp.Basic) -> tuple[sp.Basic, ...]:
    """The partials of a function constant between its jumps."""
    return (sp.S.Zero,) * len(args)


# --- scipy.special's functions that SymPy has no class for, as lambdify's printer calls them ---------------
class ScipyFunction(sp.Function):
    """A scipy.special ufunc as a sympy function that never evaluates (printed as its C loop)."""

    @classmethod
    def eval(cls, *args):
        return None


class scipy_gamma(ScipyFunction):  # noqa: N801 - named as lambdify's scipy.special.gamma
    nargs = 1


class scipy_psi(ScipyFunction):  # noqa: N801
    nargs = 1


class scipy_gammainc(ScipyFunction):  # noqa: N801
    nargs = 2


class scipy_gammaincc(ScipyFunction):  # noqa: N801
    nargs = 2


class scipy_betainc(ScipyFunction):  # noqa: N801
    nargs = 3


class scipy_spherical_jn(ScipyFunction):  # noqa: N801 - scipy's _spherical_jn(long(n), z)
    nargs = 2


class scipy_spherical_yn(ScipyFunction):  # noqa: N801
    nargs = 2


class scipy_eval_hermite(ScipyFunction):  # noqa: N801 - eval_hermite(long(n), x)
    nargs = 2


class scipy_riemann_zeta(ScipyFunction):  # noqa: N801
    nargs = 1


class scipy_hurwitz_zeta(ScipyFunction):  # noqa: N801
    nargs = 2


def _sp(ufunc: str, types: str, output: int = 0, module: str = "scipy.special") -> tuple[str, str, str, int]:
    return (module, ufunc, types, output)


_UF, _SU = "scipy.special._ufuncs", "scipy.special._special_ufuncs"
pi = sp.pi


def _reciprocal(of: type) -> Callable[..., sp.Basic]:
    return lambda x: sp.Pow(of(x, evaluate=False), -1, evaluate=False)


def _of_reciprocal(of: type) -> Callable[..., sp.Basic]:
    return lambda x: of(sp.Pow(x, -1, evaluate=False), evaluate=False)


def _polygamma(n: sp.Basic, x: sp.Basic) -> sp.Basic:
    # scipy.special.polygamma: where(n == 0, psi(x), (-1.0)**(n+1) * gamma(n+1.0) * zeta(n+1, x))
    general = sp.Mul(sp.Pow(-1, n + 1, evaluate=False), scipy_gamma(n + 1), scipy_hurwitz_zeta(n + 1, x),
                     evaluate=False)
    if n.is_Number:
        return scipy_psi(x) if n == 0 else general
    return sp.Piecewise((scipy_psi(x), sp.Eq(n, 0)), (general, True), evaluate=False)


def _spherical(inner: type, sign_n_even: int) -> Callable[..., sp.Basic]:
    """scipy.special.spherical_jn/yn (scipy >= 1.15): z >= 0 directly, else reflected onto -z with the sign
    of DLMF 10.47(v), taken from n as given (`n % 2 == 0` of a float order), the order cast to a long."""
    def reflected(n: sp.Basic, z: sp.Basic) -> sp.Basic:
        sign = sp.Piecewise((sign_n_even, sp.Eq(sp.Mod(n, 2, evaluate=False), 0)), (-sign_n_even, True),
                            evaluate=False)
        return sp.Piecewise((inner(n, z), z >= 0), (inner(n, -z) * sign, True), evaluate=False)
    return reflected


def _hermite(n: sp.Basic, x: sp.Basic) -> sp.Basic:
    # scipy's eval_hermite has an integer loop only (lambdify raises for a float degree): NaN off the integers
    return sp.Piecewise((scipy_eval_hermite(n, x), sp.Eq(sp.floor(n), n)), (sp.nan, True), evaluate=False)


def _zeta(s: sp.Basic, a: sp.Basic | None = None) -> sp.Basic:
    return scipy_riemann_zeta(s) if a is None else scipy_hurwitz_zeta(s, a)


def _factorial(x: sp.Basic) -> sp.Basic:
    # scipy.special.factorial(x) of a float array: NaN stays NaN, 0 below zero, else gamma(x + 1)
    return sp.Piecewise((scipy_gamma(x + 1), x >= 0), (0, x < 0), (sp.nan, True), evaluate=False)


def _falling(x: sp.Basic, k: sp.Basic) -> sp.Basic:
    # lambdify's scipy printer: select([x >= 0, True], [gamma(x+1)/gamma(x-k+1), (-1)**k*gamma(k-x)/gamma(-x)])
    return sp.Piecewise((scipy_gamma(x + 1) / scipy_gamma(x - k + 1), x >= 0),
                        ((-1)**k * scipy_gamma(k - x) / scipy_gamma(-x), True), evaluate=False)


def _harmonic(n: sp.Basic, m: sp.Basic | None = None) -> sp.Basic:
    # lambdify's scipy printer prints harmonic's rewrite as zeta (polygamma(0, n + 1) + EulerGamma, ...)
    return (sp.harmonic(n) if m is None else sp.harmonic(n, m))._eval_rewrite_as_zeta(n, *(() if m is None else (m,)))


def _sinc_partials(f: sp.Basic, x: sp.Basic) -> tuple[sp.Basic, ...]:
    return (sp.Piecewise((sp.S.Zero, sp.Eq(x, 0)), ((sp.cos(x) - f) / x, True), evaluate=False),)


def _mod_partials(f: sp.Basic, x: sp.Basic, y: sp.Basic) -> tuple[sp.Basic, ...]:
    return (sp.S.One, -sp.floor(x / y))


def _logaddexp_partials(f: sp.Basic, x: sp.Basic, y: sp.Basic) -> tuple[sp.Basic, ...]:
    return (sp.exp(x - f), sp.exp(y - f))


def _logaddexp2_partials(f: sp.Basic, x: sp.Basic, y: sp.Basic) -> tuple[sp.Basic, ...]:
    return (cf.exp2(x - f), cf.exp2(y - f))


def _nested(cls: type) -> Callable[..., sp.Basic]:
    # numpy's reduce(minimum, [a, b, c]): minimum(minimum(a, b), c)
    def fold(*args: sp.Basic) -> sp.Basic:
        out = args[0]
        for a in args[1:]:
            out = cls(out, a, evaluate=False)
        return out
    return fold


def _x_only(rule: Callable[..., sp.Basic]) -> Callable[..., tuple[sp.Basic | None, ...]]:
    """Partials of f(order…, x): no rule for the orders, `rule(f, *args)` for x (the last argument)."""
    return lambda f, *args: (*(None,) * (len(args) - 1), rule(f, *args))


_BESSEL_J = lambda f, n, x: (sp.besselj(n - 1, x) - sp.besselj(n + 1, x)) / 2  # noqa: E731
_BESSEL_Y = lambda f, n, x: (sp.bessely(n - 1, x) - sp.bessely(n + 1, x)) / 2  # noqa: E731
_BESSEL_I = lambda f, n, x: (sp.besseli(n - 1, x) + sp.besseli(n + 1, x)) / 2  # noqa: E731
_BESSEL_K = lambda f, n, x: -(sp.besselk(n - 1, x) + sp.besselk(n + 1, x)) / 2  # noqa: E731

TABLE_ENTRIES: tuple[Function, ...] = (
    # libm, and libmvec on blocks; this order is the vector helpers' order in a kernel's text
    Function(sp.sin, c="sin", vector="mvec", partials=lambda f, x: (sp.cos(x),)),
    Function(sp.cos, c="cos", vector="mvec", partials=lambda f, x: (-sp.sin(x),)),
    Function(sp.tan, c="tan", vector="mvec", partials=lambda f, x: (1 + f**2,)),
    Function(sp.asin, c="asin", vector="mvec", partials=lambda f, x: (1 / sp.sqrt(1 - x**2),)),
    Function(sp.acos, c="acos", vector="mvec", partials=lambda f, x: (-1 / sp.sqrt(1 - x**2),)),
    Function(sp.atan, c="atan", vector="mvec", partials=lambda f, x: (1 / (1 + x**2),)),
    Function(sp.sinh, c="sinh", vector="mvec", partials=lambda f, x: (sp.cosh(x),)),
    Function(sp.cosh, c="cosh", vector="mvec", partials=lambda f, x: (sp.sinh(x),)),
    Function(sp.tanh, c="tanh", vector="mvec", partials=lambda f, x: (1 - f**2,)),
    Function(sp.asinh, c="asinh", vector="mvec", partials=lambda f, x: (1 / sp.sqrt(x**2 + 1),)),
    Function(sp.acosh, c="acosh", vector="mvec", partials=lambda f, x: (1 / sp.sqrt(x**2 - 1),)),
    Function(sp.atanh, c="atanh", vector="mvec", partials=lambda f, x: (1 / (1 - x**2),)),
    Function(sp.exp, c="exp", vector="mvec", partials=lambda f, x: (f,)),
    Function(sp.log, c="log", vector="mvec", partials=lambda f, x: (1 / x,)),
    Function(sp.erf, c="erf", vector="mvec", partials=lambda f, x: (2 / sp.sqrt(pi) * sp.exp(-x**2),)),
    Function(sp.erfc, c="erfc", vector="mvec", partials=lambda f, x: (-2 / sp.sqrt(pi) * sp.exp(-x**2),)),
    Function(sp.gamma, c="tgamma", vector="lanes", partials=lambda f, x: (f * scipy_psi(x),)),
    Function(sp.loggamma, c="symc_lgamma", vector="lanes", partials=lambda f, x: (scipy_psi(x),)),
    Function(sp.atan2, arity=(2,), c="atan2", vector="mvec",
             partials=lambda f, y, x: (x / (x**2 + y**2), -y / (x**2 + y**2))),
    # sympy.codegen.cfunctions: C99's own functions
    Function(cf.expm1, c="expm1", vector="mvec", partials=lambda f, x: (sp.exp(x),)),
    Function(cf.log1p, c="log1p", vector="mvec", partials=lambda f, x: (1 / (x + 1),)),
    Function(cf.exp2, c="exp2", vector="mvec", partials=lambda f, x: (f * sp.log(2),)),
    Function(cf.log2, c="log2", vector="mvec", partials=lambda f, x: (1 / (x * sp.log(2)),)),
    Function(cf.log10, c="log10", vector="mvec", partials=lambda f, x: (1 / (x * sp.log(10)),)),
    Function(cf.Cbrt, c="cbrt", vector="mvec", partials=lambda f, x: (1 / (3 * f**2),)),
    Function(cf.hypot, arity=(2,), c="hypot", vector="mvec", partials=lambda f, x, y: (x / f, y / f)),
    Function(cf.fma, arity=(3,), c="fma", vector="lanes", partials=lambda f, x, y, z: (y, x, sp.S.One)),
    Function(cf.Sqrt, rewrite=lambda x: sp.Pow(x, sp.S.Half, evaluate=False)),
    # our helpers (emit/csrc/scalar/, emit/csrc/vector/)
    Function(sp.Abs, c="fabs", vector="own", vc="vabs", partials=lambda f, x: (sp.sign(x),)),
    Function(sp.sign, c="symc_sign", vector="own", vc="vsign", partials=ZERO),
    Function(sp.floor, c="floor", vector="own", vc="vfloor", partials=ZERO),
    Function(sp.ceiling, c="ceil", vector="own", vc="vceil", partials=ZERO),
    Function(sp.Heaviside, arity=(1, 2), c="symc_heaviside", vector="own", vc="vheaviside", partials=ZERO,
             c_args=lambda args: (args[0], args[1] if len(args) > 1 else sp.S.Half)),
    Function(SinSign, c="symc_sinsign", vector="own", vc="vsinsign", partials=ZERO),
    Function(sp.sinc, c="symc_sinc", vector="lanes", partials=_sinc_partials),
    Function(sp.Mod, arity=(2,), c="symc_mod", vector="lanes", partials=_mod_partials),
    Function(nn.logaddexp, arity=(2,), c="symc_logaddexp", vector="lanes", partials=_logaddexp_partials),
    Function(nn.logaddexp2, arity=(2,), c="symc_logaddexp2", vector="lanes", partials=_logaddexp2_partials),
    # the forms lambdify's numpy printer uses for cot … acsc, and the direct reciprocals of tanh, cosh, sinh for
    # coth, sech, csch (lambdify's exp forms overflow)
    Function(sp.cot, rewrite=_reciprocal(sp.tan)),
    Function(sp.sec, rewrite=_reciprocal(sp.cos)),
    Function(sp.csc, rewrite=_reciprocal(sp.sin)),
    Function(sp.coth, rewrite=_reciprocal(sp.tanh)),
    Function(sp.sech, rewrite=_reciprocal(sp.cosh)),
    Function(sp.csch, rewrite=_reciprocal(sp.sinh)),
    Function(sp.acot, rewrite=_of_reciprocal(sp.atan)),
    Function(sp.asec, rewrite=_of_reciprocal(sp.acos)),
    Function(sp.acsc, rewrite=_of_reciprocal(sp.asin)),
    Function(sp.acoth, rewrite=_of_reciprocal(sp.atanh)),
    Function(sp.asech, rewrite=_of_reciprocal(sp.acosh)),
    Function(sp.acsch, rewrite=_of_reciprocal(sp.asinh)),
    Function(nn.minimum, arity=tuple(range(1, 65)), rewrite=_nested(sp.Min)),  # minimum(x): x, as lambdify
    Function(nn.maximum, arity=tuple(range(1, 65)), rewrite=_nested(sp.Max)),
    Function(sp.erf2, arity=(2,), rewrite=lambda x, y: sp.Add(sp.erf(y), -sp.erf(x), evaluate=False)),
    # scipy.special, as lambdify(modules=["scipy", "numpy"]) evaluates them
    Function(sp.besselj, arity=(2,), scipy=_sp("jv", "dd->d"), vector="scipy", partials=_x_only(_BESSEL_J)),
    Function(sp.bessely, arity=(2,), scipy=_sp("yv", "dd->d"), vector="scipy", partials=_x_only(_BESSEL_Y)),
    Function(sp.besseli, arity=(2,), scipy=_sp("iv", "dd->d"), vector="scipy", partials=_x_only(_BESSEL_I)),
    Function(sp.besselk, arity=(2,), scipy=_sp("kv", "dd->d"), vector="scipy", partials=_x_only(_BESSEL_K)),
    Function(sp.jn, arity=(2,), rewrite=_spherical(scipy_spherical_jn, 1)),
    Function(sp.yn, arity=(2,), rewrite=_spherical(scipy_spherical_yn, -1)),
    Function(scipy_spherical_jn, arity=(2,), scipy=_sp("_spherical_jn", "ld->d", module=_SU), vector="scipy",
             partials=_x_only(lambda f, n, x: n / x * f - scipy_spherical_jn(n + 1, x))),
    Function(scipy_spherical_yn, arity=(2,), scipy=_sp("_spherical_yn", "ld->d", module=_SU), vector="scipy",
             partials=_x_only(lambda f, n, x: n / x * f - scipy_spherical_yn(n + 1, x))),
    Function(sp.airyai, scipy=_sp("airy", "d->dddd", 0), vector="scipy", partials=lambda f, x: (sp.airyaiprime(x),)),
    Function(sp.airyaiprime, scipy=_sp("airy", "d->dddd", 1), vector="scipy",
             partials=lambda f, x: (x * sp.airyai(x),)),
    Function(sp.airybi, scipy=_sp("airy", "d->dddd", 2), vector="scipy", partials=lambda f, x: (sp.airybiprime(x),)),
    Function(sp.airybiprime, scipy=_sp("airy", "d->dddd", 3), vector="scipy",
             partials=lambda f, x: (x * sp.airybi(x),)),
    Function(scipy_gamma, scipy=_sp("gamma", "d->d"), vector="scipy", partials=lambda f, x: (f * scipy_psi(x),)),
    Function(scipy_psi, scipy=_sp("psi", "d->d"), vector="scipy",
             partials=lambda f, x: (scipy_hurwitz_zeta(2, x),)),  # polygamma(1, x) = gamma(2)·zeta(2, x)
    Function(scipy_gammainc, arity=(2,), scipy=_sp("gammainc", "dd->d"), vector="scipy",
             partials=lambda f, a, x: (None, x**(a - 1) * sp.exp(-x) / scipy_gamma(a))),
    Function(scipy_gammaincc, arity=(2,), scipy=_sp("gammaincc", "dd->d"), vector="scipy",
             partials=lambda f, a, x: (None, -x**(a - 1) * sp.exp(-x) / scipy_gamma(a))),
    Function(scipy_betainc, arity=(3,), scipy=_sp("betainc", "ddd->d"), vector="scipy",
             partials=lambda f, a, b, x: (None, None, x**(a - 1) * (1 - x)**(b - 1) / sp.beta(a, b))),
    Function(scipy_riemann_zeta, scipy=_sp("_riemann_zeta", "d->d", module=_UF), vector="scipy",
             partials=lambda f, s: (None,)),
    Function(scipy_hurwitz_zeta, arity=(2,), scipy=_sp("_zeta", "dd->d", module=_UF), vector="scipy",
             partials=lambda f, s, a: (None, -s * scipy_hurwitz_zeta(s + 1, a))),
    Function(sp.beta, arity=(2,), scipy=_sp("beta", "dd->d"), vector="scipy",
             partials=lambda f, a, b: (f * (scipy_psi(a) - scipy_psi(a + b)), f * (scipy_psi(b) - scipy_psi(a + b)))),
    Function(sp.Ei, scipy=_sp("expi", "d->d"), vector="scipy", partials=lambda f, x: (sp.exp(x) / x,)),
    Function(sp.Si, scipy=_sp("sici", "d->dd", 0), vector="scipy", partials=lambda f, x: (sp.sin(x) / x,)),
    Function(sp.Ci, scipy=_sp("sici", "d->dd", 1), vector="scipy", partials=lambda f, x: (sp.cos(x) / x,)),
    Function(sp.Shi, scipy=_sp("shichi", "d->dd", 0), vector="scipy", partials=lambda f, x: (sp.sinh(x) / x,)),
    Function(sp.Chi, scipy=_sp("shichi", "d->dd", 1), vector="scipy", partials=lambda f, x: (sp.cosh(x) / x,)),
    Function(sp.fresnels, scipy=_sp("fresnel", "d->dd", 0), vector="scipy",
             partials=lambda f, x: (sp.sin(pi * x**2 / 2),)),
    Function(sp.fresnelc, scipy=_sp("fresnel", "d->dd", 1), vector="scipy",
             partials=lambda f, x: (sp.cos(pi * x**2 / 2),)),
    Function(sp.elliptic_k, scipy=_sp("ellipk", "d->d"), vector="scipy",
             partials=lambda f, m: ((sp.elliptic_e(m) - (1 - m) * f) / (2 * m * (1 - m)),)),
    Function(sp.elliptic_e, arity=(1, 2), rewrite=lambda *a: _elliptic_e(*a)),
    Function(sp.elliptic_f, arity=(2,), scipy=_sp("ellipkinc", "dd->d"), vector="scipy",
             partials=lambda f, z, m: (1 / sp.sqrt(1 - m * sp.sin(z)**2),
                                       sp.elliptic_e(z, m) / (2 * m * (1 - m)) - f / (2 * m)
                                       - sp.sin(2 * z) / (4 * (1 - m) * sp.sqrt(1 - m * sp.sin(z)**2)))),
    Function(sp.erfinv, scipy=_sp("erfinv", "d->d"), vector="scipy",
             partials=lambda f, x: (sp.sqrt(pi) / 2 * sp.exp(f**2),)),
    Function(sp.erfcinv, scipy=_sp("erfcinv", "d->d"), vector="scipy",
             partials=lambda f, x: (-sp.sqrt(pi) / 2 * sp.exp(f**2),)),
    Function(sp.erfi, scipy=_sp("erfi", "d->d"), vector="scipy",
             partials=lambda f, x: (2 / sp.sqrt(pi) * sp.exp(x**2),)),
    Function(sp.legendre, arity=(2,), scipy=_sp("eval_legendre", "dd->d"), vector="scipy",
             partials=_x_only(lambda f, n, x: n * (x * f - sp.legendre(n - 1, x)) / (x**2 - 1))),
    Function(sp.chebyshevt, arity=(2,), scipy=_sp("eval_chebyt", "dd->d"), vector="scipy",
             partials=_x_only(lambda f, n, x: n * sp.chebyshevu(n - 1, x))),
    Function(sp.chebyshevu, arity=(2,), scipy=_sp("eval_chebyu", "dd->d"), vector="scipy",
             partials=_x_only(lambda f, n, x: ((n + 1) * sp.chebyshevt(n + 1, x) - x * f) / (x**2 - 1))),
    Function(sp.hermite, arity=(2,), rewrite=_hermite),
    Function(scipy_eval_hermite, arity=(2,), scipy=_sp("eval_hermite", "ld->d"), vector="scipy",
             partials=_x_only(lambda f, n, x: 2 * n * scipy_eval_hermite(n - 1, x))),
    Function(sp.laguerre, arity=(2,), scipy=_sp("eval_laguerre", "dd->d"), vector="scipy",
             partials=_x_only(lambda f, n, x: -sp.assoc_laguerre(n - 1, 1, x))),
    Function(sp.assoc_laguerre, arity=(3,), scipy=_sp("eval_genlaguerre", "ddd->d"), vector="scipy",
             partials=_x_only(lambda f, n, a, x: -sp.assoc_laguerre(n - 1, a + 1, x))),
    Function(sp.gegenbauer, arity=(3,), scipy=_sp("eval_gegenbauer", "ddd->d"), vector="scipy",
             partials=_x_only(lambda f, n, a, x: 2 * a * sp.gegenbauer(n - 1, a + 1, x))),
    Function(sp.jacobi, arity=(4,), scipy=_sp("eval_jacobi", "dddd->d"), vector="scipy",
             partials=_x_only(lambda f, n, a, b, x: (a + b + n + 1) / 2 * sp.jacobi(n - 1, a + 1, b + 1, x))),
    Function(sp.assoc_legendre, arity=(3,), scipy=_sp("lpmv", "ddd->d"), vector="scipy",
             c_args=lambda args: (args[1], args[0], args[2]),  # lpmv(m, n, x)
             partials=lambda f, n, m, x: (None, None, (n * x * f - (n + m) * sp.assoc_legendre(n - 1, m, x))
                                          / (x**2 - 1))),
    Function(sp.RisingFactorial, arity=(2,), scipy=_sp("poch", "dd->d"), vector="scipy",
             partials=lambda f, x, k: (f * (scipy_psi(x + k) - scipy_psi(x)), f * scipy_psi(x + k))),
    Function(sn.cosm1, scipy=_sp("cosm1", "d->d"), vector="scipy", partials=lambda f, x: (-sp.sin(x),)),
    Function(sn.powm1, arity=(2,), scipy=_sp("powm1", "dd->d"), vector="scipy",
             partials=lambda f, x, y: (y * x**(y - 1), (f + 1) * sp.log(x))),
    # rewrites into the scipy functions above, as lambdify's scipy printer prints them
    Function(sp.polygamma, arity=(2,), rewrite=_polygamma),
    Function(sp.zeta, arity=(1, 2), rewrite=_zeta),
    Function(sp.uppergamma, arity=(2,), rewrite=lambda a, x: scipy_gamma(a) * scipy_gammaincc(a, x)),
    Function(sp.lowergamma, arity=(2,), rewrite=lambda a, x: scipy_gamma(a) * scipy_gammainc(a, x)),
    Function(sp.betainc, arity=(4,),
             rewrite=lambda a, b, x1, x2: (scipy_betainc(a, b, x2) - scipy_betainc(a, b, x1)) * sp.beta(a, b)),
    Function(sp.betainc_regularized, arity=(4,),
             rewrite=lambda a, b, x1, x2: scipy_betainc(a, b, x2) - scipy_betainc(a, b, x1)),
    Function(sp.factorial, rewrite=_factorial),
    Function(sp.binomial, arity=(2,), rewrite=lambda n, k: scipy_gamma(n + 1) / (scipy_gamma(k + 1)
                                                                               * scipy_gamma(n - k + 1))),
    Function(sp.FallingFactorial, arity=(2,), rewrite=_falling),
    Function(sp.harmonic, arity=(1, 2), rewrite=_harmonic),
)


class _elliptic_e_complete(ScipyFunction):  # noqa: N801 - scipy's ellipe(m)
    nargs = 1


class _elliptic_e_incomplete(ScipyFunction):  # noqa: N801 - scipy's ellipeinc(phi, m)
    nargs = 2


def _elliptic_e(z: sp.Basic, m: sp.Basic | None = None) -> sp.Basic:
    # SymPy's elliptic_e(m) and elliptic_e(z, m) take the parameter m, as scipy's ellipe and ellipeinc do
    return _elliptic_e_complete(z) if m is None else _elliptic_e_incomplete(z, m)


TABLE_ENTRIES += (
    Function(_elliptic_e_complete, scipy=_sp("ellipe", "d->d"), vector="scipy",
             partials=lambda f, m: ((f - sp.elliptic_k(m)) / (2 * m),)),
    Function(_elliptic_e_incomplete, arity=(2,), scipy=_sp("ellipeinc", "dd->d"), vector="scipy",
             partials=lambda f, z, m: (sp.sqrt(1 - m * sp.sin(z)**2), (f - sp.elliptic_f(z, m)) / (2 * m))),
)

TABLE: dict[type, Function] = {f.cls: f for f in TABLE_ENTRIES}

# Complex arguments: the ufunc loop lambdify's numpy/scipy call ends in for them, `(module, ufunc, types,
# output)` — numpy's own complex loops for the elementary functions, scipy.special's for the special ones
# (passes/complex_parts.py calls them on (re, im) pairs; emit/printer.py prints the call)
_NP = "numpy"
COMPLEX: dict[type, tuple[str, str, str, int]] = {
    sp.exp: (_NP, "exp", "D->D", 0), sp.log: (_NP, "log", "D->D", 0),
    sp.sin: (_NP, "sin", "D->D", 0), sp.cos: (_NP, "cos", "D->D", 0), sp.tan: (_NP, "tan", "D->D", 0),
    sp.sinh: (_NP, "sinh", "D->D", 0), sp.cosh: (_NP, "cosh", "D->D", 0), sp.tanh: (_NP, "tanh", "D->D", 0),
    sp.asin: (_NP, "arcsin", "D->D", 0), sp.acos: (_NP, "arccos", "D->D", 0),
    sp.atan: (_NP, "arctan", "D->D", 0), sp.asinh: (_NP, "arcsinh", "D->D", 0),
    sp.acosh: (_NP, "arccosh", "D->D", 0), sp.atanh: (_NP, "arctanh", "D->D", 0),
    sp.erf: _sp("erf", "D->D"), sp.erfc: _sp("erfc", "D->D"), sp.erfi: _sp("erfi", "D->D"),
    sp.gamma: _sp("gamma", "D->D"), scipy_gamma: _sp("gamma", "D->D"), scipy_psi: _sp("psi", "D->D"),
    sp.Ei: _sp("expi", "D->D"), sp.Si: _sp("sici", "D->DD", 0), sp.Ci: _sp("sici", "D->DD", 1),
    sp.Shi: _sp("shichi", "D->DD", 0), sp.Chi: _sp("shichi", "D->DD", 1),
    sp.fresnels: _sp("fresnel", "D->DD", 0), sp.fresnelc: _sp("fresnel", "D->DD", 1),
    sp.besselj: _sp("jv", "dD->D"), sp.bessely: _sp("yv", "dD->D"), sp.besseli: _sp("iv", "dD->D"),
    sp.besselk: _sp("kv", "dD->D"),
    sp.airyai: _sp("airy", "D->DDDD", 0), sp.airyaiprime: _sp("airy", "D->DDDD", 1),
    sp.airybi: _sp("airy", "D->DDDD", 2), sp.airybiprime: _sp("airy", "D->DDDD", 3),
    sp.legendre: _sp("eval_legendre", "dD->D"), sp.chebyshevt: _sp("eval_chebyt", "dD->D"),
    sp.chebyshevu: _sp("eval_chebyu", "dD->D"), sp.laguerre: _sp("eval_laguerre", "dD->D"),
    sp.assoc_laguerre: _sp("eval_genlaguerre", "ddD->D"), sp.gegenbauer: _sp("eval_gegenbauer", "ddD->D"),
    sp.jacobi: _sp("eval_jacobi", "dddD->D"),
}
# a complex power and square root: numpy's power and sqrt
COMPLEX_POWER, COMPLEX_SQRT = (_NP, "power", "DD->D", 0), (_NP, "sqrt", "D->D", 0)
# complex-valued even of real arguments, as lambdify's scipy gives them: the loop and its arguments from
# the sympy ones (scipy.special.lambertw(z, k=0, tol=1e-8) is _lambertw(z, long(k), tol))
ALWAYS_COMPLEX: dict[type, tuple[tuple[str, str, str, int], Callable[..., tuple]]] = {
    sp.LambertW: (_sp("_lambertw", "Dld->D", module=_UF),
                  lambda z, k=sp.S.Zero: (z, k, sp.Float(1e-8))),
}


REFUSED: dict[type, str] = {
    nn.amin: "numpy's amin(x, axis=None) reduces over the whole array, which an element-wise kernel does not do",
    nn.amax: "numpy's amax(x, axis=None) reduces over the whole array, which an element-wise kernel does not do",
    sp.elliptic_pi: "scipy.special has no elliptic integral of the third kind (lambdify cannot evaluate it either)",
}

SCIPY_EXTRA = "pip install 'symcompile[special]'"


# classes whose constructor takes no `evaluate=` (and do not evaluate anyway)
_NO_EVALUATE = (nn.logaddexp, nn.logaddexp2, sp.betainc_regularized)


def make(cls: type, *args: sp.Basic) -> sp.Basic:
    """`cls(*args)` as it stands, unevaluated."""
    return cls(*args) if cls in _NO_EVALUATE else cls(*args, evaluate=False)


def supported_names() -> list[str]:
    """The sympy names compile() accepts, in the table's order (for messages and docs)."""
    return [f.name for f in TABLE_ENTRIES if not issubclass(f.cls, ScipyFunction) and f.cls is not SinSign]


def scipy_available() -> bool:
    """Whether scipy can be imported (asked without importing it)."""
    if "scipy" in sys.modules:
        return sys.modules["scipy"] is not None
    return _scipy_findable()


@functools.cache
def _scipy_findable() -> bool:
    return importlib.util.find_spec("scipy") is not None


def lowered(expr: sp.Basic) -> sp.Basic:
    """`expr` with every rewritten function replaced by its rewrite, all the way down (a small expression)."""
    if not expr.args or isinstance(expr, sp.Symbol):
        return expr
    args = tuple(lowered(a) for a in expr.args)
    f = TABLE.get(type(expr))
    if f is not None and f.rewrite is not None:
        return lowered(f.rewrite(*args))
    if args == expr.args:
        return expr
    return expr.func(*args) if isinstance(expr, ExprCondPair) else make(expr.func, *args)


@functools.cache
def _dummy_call(cls: type, n: int) -> tuple[sp.Basic, tuple[sp.Dummy, ...]]:
    xs = tuple(sp.Dummy(f"a{k}") for k in range(n))
    return make(cls, *xs), xs


@functools.cache
def uses_scipy(cls: type, n: int) -> bool:
    """Whether the function (with n arguments) is computed by scipy.special, directly or through its rewrite."""
    f = TABLE[cls]
    if f.scipy is not None:
        return True
    if f.rewrite is None:
        return False
    call, xs = _dummy_call(cls, n)
    return any(uses_scipy(type(g), len(g.args)) for g in lowered(f.rewrite(*xs)).atoms(sp.Function)
               if type(g) in TABLE)


def partials(node: sp.Basic) -> tuple[sp.Basic | None, ...]:
    """d node / d argument for each argument, lowered (None where there is no rule)."""
    f = TABLE[type(node)]
    if f.partials is None:
        raise ValueError(f"no derivative rule for {f.name}")
    return tuple(None if p is None else lowered(sp.sympify(p)) for p in f.partials(node, *node.args))


@functools.cache
def derivative_uses_scipy(cls: type, n: int) -> bool:
    """Whether a derivative of the function (n arguments) calls scipy.special (gamma's: psi)."""
    f = TABLE[cls]
    call, xs = _dummy_call(cls, n)
    if f.rewrite is not None:
        return any(derivative_uses_scipy(type(g), len(g.args)) for g in _function_nodes(lowered(f.rewrite(*xs))))
    rules = f.partials(call, *xs) if f.partials is not None else ()
    return any(uses_scipy(type(g), len(g.args)) for p in rules if p is not None
               for g in _function_nodes(lowered(sp.sympify(p))))


@functools.cache
def missing_derivative(cls: type, varying: tuple[bool, ...]) -> str | None:
    """Why `cls` of arguments that vary (True) with a `wrt` parameter has no derivative, or None."""
    f = TABLE[cls]
    call, xs = _dummy_call(cls, len(varying))
    if f.rewrite is not None:
        body = f.rewrite(*xs)
        for g in _function_nodes(body):
            why = missing_derivative(type(g), tuple(bool(a.free_symbols & {x for x, v in zip(xs, varying) if v})
                                                    for a in g.args))
            if why:
                return f"{f.name}: {why}"
        return None
    rules = f.partials(call, *xs) if f.partials is not None else (None,) * len(xs)
    names = _ARGUMENT_NAMES.get(cls, ())
    for k, (rule, v) in enumerate(zip(rules, varying)):
        if v and rule is None:
            what = names[k] if k < len(names) else f"argument {k + 1}"
            return f"{f.name} has no derivative with respect to its {what}"
    return None


def _function_nodes(expr: sp.Basic) -> list[sp.Basic]:
    out, stack = [], [expr]
    while stack:
        e = stack.pop()
        if type(e) in TABLE:
            out.append(e)
        stack.extend(e.args)
    return out


_ARGUMENT_NAMES: dict[type, tuple[str, ...]] = {
    **{c: ("order",) for c in (sp.besselj, sp.bessely, sp.besseli, sp.besselk, scipy_spherical_jn,
                               scipy_spherical_yn)},
    **{c: ("degree",) for c in (sp.legendre, sp.chebyshevt, sp.chebyshevu, scipy_eval_hermite, sp.laguerre)},
    sp.assoc_laguerre: ("degree", "parameter alpha"), sp.gegenbauer: ("degree", "parameter alpha"),
    sp.jacobi: ("degree", "parameter alpha", "parameter beta"),
    sp.assoc_legendre: ("degree", "order"),
    scipy_gammainc: ("first argument (a)",), scipy_gammaincc: ("first argument (a)",),
    scipy_betainc: ("parameter a", "parameter b"),
    scipy_riemann_zeta: ("argument s",), scipy_hurwitz_zeta: ("exponent s",),

}

"""The C99 printer of symcompile: sympy's `C99CodePrinter` with four overrides.

Overrides (everything else is sympy's stock printing):

- ``_print_Piecewise``: one compact nested ternary ``(c0 ? e0 : (c1 ? e1 : e2))``
  on one line, instead of the stock multi-line layout.
- ``_print_Pow``: small integer exponents become products (``x*x*x``) and
  negative ones ``1.0/(…)``, both exactly rounded like the oracle's numpy
  products, where ``pow(x, 3)`` would be a libm call; ``x**(1/2)`` is ``sqrt``
  and ``x**(-1/2)`` ``1.0/sqrt(x)``; other exponents stay ``pow``.
- ``_print_Max`` / ``_print_Min``: ``symc_max`` / ``symc_min``, which propagate
  NaN like numpy's ``maximum``.  C's ``fmax(0, NaN)`` is 0 and would silently
  swallow the NaNs that the raw assembly (SPEC §8) exists to show.
- a symbolic exponent (the shininess) prints as ``symc_pow``: an integer
  exponent up to 1024 is done by repeated squaring (a few multiplies instead of
  a libm ``pow``; within a few ulp of it), any other exponent calls ``pow``.
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE

MAX_UNROLLED_POWER = 8

# The helpers the overrides call; emitted once at the top of every kernel.
HELPERS = """\
static inline double symc_max(double a, double b)
{
    /* NaN-propagating max (numpy.maximum semantics); fmax() would drop a NaN. */
    if (a != a || b != b) return a + b;
    return a > b ? a : b;
}

static inline double symc_min(double a, double b)
{
    if (a != a || b != b) return a + b;
    return a < b ? a : b;
}

static inline double symc_pow(double x, double y)
{
    /* x**y; integer y in [1, 1024] by binary powering, which beats pow() several-fold */
    if (y >= 1.0 && y <= 1024.0 && y == (double)(int)y) {
        int n = (int)y;
        double result = 1.0, base = x;
        while (n) {
            if (n & 1) result *= base;
            base *= base;
            n >>= 1;
        }
        return result;
    }
    return pow(x, y);
}
"""


class SymcompileCPrinter(C99CodePrinter):
    """C99 for symcompile kernels; the overrides are listed in the module docstring."""

    def _print_Piecewise(self, expr: sp.Piecewise) -> str:
        *cases, (last_expr, last_cond) = expr.args
        if last_cond != sp.true:
            raise ValueError("Piecewise without a final True branch cannot be printed as C")
        text = self._operand(last_expr)
        for value, cond in reversed(cases):
            text = self._select(cond, value, text)
        return text

    def _select(self, cond: sp.Basic, value: sp.Basic, otherwise: str) -> str:
        return f"({self._print(cond)} ? {self._print(value)} : {otherwise})"

    def _print_Pow(self, expr: sp.Pow) -> str:
        base, exp = expr.args
        if exp.is_Integer and 1 <= abs(int(exp)) <= MAX_UNROLLED_POWER:
            factor = self.parenthesize(base, PRECEDENCE["Mul"])
            product = "*".join([factor] * abs(int(exp)))
            return product if exp > 0 else f"1.0/({product})"
        if exp == sp.Rational(1, 2):
            return f"sqrt({self._print(base)})"
        if exp == sp.Rational(-1, 2):
            return f"1.0/sqrt({self._print(base)})"
        if not exp.is_number:
            return f"symc_pow({self._print(base)}, {self._print(exp)})"
        return f"pow({self._print(base)}, {self._print(exp)})"

    MAX_FUNCTION, MIN_FUNCTION = "symc_max", "symc_min"

    def _operand(self, expr: sp.Basic) -> str:
        return self._print(expr)

    def _fold(self, name: str, args: tuple[sp.Basic, ...]) -> str:
        text = self._operand(args[-1])
        for arg in reversed(args[:-1]):
            text = f"{name}({self._operand(arg)}, {text})"
        return text

    def _print_Max(self, expr: sp.Max) -> str:
        return self._fold(self.MAX_FUNCTION, expr.args)

    def _print_Min(self, expr: sp.Min) -> str:
        return self._fold(self.MIN_FUNCTION, expr.args)


def ccode(expr: sp.Basic) -> str:
    return SymcompileCPrinter().doprint(expr)

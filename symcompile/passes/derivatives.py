"""Forward-mode derivatives of the DAG of named assignments (the chain rule per assignment).

For every parameter θ and every assignment `v = f(u₁, …)`, the tangent
`dv/dθ = Σ ∂f/∂uᵢ · duᵢ/dθ` is a new assignment over the primal values and
the operands' tangents — never `sympy.diff` of the composed tree, which
swells.  The rules are ours, not `sympy.diff`'s: a Piecewise differentiates
branch by branch under the same conditions, Max/Min by the branch they
select; every function's partial derivatives are its entry's in the one table
(symcompile/mathfunctions.py: Abs by its sign, the functions constant between
their jumps — sign, floor, ceiling, Heaviside — 0).  Truth values have no
tangent.  A tangent keeps its primal's guard: it is needed exactly where the
primal is.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import sympy as sp
from sympy.logic.boolalg import Boolean

from symcompile.ir import Assignment, Kernel, Output
from symcompile.mathfunctions import TABLE, partials


class _Tangents:
    """Tangents of expressions over symbols whose tangents are known (`dot`)."""

    def __init__(self, dot: dict[sp.Symbol, sp.Basic], named: dict[sp.Basic, sp.Symbol] | None = None):
        self.dot = dot
        self.named = named or {}  # expressions already computed under a name (the primal being differentiated)

    def of(self, expr: sp.Basic) -> sp.Basic:
        memo: dict[sp.Basic, sp.Basic] = {}
        return self._of(expr, memo)

    def _of(self, e: sp.Basic, memo: dict) -> sp.Basic:
        if e in memo:
            return memo[e]
        if isinstance(e, sp.Symbol):
            t = self.dot.get(e, sp.S.Zero)
        elif not e.args or isinstance(e, Boolean):  # numbers; truth values have no tangent
            t = sp.S.Zero
        else:
            t = self._rule(e, memo)
        memo[e] = t
        return t

    def _rule(self, e: sp.Basic, memo: dict) -> sp.Basic:
        d = lambda x: self._of(x, memo)  # noqa: E731
        a = e.args
        if isinstance(e, sp.Add):
            return sp.Add(*(d(x) for x in a))
        if isinstance(e, sp.Mul):
            terms = []
            for n, x in enumerate(a):
                dx = d(x)
                if dx != 0:
                    terms.append(sp.Mul(*a[:n], dx, *a[n + 1:]))
            return sp.Add(*terms)
        if isinstance(e, sp.Pow):
            base, exp = a
            db, de = d(base), d(exp)
            t = sp.S.Zero
            if db != 0:
                t += self._power_rule(e, base, exp) * db
            if de != 0:
                t += e * sp.log(base) * de
            return t
        if isinstance(e, sp.Piecewise):
            pairs = [(d(value), cond) for value, cond in a]
            if all(t == 0 for t, _ in pairs):
                return sp.S.Zero
            return sp.Piecewise(*pairs, evaluate=False)
        if isinstance(e, (sp.Max, sp.Min)):
            return self._select_branch(e, memo)
        if type(e) not in TABLE:
            raise ValueError(f"no derivative rule for {e.func}")
        dots = [d(x) for x in a]
        if all(t == 0 for t in dots):
            return sp.S.Zero
        terms = []
        for x, t, p in zip(a, dots, partials(e)):
            if t == 0 or p == 0:
                continue
            if p is None:
                raise ValueError(f"no derivative of {e.func} with respect to its argument {x}")
            terms.append(p * t)
        return sp.Add(*terms)

    def _power_rule(self, e: sp.Pow, base: sp.Basic, exp: sp.Basic) -> sp.Basic:
        """d base**exp / d base, from the named primal p where that saves a pow, sqrt or division.

        A normalised vector's 1/sqrt(x) has derivative −x^(−3/2)/2, which the
        vector printer can only call libmvec's pow for (six calls per pixel in a
        geometric parameter's tangent); as −p³/2 it is two multiplications.  The
        same for sqrt (1/(2p), not another sqrt) and 1/x (−p², not a division).
        Where x is 0 or ±inf these give the same infinities and zeros as x^(e−1).
        """
        p = self.named.get(e)
        if p is not None and exp == sp.Rational(-1, 2):
            return -p**3 / 2
        if p is not None and exp == sp.S.Half:
            return 1 / (2 * p)
        if p is not None and exp == sp.S.NegativeOne:
            return -p**2
        return exp * base ** (exp - 1)

    def _select_branch(self, e: sp.Basic, memo: dict) -> sp.Basic:
        """Max/Min: the tangent of the argument it selects (the first of equals)."""
        better = (lambda u, v: u >= v) if isinstance(e, sp.Max) else (lambda u, v: u <= v)
        args = e.args
        pairs = []
        for n, x in enumerate(args[:-1]):
            cond = sp.And(*(better(x, y) for y in args[n + 1:]), evaluate=False) if len(args) - n > 2 \
                else better(x, args[-1])
            pairs.append((self._of(x, memo), cond))
        pairs.append((self._of(args[-1], memo), sp.true))
        if all(t == 0 for t, _ in pairs):
            return sp.S.Zero
        return sp.Piecewise(*pairs, evaluate=False)


def forward(kernel: Kernel, wrt: Sequence[sp.Symbol], prefix: str = "d") -> tuple[Kernel, list[list[sp.Basic]]]:
    """The kernel with tangent assignments appended; per output value, its tangent per parameter.

    Returns (kernel, tangents) where tangents[v][k] is d(value v)/d(wrt[k]),
    values numbered across the outputs in order.  The kernel's outputs are
    unchanged: the caller decides how to store the tangents.
    """
    bools = kernel.bool_symbols
    dots: list[dict[sp.Symbol, sp.Basic]] = [{w: sp.S.One} for w in wrt]
    merged: list[Assignment] = []
    for a in kernel.assignments:
        merged.append(a)
        if a.is_bool or a.lhs in bools:
            continue
        for k, dot in enumerate(dots):
            t = _Tangents(dot, {a.rhs: a.lhs}).of(a.rhs)
            if t == 0:
                continue
            if not t.args:  # a number or a symbol: nothing to name
                dot[a.lhs] = t
                continue
            sym = sp.Symbol(f"{prefix}{k}_{a.lhs}")
            merged.append(Assignment(sym, t, False, a.level, a.guard))  # right after its primal
            dot[a.lhs] = sym
    tangents = [[_Tangents(dot).of(sp.sympify(v)) for dot in dots] for v in kernel.output_values()]
    return dataclasses.replace(kernel, assignments=merged), tangents


def jacobian_outputs(kernel: Kernel, tangents: list[list[sp.Basic]], suffix: str = "_jac") -> list[Output]:
    """One f64 output per value output, holding d(value)/d(wrt[k]) for each of its values, k fastest."""
    outs, n = [], 0
    for out in kernel.outputs:
        values = []
        for _ in out.values:
            values += tangents[n]
            n += 1
        outs.append(Output(out.name + suffix, tuple(values), "f64", out.optional))
    return outs

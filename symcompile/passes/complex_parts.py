"""Complex values as pairs of reals: the pass that lets every later stage stay real.

A complex-valued assignment `v = f(…)` becomes `v_re` and `v_im`; a complex input
`in_k` the two real inputs `in_k_re`, `in_k_im`; a complex output its values'
parts interleaved (re, im, re, im, …: exactly a complex128 array's memory).
What is real stays as it was, so a kernel without complex values is unchanged.
The rules are numpy's: products as `(ar·br − ai·bi, ar·bi + ai·br)`; a quotient
by a complex value by Smith's method as numpy's `divide` (a zero divisor gives
numpy's inf/nan); integer powers by repeated squaring (numpy's, up to
|n| < 100), their reciprocals for negative ones; `re`, `im`, `conjugate`, `arg`
(atan2), `Abs` (hypot); the transcendentals and special functions through the
ufunc loop numpy or scipy runs for complex arguments (`mathfunctions.COMPLEX`),
one call per part.  A real operand of a complex operation is not promoted to
(x, 0) first: `x·(a + bi)` is `(x·a, x·b)`, numpy's values wherever they are
finite (numpy's promotion makes `inf·(0 + 1i)` NaN + inf·i, this pass 0 + inf·i).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

import sympy as sp
from sympy.codegen.cfunctions import hypot, isinf, isnan

from symcompile.complexparts import Loop, complex_call
from symcompile.ir import Assignment, Kernel, Output
from symcompile.mathfunctions import ALWAYS_COMPLEX, COMPLEX, COMPLEX_POWER, COMPLEX_SQRT

Parts = tuple[sp.Basic, sp.Basic]
_ORDER = (sp.StrictLessThan, sp.LessThan, sp.StrictGreaterThan, sp.GreaterThan)
_INTEGER_POWERS = 100  # numpy's complex power by repeated squaring for |n| below this, else cpow


class ComplexError(ValueError):
    """An operation that has no complex form here (an ordering, Max, floor, …), naming it."""


def has_complex(kernel: Kernel, complex_inputs: Iterable[sp.Symbol]) -> bool:
    """Whether the pass has anything to do: a complex input, or the imaginary unit in an assignment."""
    return bool(set(complex_inputs)) or any(a.rhs.has(sp.I) for a in kernel.assignments) or any(
        sp.sympify(v).has(sp.I) for v in kernel.output_values())


class _Split:
    def __init__(self, complex_inputs: Iterable[sp.Symbol]) -> None:
        self.parts: dict[sp.Basic, Parts] = {s: (sp.Symbol(f"{s}_re"), sp.Symbol(f"{s}_im"))
                                              for s in complex_inputs}
        self.assignments: list[Assignment] = []
        self.memo: dict[sp.Basic, sp.Basic | Parts] = {}
        self.count = 0
        self.current: Assignment | None = None
        self.divisors: dict[sp.Basic, Parts] = {}  # v = b**-1 of a complex b: a product with v divides by b

    # --- naming -----------------------------------------------------------------------------
    def name(self, expr: sp.Basic, hint: str) -> sp.Basic:
        if not expr.args:
            return expr
        self.count += 1
        sym = sp.Symbol(f"{hint}_c{self.count}")
        a = self.current
        self.assignments.append(Assignment(sym, expr, False, a.level if a else 2, a.guard if a else None))
        return sym

    def pair(self, re: sp.Basic, im: sp.Basic, hint: str = "t") -> Parts:
        return self.name(re, f"{hint}re"), self.name(im, f"{hint}im")

    # --- values -----------------------------------------------------------------------------
    def value(self, e: sp.Basic) -> sp.Basic | Parts:
        """A real expression, or the (re, im) pair of a complex one."""
        if e in self.memo:
            return self.memo[e]
        if e is sp.I:
            v: sp.Basic | Parts = (sp.S.Zero, sp.S.One)
        elif e in self.parts:
            v = self.parts[e]
        elif not e.args:
            v = e
        else:
            v = self.rule(e)
        self.memo[e] = v
        return v

    def rule(self, e: sp.Basic) -> sp.Basic | Parts:
        ops = [self.value(a) for a in e.args] if not isinstance(e, sp.Piecewise) else None
        if e.func in ALWAYS_COMPLEX:  # complex-valued of real arguments too (LambertW)
            loop, arguments = ALWAYS_COMPLEX[e.func]
            return self.call(loop, list(arguments(*ops)))
        if ops is not None and not any(isinstance(o, tuple) for o in ops):
            if isinstance(e, (sp.re, sp.conjugate)):
                return ops[0]
            if isinstance(e, sp.im):
                return sp.S.Zero
            if isinstance(e, sp.arg):
                return sp.atan2(0, ops[0], evaluate=False)
            return e.func(*ops, evaluate=False) if ops != list(e.args) else e
        if isinstance(e, sp.Add):
            return self.add(ops)
        if isinstance(e, sp.Mul):  # the factors first, then each complex divisor, as numpy's a*b/c
            divisors = [self.divisors[a] for a in e.args if a in self.divisors]
            factors = [o for a, o in zip(e.args, ops) if a not in self.divisors] or [sp.S.One]
            acc = factors[0]
            for o in factors[1:]:
                acc = self.mul(acc, o)
            for b in divisors:
                acc = self.divide(acc, b)
            return acc
        if isinstance(e, sp.Pow):
            return self.power(*ops)
        if isinstance(e, sp.Piecewise):
            return self.piecewise(e)
        if isinstance(e, (sp.re, sp.im, sp.conjugate, sp.arg, sp.Abs)):
            re, im = ops[0] if isinstance(ops[0], tuple) else (ops[0], sp.S.Zero)
            if isinstance(e, sp.re):
                return re
            if isinstance(e, sp.im):
                return im
            if isinstance(e, sp.conjugate):
                return re, sp.Mul(-1, im)
            if isinstance(e, sp.arg):
                return sp.atan2(im, re, evaluate=False)
            return self.name(hypot(re, im), "abs")  # numpy's absolute of a complex value: npy_hypot
        if isinstance(e, (isnan, isinf)):  # numpy's: either part
            re, im = self.complex(ops[0])
            return sp.Or(e.func(re), e.func(im), evaluate=False)
        if isinstance(e, (sp.Equality, sp.Unequality)):
            (ar, ai), (br, bi) = (self.complex(o) for o in ops)
            if isinstance(e, sp.Equality):
                return sp.And(sp.Eq(ar, br, evaluate=False), sp.Eq(ai, bi, evaluate=False), evaluate=False)
            return sp.Or(sp.Ne(ar, br, evaluate=False), sp.Ne(ai, bi, evaluate=False), evaluate=False)
        loop = COMPLEX.get(e.func)
        if loop is not None:
            return self.call(loop, ops)
        what = "an ordering (<, <=, >, >=)" if isinstance(e, _ORDER) else f"{e.func.__name__}"
        raise ComplexError(f"{what} of a complex value has no complex form in symcompile (docs/compile.md, "
                           f"\"Complex numbers\"): {str(e)[:60]}")

    def complex(self, v: sp.Basic | Parts) -> Parts:
        return v if isinstance(v, tuple) else (v, sp.S.Zero)

    def add(self, ops: list) -> Parts:
        re = sp.Add(*[o[0] if isinstance(o, tuple) else o for o in ops])
        im = sp.Add(*[o[1] for o in ops if isinstance(o, tuple)])
        return self.pair(re, im, "add")

    def mul(self, a: sp.Basic | Parts, b: sp.Basic | Parts) -> sp.Basic | Parts:
        if not isinstance(a, tuple) and not isinstance(b, tuple):
            return self.name(sp.Mul(a, b), "mul")
        if not isinstance(a, tuple):
            a, b = b, a
        ar, ai = a
        if not isinstance(b, tuple):  # complex × real: numpy's values where finite (module docstring)
            return self.pair(sp.Mul(ar, b), sp.Mul(ai, b), "mul")
        br, bi = b
        return self.pair(sp.Add(sp.Mul(ar, br), -sp.Mul(ai, bi)), sp.Add(sp.Mul(ar, bi), sp.Mul(ai, br)), "mul")

    def reciprocal(self, b: Parts) -> Parts:
        return self.divide(sp.S.One, b)

    def divide(self, a: sp.Basic | Parts, b: Parts) -> Parts:
        """a/(c + di) by numpy's divide: Smith's method, a zero divisor giving (ar/0, ai/0) as numpy does."""
        ar, ai = self.complex(a)
        c, d = b
        ac, ad = self.name(sp.Abs(c), "rabs"), self.name(sp.Abs(d), "rabs")
        rat1 = self.name(d / c, "rat")
        scl1 = self.name(1 / (c + d * rat1), "scl")
        rat2 = self.name(c / d, "rat")
        scl2 = self.name(1 / (d + c * rat2), "scl")
        first = sp.GreaterThan(ac, ad, evaluate=False)
        zero = sp.And(sp.Eq(ac, 0, evaluate=False), sp.Eq(ad, 0, evaluate=False), evaluate=False)
        # ar/|c| at a zero divisor: a NaN or inf sympy must not fold (0/x is 0 to sympy, 0/0 is NaN to numpy)
        at_zero_re = sp.nan if ar == 0 else ar / ac
        at_zero_im = sp.nan if ai == 0 else ai / ac
        re = sp.Piecewise((at_zero_re, zero), ((ar + ai * rat1) * scl1, first), ((ar * rat2 + ai) * scl2, True),
                          evaluate=False)
        im = sp.Piecewise((at_zero_im, zero), ((ai - ar * rat1) * scl1, first), ((ai * rat2 - ar) * scl2, True),
                          evaluate=False)
        return self.pair(re, im, "div")

    def power(self, base: sp.Basic | Parts, exp: sp.Basic | Parts) -> sp.Basic | Parts:
        if not isinstance(base, tuple) and not isinstance(exp, tuple):
            return self.name(sp.Pow(base, exp, evaluate=False), "pow")
        if not isinstance(exp, tuple) and exp.is_Integer and abs(int(exp)) < _INTEGER_POWERS and exp != 0:
            n, acc, square = abs(int(exp)), None, base
            while True:  # binary powering, as numpy's complex power for small integers
                if n & 1:
                    acc = square if acc is None else self.mul(acc, square)
                n >>= 1
                if not n:
                    break
                square = self.mul(square, square)
            return self.reciprocal(acc) if exp < 0 else acc
        if not isinstance(exp, tuple) and exp == sp.S.Half:
            return self.call(COMPLEX_SQRT, [base])
        return self.call(COMPLEX_POWER, [base, exp])

    def call(self, loop: Loop, args: list) -> Parts:
        """The loop's output on these operands: a complex input (`D`) as its parts, a real one (`d`) as itself
        (a complex value where the loop takes a real one — a Bessel order — is refused)."""
        types = loop[2].split("->")[0]
        flat: list[sp.Basic] = []
        for t, a in zip(types, args, strict=True):
            if t == "D":
                flat += self.complex(a)
            elif isinstance(a, tuple):
                raise ComplexError(f"{loop[0]}.{loop[1]} takes a real argument where a complex value was given")
            else:
                flat.append(a)
        hint = loop[1].lstrip("_")
        return self.name(complex_call(loop, 0)(*flat), hint), self.name(complex_call(loop, 1)(*flat), hint)

    def piecewise(self, e: sp.Piecewise) -> sp.Basic | Parts:
        values = [self.value(v) for v, _ in e.args]
        conds = [self.value(c) for _, c in e.args]
        if any(isinstance(c, tuple) for c in conds):
            raise ComplexError("a Piecewise condition is a complex value; conditions must be truth values")
        if not any(isinstance(v, tuple) for v in values):
            return sp.Piecewise(*zip(values, conds), evaluate=False)
        pairs = [self.complex(v) for v in values]
        return self.pair(sp.Piecewise(*((p[0], c) for p, c in zip(pairs, conds)), evaluate=False),
                         sp.Piecewise(*((p[1], c) for p, c in zip(pairs, conds)), evaluate=False), "pw")


def split_complex(kernel: Kernel, complex_inputs: Iterable[sp.Symbol]) -> Kernel:
    """The kernel over real parts (module docstring): a complex output holds twice its values (re, im, …)."""
    s = _Split(complex_inputs)
    for a in kernel.assignments:
        s.current = a
        if isinstance(a.rhs, sp.Pow) and a.rhs.exp == -1 and isinstance(s.value(a.rhs.base), tuple):
            s.divisors[a.lhs] = s.value(a.rhs.base)  # a product with it is a quotient (numpy's divide)
        v = s.value(a.rhs)
        if isinstance(v, tuple):
            s.parts[a.lhs] = (s.name(v[0], f"{a.lhs}_re") if v[0].args else v[0],
                              s.name(v[1], f"{a.lhs}_im") if v[1].args else v[1])
            s.memo[a.lhs] = s.parts[a.lhs]
        else:
            s.assignments.append(dataclasses.replace(a, rhs=v))
            s.memo[a.lhs] = a.lhs
    s.current = None
    outputs = []
    for out in kernel.outputs:
        values = [s.value(sp.sympify(v)) for v in out.values]
        if any(isinstance(v, tuple) for v in values):
            values = [p for v in values for p in s.complex(v)]
        outputs.append(Output(out.name, tuple(values), out.dtype, out.optional))
    return dataclasses.replace(kernel, assignments=s.assignments, outputs=outputs)

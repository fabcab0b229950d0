"""Quotients as IEEE divisions: `x·(1/y)` becomes `x/y` again.

SymPy writes x/y as x·y⁻¹, and both the lowering and cse give y⁻¹ a name of its
own, so the C multiplied by a rounded reciprocal: `x/y` at x = y = 49 was
0.9999999999999999 (a `floor` or a comparison on it was then wrong by one),
and 0/5e-324 was NaN.  Here every product that uses a named reciprocal divides
by its base instead, the correctly rounded quotient numpy computes; the
reciprocal stays only where it is used as it is (`1/y` itself is exact IEEE).
A named `y**-k` in a product likewise becomes a division by `y**k`.
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from symcompile.ir import Kernel
from symcompile.passes.cse import eliminate_dead


def as_divisions(kernel: Kernel) -> Kernel:
    """Every factor of a product that names a negative integer power `r = b**-k` replaced by it, printed
    `…/b` (k = 1) or `…/(b*…*b)`: the quotient numpy computes for x/b**k."""
    reciprocal = {a.lhs: a.rhs for a in kernel.assignments
                  if isinstance(a.rhs, sp.Pow) and a.rhs.exp.is_Integer and a.rhs.exp < 0 and not a.is_bool}
    if not reciprocal:
        return kernel

    def divides(node: sp.Basic) -> bool:
        return isinstance(node, sp.Mul) and any(f in reciprocal for f in node.args)

    def quotient(node: sp.Mul) -> sp.Basic:
        return sp.Mul(*(reciprocal[f] if f in reciprocal else f for f in node.args))

    def rewritten(expr: sp.Basic) -> sp.Basic:
        return expr.replace(divides, quotient) if expr.has(*reciprocal) else expr

    assignments = [dataclasses.replace(a, rhs=rewritten(a.rhs)) for a in kernel.assignments]
    outputs = [dataclasses.replace(o, values=tuple(rewritten(sp.sympify(v)) for v in o.values))
               for o in kernel.outputs]
    return eliminate_dead(dataclasses.replace(kernel, assignments=assignments, outputs=outputs))

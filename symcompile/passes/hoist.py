"""Loop-invariant hoisting: tag each assignment with the loop level it needs.

An assignment that depends on nothing that varies in the loop (a scene's view
window, |Cb|² − R2²; whatever a compiled function computes from its scalar
arguments) is computed once per call; one that varies with the row only (a
pixel's y, a function of a per-row argument) once per row; the rest per
element.  The order of assignments is kept, so each level's list stays
topologically sorted.
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from symcompile.ir import Assignment, Kernel
from symcompile.mathfunctions import TABLE


def loop_levels(kernel: Kernel, assignments: list[Assignment] | None = None) -> dict[sp.Symbol, int]:
    """Each value's index into LEVELS: the deepest loop any of its operands varies in."""
    level = kernel.input_levels()
    for a in kernel.assignments if assignments is None else assignments:
        level[a.lhs] = max((level.get(s, 0) for s in a.rhs.free_symbols), default=0)
    return level


def hoist_invariants(kernel: Kernel) -> Kernel:
    level = loop_levels(kernel)
    tagged = []
    for a in kernel.assignments:
        lvl = level[a.lhs]
        # guards select elements: an invariant is computed once, unguarded
        tagged.append(dataclasses.replace(a, level=lvl, guard=a.guard if lvl == 2 else None))
    return dataclasses.replace(kernel, assignments=tagged)


def recompute_cheap_invariants(kernel: Kernel) -> Kernel:
    """Put a one-operation invariant of parameters back into its only user's (element) level.

    Hoisted, `k*y` for 3000 terms of a sum became 3000 per-call values that
    the element loop reloads one by one: no arithmetic saved (a load for a
    multiply), and GCC's combine pass took ~90 s over the 3000 imports.  Only
    values whose operands are parameters (readable anywhere) qualify.
    """
    params = set(kernel.params)
    users: dict[sp.Symbol, list[int]] = {}
    for a in kernel.assignments:
        for s in a.rhs.free_symbols:
            users.setdefault(s, []).append(a.level)
    outputs = set().union(*(sp.sympify(v).free_symbols for v in kernel.output_values()))
    moved = []
    for a in kernel.assignments:
        cheap = a.level < 2 and not a.is_bool and a.lhs not in outputs and a.rhs.free_symbols <= params \
            and users.get(a.lhs) == [2] and _one_operation(a.rhs)
        moved.append(dataclasses.replace(a, level=2) if cheap else a)
    return dataclasses.replace(kernel, assignments=moved)


def _one_operation(expr: sp.Basic) -> bool:
    """One cheap operation: a function computed lane by lane or by scipy's loop (tgamma, a Bessel function)
    is worth computing once per call, not again in every block."""
    f = TABLE.get(type(expr))
    if f is not None and f.vector in ("lanes", "scipy"):
        return False
    return all(not arg.args for arg in expr.args) and (not isinstance(expr, (sp.Add, sp.Mul)) or len(expr.args) == 2)

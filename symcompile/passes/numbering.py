"""Value numbering: two named intermediates with one right-hand side are one value.

The front end names what it derives, and it derives some values twice under
different names: each light's shadow test names q = P − C_B and |q|² − r²,
and the reflected ray names them again as its origin's offset.  `sympy.cse`
cannot merge what differs only in the names it refers to, so this pass runs
first: an assignment whose right-hand side (after the merges before it) equals
an earlier one becomes that earlier symbol everywhere.
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from symcompile.ir import Assignment, Kernel


def number_values(kernel: Kernel) -> Kernel:
    """Merge assignments with equal right-hand sides into the first of them.

    The first keeps its guard only if the merged one had the same guard:
    otherwise the value is needed where that guard may be false, so the
    first becomes unguarded (computed once instead of twice either way).
    """
    alias: dict[sp.Symbol, sp.Symbol] = {}
    first: dict[tuple[sp.Basic, bool], int] = {}
    kept: list[Assignment] = []
    for a in kernel.assignments:
        rhs = a.rhs.xreplace(alias)
        guard = alias.get(a.guard, a.guard)
        key = (rhs, a.is_bool)
        if key in first:
            n = first[key]
            if kept[n].guard != guard:
                kept[n] = dataclasses.replace(kept[n], guard=None)
            alias[a.lhs] = kept[n].lhs
            continue
        first[key] = len(kept)
        kept.append(dataclasses.replace(a, rhs=rhs, guard=guard))
    outputs = [dataclasses.replace(out, values=tuple(sp.sympify(v).xreplace(alias) for v in out.values))
               for out in kernel.outputs]
    return dataclasses.replace(kernel, assignments=kept, outputs=outputs)

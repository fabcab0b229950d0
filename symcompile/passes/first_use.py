"""Order assignments by first use: each is computed just before the first thing that needs it.

A lowered wide sum computes all its terms and only then its partial sums, so
every term is live at once: the register allocator spills them all and GCC's
time grows with the live set (a 3000-term sum took ~50 s to compile).  Walking
the outputs depth first and emitting each value right before its first user
keeps live ranges short.  The walk is iterative (no recursion limit) and keeps
a valid topological order; it is meant for unguarded kernels (a guard's run
must stay together, so the scene's kernels do not use it).
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from symcompile.ir import Assignment, Kernel


def order_by_first_use(kernel: Kernel) -> Kernel:
    defs = {a.lhs: a for a in kernel.assignments}
    position = {a.lhs: n for n, a in enumerate(kernel.assignments)}
    reads = {a.lhs: sorted(a.rhs.free_symbols & defs.keys(), key=position.__getitem__) for a in kernel.assignments}
    emitted: set[sp.Symbol] = set()
    order: list[Assignment] = []
    roots = [s for v in kernel.output_values() for s in sorted(sp.sympify(v).free_symbols & defs.keys(),
                                                                 key=position.__getitem__)]
    for root in roots:
        if root in emitted:
            continue
        stack = [(root, 0)]
        while stack:
            sym, k = stack.pop()
            deps = reads[sym]
            while k < len(deps) and deps[k] in emitted:
                k += 1
            if k < len(deps):
                stack.append((sym, k + 1))
                stack.append((deps[k], 0))
                continue
            if sym not in emitted:
                emitted.add(sym)
                order.append(defs[sym])
    return dataclasses.replace(kernel, assignments=order)

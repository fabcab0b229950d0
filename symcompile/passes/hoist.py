"""Loop-invariant hoisting: tag each assignment with the loop level it needs.

An assignment that depends on neither the pixel column `i` nor the row `j`
(the view window, |Cb|² − R2², …) is computed once per image; one that
depends on `j` only (the pixel's y) once per row; the rest per pixel.  The
order of assignments is kept, so each level's list stays topologically sorted.
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from symcompile.ir import Assignment, Kernel

LEVELS = ("image", "row", "pixel")


def loop_levels(assignments: list[Assignment], inputs: dict[str, sp.Symbol]) -> dict[sp.Symbol, int]:
    """Each assignment's index into LEVELS: the deepest loop any of its operands varies in."""
    level: dict[sp.Symbol, int] = {inputs["i"]: 2, inputs["j"]: 1}
    for a in assignments:
        level[a.lhs] = max((level.get(s, 0) for s in a.rhs.free_symbols), default=0)
    return level


def hoist_invariants(kernel: Kernel) -> Kernel:
    level = loop_levels(kernel.assignments, kernel.inputs)
    tagged = []
    for a in kernel.assignments:
        lvl = level[a.lhs]
        # guards select pixels: an invariant is computed once, unguarded
        tagged.append(dataclasses.replace(a, stage=LEVELS[lvl], guard=a.guard if lvl == 2 else None))
    return dataclasses.replace(kernel, assignments=tagged)

"""Joint common-subexpression elimination and the op census (tree vs DAG).

`sympy.cse` runs once over the right-hand sides of *all* assignments of a
kernel, so a subexpression shared between chambers, lights or levels is
computed once.  Because right-hand sides refer to earlier named intermediates,
each hoisted temporary is placed just before the first assignment that needs
it (its operands are then already defined).
"""

from __future__ import annotations

import dataclasses

import sympy as sp
from sympy.logic.boolalg import Boolean

from symcompile.ir import Assignment, Kernel
from symcompile.passes.hoist import loop_levels

TEMP_PREFIX = "cs"


def eliminate_dead(kernel: Kernel) -> Kernel:
    """Drop assignments that no output depends on (e.g. unused far roots)."""
    needed: set[sp.Symbol] = set()
    for out in kernel.output_values():
        needed |= sp.sympify(out).free_symbols
    kept: list[Assignment] = []
    for a in reversed(kernel.assignments):
        if a.lhs in needed:
            kept.append(a)
            needed |= a.rhs.free_symbols
            if a.guard is not None:  # the emitter tests it: `if (vany(guard))`
                needed.add(a.guard)
    return dataclasses.replace(kernel, assignments=kept[::-1])


def _is_boolean(expr: sp.Basic, bool_symbols: set[sp.Symbol]) -> bool:
    if isinstance(expr, sp.Symbol):
        return expr in bool_symbols
    return isinstance(expr, Boolean)


def common_subexpressions(kernel: Kernel, keep: frozenset[sp.Symbol] = frozenset()) -> Kernel:
    """Joint cse over every right-hand side but those of `keep`; temporaries named cs0, cs1, …

    `keep`: assignments left exactly as they are (the values of a kernel that also computes their
    tangents: cse over both rewrote a value's sums in another order, another rounding)."""
    rhs = [a.rhs for a in kernel.assignments if a.lhs not in keep]
    prefix = TEMP_PREFIX if not keep else f"{TEMP_PREFIX}t"  # beside the values' own cs names
    # never a name the kernel holds already: a second cse over second derivatives met the first's cst0
    taken = {a.lhs for a in kernel.assignments}
    temps, reduced_free = sp.cse(rhs, symbols=sp.numbered_symbols(prefix, exclude=taken), order="canonical")
    temps, reduced_free = _negative_powers_as_written(temps, reduced_free)
    rewritten = iter(reduced_free)
    reduced = [a.rhs if a.lhs in keep else next(rewritten) for a in kernel.assignments]
    bools = set(kernel.bool_symbols)
    temp_assignments: list[Assignment] = []
    for sym, expr in temps:
        is_bool = _is_boolean(expr, bools)
        if is_bool:
            bools.add(sym)
        temp_assignments.append(Assignment(sym, expr, is_bool))
    temp_index = {a.lhs: n for n, a in enumerate(temp_assignments)}
    emitted: set[sp.Symbol] = set()
    ordered: list[Assignment] = []

    def place(expr: sp.Basic) -> None:
        for sym in sorted(expr.free_symbols & temp_index.keys(), key=temp_index.get):
            if sym not in emitted:
                emitted.add(sym)
                temp = temp_assignments[temp_index[sym]]
                place(temp.rhs)
                ordered.append(temp)

    for a, new_rhs in zip(kernel.assignments, reduced):
        place(new_rhs)
        ordered.append(dataclasses.replace(a, rhs=new_rhs))
    per_pixel = {sym for sym, lvl in loop_levels(kernel, ordered).items() if lvl == 2}
    return dataclasses.replace(kernel, assignments=_guard_temporaries(ordered, set(temp_index), per_pixel))


def _negative_powers_as_written(temps: list[tuple[sp.Symbol, sp.Basic]],
                                reduced: list[sp.Basic]) -> tuple[list[tuple[sp.Symbol, sp.Basic]], list[sp.Basic]]:
    """`b**-k` back as it was written where cse made it `1/t` with `t = b**k` shared with `b**k`.

    sympy's cse rewrites every negative power as the reciprocal of the positive one, to share it: beside
    `x**2`, `x**-2` became `1/(x*x)`, which overflows to 0 at x = 1e155 where x**-2 is the subnormal
    1e-310 — an output's value depended on the other outputs.  Sharing may save work, not change a
    rounding: the reciprocal of a shared positive power is the negative power again.
    """
    powers = {t: e for t, e in temps if isinstance(e, sp.Pow) and e.exp.is_number and e.exp.is_positive}

    def restore(expr: sp.Basic) -> sp.Basic:
        found = {q: sp.Pow(powers[q.base].base, -powers[q.base].exp, evaluate=False)
                 for q in expr.atoms(sp.Pow) if q.exp == -1 and q.base in powers}
        return expr.xreplace(found) if found else expr

    return [(t, restore(e)) for t, e in temps], [restore(e) for e in reduced]


def _guard_temporaries(ordered: list[Assignment], temps: set[sp.Symbol],
                       per_pixel: set[sp.Symbol]) -> list[Assignment]:
    """A temporary inherits a guard when every one of its users has that same guard.

    A one-operation temporary whose users sit under different guards (the
    1/a that both spheres' roots divide by) is put back into each user
    instead: computed unguarded it would cost every block, where the users
    run only in the blocks that need them.  Only `per_pixel` values (those
    that vary with the pixel column) are put back; invariants stay hoistable.
    """
    users: dict[sp.Symbol, set] = {}
    for a in ordered:
        for sym in a.rhs.free_symbols & temps:
            users.setdefault(sym, set())
    result = list(ordered)
    inlined: dict[sp.Symbol, sp.Basic] = {}
    for n in range(len(ordered) - 1, -1, -1):  # users come after what they use
        a = ordered[n]
        guards = {result[n].guard}
        if a.lhs in temps:
            used_by = users.get(a.lhs, {None})
            if len(used_by) > 1 and None not in used_by and a.lhs in per_pixel and sp.count_ops(a.rhs) <= 1:
                inlined[a.lhs] = a.rhs
                guards = used_by  # its operands are now used where its users are
            else:
                result[n] = dataclasses.replace(a, guard=next(iter(used_by)) if len(used_by) == 1 else None)
                guards = {result[n].guard}
        for sym in a.rhs.free_symbols & temps:
            users[sym] |= guards
    while any(a.rhs.free_symbols & inlined.keys() for a in result):
        result = [dataclasses.replace(a, rhs=a.rhs.xreplace(inlined)) for a in result]
    return [a for a in result if a.lhs not in inlined]


@dataclasses.dataclass(frozen=True)
class Census:
    """Op counts of a kernel: as one fully composed tree, and as its DAG."""

    assignments: int
    tree_ops: int  # every intermediate substituted back (what composition builds)
    dag_ops: int  # each assignment counted once (what the C computes)

    @property
    def compression(self) -> float:
        return self.tree_ops / self.dag_ops if self.dag_ops else float("nan")


def census(kernel: Kernel) -> Census:
    """Count ops without building the composed tree: tree(s) = ops(rhs) + Σ mult·tree(sym)."""
    tree: dict[sp.Symbol, int] = {}
    dag = 0
    for a in kernel.assignments:
        own = int(sp.count_ops(a.rhs))
        dag += own
        total = own
        for node in sp.preorder_traversal(a.rhs):
            if isinstance(node, sp.Symbol) and node in tree:
                total += tree[node]
        tree[a.lhs] = total
    outputs = [sp.sympify(o) for o in kernel.output_values()]
    tree_total = sum(tree.get(o, 0) if isinstance(o, sp.Symbol) else int(sp.count_ops(o))
                     for o in outputs)
    return Census(len(kernel.assignments), tree_total, dag)

"""A compiled function's C, read like the pipeline: lower → the pipeline → the one C emitter.

`optimised` runs the half of the pipeline (`passes/pipeline.py`, with the
function options) that does not depend on which arguments are arrays, once per
function; `generate` specialises it for one pattern of argument levels and
prints the C.  This module and what it imports are what the store fingerprints
for a function's C (`jit/store.py`): the runtime beside it can change without
making a cached function's C stale.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import sympy as sp

from symcompile.emit.emitter import emit_c
from symcompile.emit.reals import F64, Real
from symcompile.expressions.front import Signature
from symcompile.expressions.lowering import lower
from symcompile.ir import Kernel
from symcompile.passes import pipeline

LEVEL_NAMES = ("scalar", "per row", "per element")
# what a function's record keeps beside its C (jit/store.py checks a record against it)
FIELDS = {"statements": int, "unrolled": int,
          "census": {"tree_ops": list[int], "dag_ops": list[int], "total_tree_ops": int, "total_dag_ops": int,
                     "assignments": int}}


CENSUS_LINES = 12  # outputs printed one per line; the rest are in the fields


@dataclasses.dataclass(frozen=True)
class Census:
    """Ops of each output as one composed tree (what `lambdify` evaluates) and after cse (what the C does)."""

    tree_ops: tuple[int, ...]
    dag_ops: tuple[int, ...]
    total_tree_ops: int
    total_dag_ops: int
    assignments: int

    @property
    def compression(self) -> float:
        return self.total_tree_ops / self.total_dag_ops if self.total_dag_ops else float("nan")

    def __str__(self) -> str:
        lines = [f"{len(self.tree_ops)} outputs: {self.total_tree_ops} ops as a tree, {self.total_dag_ops} after cse "
                 f"({self.compression:.3g}x), {self.assignments} assignments"]
        shown = min(len(self.tree_ops), CENSUS_LINES)
        lines += [f"  output {k}: {self.tree_ops[k]} ops as a tree, {self.dag_ops[k]} after cse (its own DAG)"
                  for k in range(shown)]
        if shown < len(self.tree_ops):
            lines.append(f"  … {len(self.tree_ops) - shown} more outputs (Census.tree_ops, Census.dag_ops)")
        return "\n".join(lines)


def _inputs(n: int) -> list[sp.Symbol]:
    return [sp.Symbol(f"in{k}") for k in range(n)]  # the names `lower` gives the arguments


def expanded_inputs(n: int, mask: tuple[bool, ...] = ()) -> list[sp.Symbol]:
    """The kernel's inputs in the order the call passes them: a complex argument as its two parts
    (`in<k>_re`, `in<k>_im`: passes/complex_parts.py), every other as itself."""
    out: list[sp.Symbol] = []
    for k, s in enumerate(_inputs(n)):
        out += [sp.Symbol(f"{s}_re"), sp.Symbol(f"{s}_im")] if k < len(mask) and mask[k] else [s]
    return out


def options(sig: Signature, mask: tuple[bool, ...] = ()) -> pipeline.Options:
    """The function options; complex values are split into parts when an argument is complex (`mask`) or
    the expressions hold the imaginary unit or re/im/arg/conjugate."""
    inputs = _inputs(len(sig.args))
    complex_inputs = [inputs[k] for k, c in enumerate(mask) if c] if sig.imaginary or any(mask) else None
    return pipeline.function([inputs[n] for n in sig.wrt], sig.order, complex_inputs)


def optimised(sig: Signature, name: str, mask: tuple[bool, ...] = ()) -> Kernel:
    """The lowered kernel through the pattern-free half of the pipeline (derivatives included)."""
    return pipeline.optimise(lower(sig, name), options(sig, mask))


def specialised(sig: Signature, kernel: Kernel, pattern: tuple[int, ...], mask: tuple[bool, ...] = ()) -> Kernel:
    """`optimised`'s kernel for one pattern of input levels (0 scalar, 1 per row, 2 per element), one level
    per expanded input (`expanded_inputs`)."""
    return pipeline.specialise(kernel, options(sig, mask),
                               list(zip(expanded_inputs(len(sig.args), mask), pattern, strict=True)))


def generate(sig: Signature, kernel: Kernel, pattern: tuple[int, ...],
             mask: tuple[bool, ...] = (), real: Real = F64) -> tuple[str, dict[str, Any]]:
    """The C of one pattern, in `real` arithmetic, and its record's fields (`FIELDS`); `kernel` is
    `optimised`'s (the IR knows no real type: the emitter prints it in one)."""
    k = specialised(sig, kernel, pattern, mask)
    c = emit_c(k, _title(sig, pattern, mask, real), real)
    return c, {"statements": len(k.assignments), "census": dataclasses.asdict(census(sig, kernel)),
               "unrolled": sum(len(o.values) for o in k.outputs if len(o.values) > 1)}


def _title(sig: Signature, pattern: tuple[int, ...], mask: tuple[bool, ...] = (), real: Real = F64) -> list[str]:
    described = []
    for n, a in enumerate(sig.args):
        text = str(a).replace('*/', '* /')
        described += [f"in{n}_re = re {text}", f"in{n}_im = im {text}"] if n < len(mask) and mask[n] \
            else [f"in{n} = {text}"]
    names = ", ".join(f"{d} ({LEVEL_NAMES[lvl]})" for d, lvl in zip(described, pattern))
    return [f"symcompile function {sig.digest[:16]} — generated by symcompile.compile, do not edit.",
            f"arguments: {names}", *([] if real is F64 else [f"computed in {real.c} ({real.numpy})"])]


def census(sig: Signature, k: Kernel) -> Census:
    """Ops per output as a tree (from `inspect`) and as the DAG `optimised`'s kernel computes."""
    own = {a.lhs: _ops(a.rhs) for a in k.assignments}
    defs = {a.lhs: a for a in k.assignments}
    dag = []
    for value in k.output_values()[:len(sig.roots)]:  # the values, not their derivatives
        seen, stack, total = set(), list(sp.sympify(value).free_symbols), 0
        while stack:
            s = stack.pop()
            if s in seen or s not in defs:
                continue
            seen.add(s)
            total += own[s]
            stack.extend(defs[s].rhs.free_symbols)
        dag.append(total)
    return Census(sig.tree_ops, tuple(dag), sum(sig.tree_ops), sum(own.values()), len(k.assignments))


def _ops(expr: sp.Basic) -> int:
    """Operations in one right-hand side (the same count `inspect` makes of the tree)."""
    count, stack = 0, [expr]
    while stack:
        e = stack.pop()
        if not e.args:
            continue
        if isinstance(e, (sp.Add, sp.Mul, sp.And, sp.Or, sp.Max, sp.Min)):
            count += len(e.args) - 1
        elif isinstance(e, sp.Piecewise):
            count += len(e.args)
            stack.extend(part for pair in e.args for part in pair.args)
            continue
        else:
            count += 1
        stack.extend(e.args)
    return count

"""What a compiled function's store record keeps beside its C, without the emitter.

A process that finds a function's record in the cache loads its library from
it; importing this (and not `function_kernel`, which pulls in sympy's printers
and the passes, ~0.1 s) keeps that path light.
"""

from __future__ import annotations

import dataclasses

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

"""How `compile()`'s build time grows with the expression: a deep chain and a wide sum, up to a million ops.

For each size the stages are timed apart — inspect (check + digest), lower
(shallow assignments), the passes, emit (C text), gcc — in a fresh cache, and
the result is checked against numpy on a few points.  Near-linear growth is
the claim under test (issue 13); results in benchmarks/results/scale.{md,json}.

    python benchmarks/scale.py [--ops 10000 100000 1000000] [--kinds chain sum]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import sympy as sp

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

RESULTS = Path(__file__).resolve().parent / "results"


def chain(ops: int) -> tuple[sp.Basic, object]:
    """e ← (e·y + c)·½, three ops a level, built unevaluated (sympy's own constructors are quadratic here)."""
    x, y = sp.symbols("x y")
    e = x
    for k in range(ops // 3):
        e = sp.Mul(sp.Add(sp.Mul(e, y, evaluate=False), sp.Integer(k % 7 + 1), evaluate=False), sp.Float(0.5),
                   evaluate=False)

    def reference(a: np.ndarray, b: float) -> np.ndarray:
        v = a.copy()
        for k in range(ops // 3):
            v = (v * b + (k % 7 + 1)) * 0.5
        return v

    return e, reference


def wide_sum(ops: int) -> tuple[sp.Basic, object]:
    """Σ (k mod 5 + 1)·(x² + k·y): ~3 ops a term (the square shared)."""
    x, y = sp.symbols("x y")
    terms = [sp.Mul(k % 5 + 1, sp.Add(x**2, sp.Mul(k, y, evaluate=False), evaluate=False), evaluate=False)
             for k in range(ops // 3)]

    def reference(a: np.ndarray, b: float) -> np.ndarray:
        return sum((k % 5 + 1) * (a**2 + k * b) for k in range(ops // 3))

    return sp.Add(*terms, evaluate=False), reference


def measure(kind: str, ops: int) -> dict:
    from symcompile.expressions.front import inspect
    from symcompile.function.compiled import CompiledFunction

    x, y = sp.symbols("x y")
    t0 = time.perf_counter()
    expr, reference = (chain if kind == "chain" else wide_sum)(ops)
    row = {"kind": kind, "ops": ops, "build_expr_s": time.perf_counter() - t0}
    t = time.perf_counter()
    sig = inspect([x, y], expr)
    row["inspect_s"] = time.perf_counter() - t
    f = CompiledFunction(sig)
    t = time.perf_counter()
    kernel = f.optimised()
    row["lower_and_passes_s"] = time.perf_counter() - t
    row["assignments"] = len(kernel.assignments)
    t = time.perf_counter()
    source = f.source((2, 2))
    row["hoist_and_emit_s"] = time.perf_counter() - t
    row["c_megabytes"] = len(source) / 1e6
    t = time.perf_counter()
    f.library((2, 2))
    row["gcc_s"] = time.perf_counter() - t
    a, b = np.array([0.3, 0.7, 1.1]), 0.9
    got = f(a, np.full(3, b))
    row["max_rel_error"] = float(np.max(np.abs(got - reference(a, b)) / np.abs(reference(a, b))))
    row["total_s"] = sum(v for k, v in row.items() if k.endswith("_s") and k != "build_expr_s")
    return row


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ops", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    p.add_argument("--kinds", nargs="+", default=["chain", "sum"], choices=["chain", "sum"])
    args = p.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as cache:
        os.environ["SYMCOMPILE_CACHE"] = cache  # every build cold
        for kind in args.kinds:
            for ops in args.ops:
                row = measure(kind, ops)
                rows.append(row)
                print(json.dumps(row), flush=True)
    cols = ["kind", "ops", "assignments", "inspect_s", "lower_and_passes_s", "hoist_and_emit_s", "gcc_s", "total_s",
            "c_megabytes", "max_rel_error"]
    lines = [f"# compile() build time against expression size ({platform.processor() or platform.machine()}, "
             f"{os.cpu_count()} cores, Python {platform.python_version()}, sympy {sp.__version__})", "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(f"{r[c]:.3g}" if isinstance(r[c], float) else str(r[c]) for c in cols) + " |")
    RESULTS.mkdir(exist_ok=True)
    from symcompile.scene import write_atomic

    write_atomic(RESULTS / "scale.md", ("\n".join(lines) + "\n").encode())
    write_atomic(RESULTS / "scale.json", (json.dumps(rows, indent=2) + "\n").encode())
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

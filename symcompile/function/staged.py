"""`implemented_function`s: the kernel split around each call of a Python implementation.

lambdify evaluates an `implemented_function`'s `_imp_` on the call's numpy
arrays.  A kernel cannot call Python per element, so the work is staged: stage
k is a compiled function of the inputs (and of earlier stages' results) that
computes the arguments of the implemented calls nested k deep; Python then
calls each `_imp_` once on those whole arrays, as lambdify does; the last
stage is the user's expressions with each call replaced by an input holding
its result.  Every stage is an ordinary `CompiledFunction` — vectorised,
threaded, cached — and only the `_imp_` calls run in Python.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef

from symcompile.expressions.conventions import read_args, read_outputs
from symcompile.expressions.errors import CompileError
from symcompile.function.arguments import flatten


def implemented_calls(expr: object) -> list[sp.Basic]:
    """Every distinct call of an implemented function in `expr` (nested lists, Matrices), innermost first."""
    leaves, _ = read_outputs(expr)
    roots = [e for leaf in leaves for e in (leaf if isinstance(leaf, sp.MatrixBase) else [leaf])
             if isinstance(e, sp.Basic)]
    found: dict[sp.Basic, None] = {}
    seen: set[sp.Basic] = set()
    stack: list[tuple[sp.Basic, bool]] = [(r, False) for r in reversed(roots)]
    while stack:  # post-order, an explicit stack: inner calls are found before the calls around them
        node, done = stack.pop()
        if done:
            if isinstance(node, AppliedUndef) and hasattr(node, "_imp_"):
                found[node] = None
            continue
        if node in seen:
            continue
        seen.add(node)
        stack.append((node, True))
        stack.extend((a, False) for a in reversed(node.args) if isinstance(a, sp.Basic))
    return list(found)


def _depth(call: sp.Basic, depths: dict[sp.Basic, int]) -> int:
    """1 + the deepest implemented call inside this one's arguments (0: none)."""
    inner = [d for c, d in depths.items() if any(isinstance(a, sp.Basic) and a.has(c) for a in call.args)]
    return 1 + max(inner, default=-1)


class StagedFunction:
    """`compile(args, expr)` where `expr` calls implemented functions (module docstring); called as a
    CompiledFunction is, minus `wrt=` and dask arrays."""

    def __init__(self, args: object, expr: object, calls: list[sp.Basic], compile_stage: Any):
        inputs, self._names, self._layout, replace = read_args(args, expr)
        self.args = inputs
        self.wrt = ()
        depths: dict[sp.Basic, int] = {}
        for call in calls:  # innermost first: every call nested inside this one already has its depth
            depths[call] = _depth(call, depths)
        self.results = {call: sp.Dummy(f"{call.func.__name__}_result") for call in calls}
        subs = {**replace, **self.results}
        self.stages: list[tuple[Any, list[sp.Basic]]] = []
        known = list(inputs)
        for depth in range(max(depths.values()) + 1):
            level = [c for c in calls if depths[c] == depth]
            arguments = [a.xreplace(subs) for c in level for a in c.args]
            self.stages.append((compile_stage(list(known), tuple(arguments)) if arguments else None, level))
            known += [self.results[c] for c in level]
        self.final = compile_stage(known, _replaced(expr, subs))

    def __repr__(self) -> str:
        names = ", ".join(sorted({c.func.__name__ for _, level in self.stages for c in level}))
        return f"<symcompile.compile in ({', '.join(self._names)}), staged around implemented {names}>"

    def export_c(self, directory: object, name: str) -> None:
        """Refused: the `_imp_` calls between the stages are Python, which standalone C cannot call."""
        names = ", ".join(sorted(self.results and {c.func.__name__ for c in self.results}))
        raise CompileError(f"export_c: {self!r} calls implemented_function {names}, whose implementation is Python "
                           "called between kernels; standalone C cannot call it (compile the expression without "
                           "implemented functions to export it)")

    def __call__(self, *values: Any, threads: int | None = None, out: Any = None) -> Any:
        if any(hasattr(v, "__dask_graph__") for v in values):
            raise ValueError("arguments: dask arrays are not taken by a function that calls implemented_function "
                             "(its _imp_ runs in Python on whole arrays)")
        flat = list(flatten(self._layout, values, len(self.args))) if self._layout else list(values)
        if not self._layout and len(flat) != len(self.args):
            raise ValueError(f"arguments: takes {len(self.args)} values ({', '.join(self._names)}), "
                             f"got {len(flat)}")
        for stage, level in self.stages:
            got = stage(*flat, threads=threads) if stage is not None else ()
            at = 0
            for call in level:
                operands = got[at:at + len(call.args)]
                at += len(call.args)
                flat.append(_result(call, call.func._imp_(*operands), operands))
        return self.final(*flat, threads=threads, out=out)


def _replaced(expr: object, subs: dict) -> object:
    """`expr` with every implemented call (and argument stand-in) replaced, in its own containers."""
    if isinstance(expr, (list, tuple)):
        return type(expr)(_replaced(e, subs) for e in expr)
    if isinstance(expr, dict):
        return {_replaced(k, subs): _replaced(v, subs) for k, v in expr.items()}
    return expr.xreplace(subs) if isinstance(expr, (sp.Basic, sp.MatrixBase)) else expr


def _result(call: sp.Basic, value: Any, operands: Sequence[Any]) -> np.ndarray:
    """An `_imp_`'s result checked: real numbers, of the arguments' broadcast shape (or one that broadcasts)."""
    name = call.func.__name__
    try:
        a = np.asarray(value)
    except (TypeError, ValueError) as err:
        raise ValueError(f"implemented function {name}: its _imp_ returned {type(value).__name__}, not numbers "
                         f"({err})") from None
    if a.dtype.kind not in "biuf":
        raise ValueError(f"implemented function {name}: its _imp_ must return real numbers, got dtype {a.dtype}")
    shape = np.broadcast_shapes(*(np.shape(o) for o in operands)) if operands else ()
    try:
        np.broadcast_shapes(a.shape, shape)
    except ValueError:
        raise ValueError(f"implemented function {name}: its _imp_ returned shape {a.shape}, which does not "
                         f"broadcast with its arguments' shape {shape}") from None
    return a


def refuse_wrt(calls: list[sp.Basic]) -> CompileError:
    names = ", ".join(sorted({c.func.__name__ for c in calls}))
    return CompileError(f"wrt: the implemented function {names} has no derivative symcompile can form (its _imp_ "
                        "is Python); compile without wrt=, or write it as an expression")

"""The C of the IR functions a kernel carries (symcompile/carried.py): a user's C, and loops for Sums.

`definitions(kernel)` gives their scalar definitions (each after those it calls) and their vector forms
(the scalar function lane by lane, as `vcarried_<name>`).  A loop's summand is compiled like any kernel —
lowered by the front end, through the one pipeline's function options — and printed by the scalar printer
inside the loop's body; the kernel's helpers it calls are found with the kernel's own (emit/emitter.py).
"""

from __future__ import annotations

import functools

import sympy as sp

from symcompile.carried import CarriedBase, CFunctionBase, LoopBase
from symcompile.emit.abi import LOOP_FAULT
from symcompile.emit.printer import SymcompileCPrinter
from symcompile.expressions.front import inspect
from symcompile.expressions.lowering import lower
from symcompile.ir import Kernel
from symcompile.passes import pipeline


def vector_name(cls: type) -> str:
    return f"vcarried_{cls.c_name}"


def _called(exprs: list[sp.Basic]) -> list[type]:
    found: dict[type, None] = {}
    for e in exprs:
        for node in sorted(sp.sympify(e).atoms(CarriedBase), key=str):
            found.setdefault(type(node), None)
    return list(found)


@functools.cache  # a loop's kernel is asked for by its definition, the status and the fault table
def _summand_kernel(cls: type[LoopBase]) -> Kernel:
    sig = inspect([cls.var, *cls.params], cls.summand)
    return pipeline.optimise(lower(sig, cls.c_name), pipeline.function())


FAULT = "symc_loop_fault"  # per thread: 1 + the first loop whose bounds were not finite integers, or 0
STATUS = "symc_loop_status()"  # what an entry point that runs loops returns on success: 0, or a fault


def _fault_text() -> str:
    """The flag a loop raises and the entry point returns as its status (emit/abi.py's LOOP_FAULT + k):
    per thread, so helpers that share a call each report their own tiles' and never race."""
    return (f"static _Thread_local int {FAULT};\n"
            f"static inline int symc_loop_status(void)\n{{\n"
            f"    const int fault = {FAULT};\n    {FAULT} = 0;\n"
            f"    return fault ? {LOOP_FAULT} - 1 + fault : 0;\n}}\n")


def describe(cls: type[LoopBase], lo: object = "lo", hi: object = "hi") -> str:
    """How an error names a loop: its kind, summand and index as the user wrote them (loops inside too)."""
    inner = {node: sp.Symbol(describe(type(node), *node.args[:2])) for node in cls.summand.atoms(LoopBase)}
    return f"{cls.kind}({str(cls.summand.xreplace(inner))[:120]}, ({cls.var}, {lo}, {hi}))"


def loops(kernel: Kernel) -> list[type[LoopBase]]:
    """The loops a kernel runs, its own and those inside them, in definition order: `k` of LOOP_FAULT + k."""
    return [c for c in _ordered(kernel) if issubclass(c, LoopBase)]


def _loop_text(cls: type[LoopBase], k: Kernel, index: int | None) -> str:
    printer = SymcompileCPrinter()
    n = len(cls.params)
    params = "".join(f", double p{j}" for j in range(n))
    identity, step = ("0.0", "+=") if cls.kind == "Sum" else ("1.0", "*=")
    lines = [f"static double {cls.c_name}(double lo, double hi{params})", "{",
             f"    /* {cls.kind}({str(cls.summand).replace('*/', '* /')[:200]}, ({cls.var}, lo, hi)) as a loop: "
             "none when hi < lo (lambdify's range); NaN unless lo and hi are finite integers */",
             "    if (!isfinite(lo) || !isfinite(hi) || lo != floor(lo) || hi != floor(hi)) {",
             *([] if index is None else [
                 f"        if (!{FAULT}) {FAULT} = {index + 1};  /* the call raises a ValueError naming this loop */"]),
             "        return NAN;", "    }",
             f"    double acc = {identity};"]
    lines += [f"    const double in{j + 1} = p{j};" for j in range(n)]
    lines.append("    for (double in0 = lo; in0 <= hi; in0 += 1.0) {")
    for a in k.assignments:
        lines.append(f"        const {'int' if a.is_bool else 'double'} {a.lhs.name} = {printer.code(a.rhs)};")
    lines += [f"        acc {step} {printer.code(sp.sympify(k.outputs[0].values[0]))};", "    }", "    return acc;",
              "}", ""]
    return "\n".join(lines)


def _vector_text(cls: type) -> str:
    n = cls.arity
    params = ", ".join(f"vd a{j}" for j in range(n))
    lanes = ", ".join(f"a{j}[l]" for j in range(n))
    return (f"static inline vd {vector_name(cls)}({params})\n{{\n    vd r;\n"
            f"    for (int l = 0; l < SYMC_W; ++l) r[l] = {cls.c_name}({lanes});\n    return r;\n}}\n")


def _ordered(kernel: Kernel) -> list[type]:
    """The carried functions the kernel calls, each after its callees (a loop's summand may call others)."""
    order: list[type] = []
    seen: set[type] = set()

    def visit(cls: type) -> None:
        if cls in seen:
            return
        seen.add(cls)
        if issubclass(cls, LoopBase):
            k = _summand_kernel(cls)
            for inner in _called([a.rhs for a in k.assignments] + list(k.output_values())):
                visit(inner)
        order.append(cls)

    for cls in _called([a.rhs for a in kernel.assignments] + list(kernel.output_values())):
        visit(cls)
    return order


def definitions(kernel: Kernel, faults: bool = False) -> tuple[list[str], list[str]]:
    """(scalar definitions, vector forms) of the carried functions the kernel calls, each after its callees.

    With `faults`, a loop whose bounds are not finite integers raises the flag the entry point returns
    (`STATUS`); without (a standalone export, plain C99), it gives NaN alone."""
    order = _ordered(kernel)
    running = [c for c in order if issubclass(c, LoopBase)]  # `loops`, without walking the kernel again
    texts = [_fault_text()] if running and faults else []
    for cls in order:
        if issubclass(cls, LoopBase):
            texts.append(_loop_text(cls, _summand_kernel(cls), running.index(cls) if faults else None))
        elif issubclass(cls, CFunctionBase):
            texts.append(cls.c_source.rstrip() + "\n")
    return texts, [_vector_text(c) for c in order]

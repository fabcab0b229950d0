"""The C of the IR functions a kernel carries (symcompile/carried.py): a user's C, and loops for Sums.

`definitions(kernel)` gives their scalar definitions (each after those it calls) and their vector forms
(the scalar function lane by lane, as `vcarried_<name>`).  A loop's summand is compiled like any kernel —
lowered by the front end, through the one pipeline's function options — and printed by the scalar printer
inside the loop's body; the kernel's helpers it calls are found with the kernel's own (emit/emitter.py).
"""

from __future__ import annotations

import sympy as sp

from symcompile.carried import CarriedBase, CFunctionBase, LoopBase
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


def _summand_kernel(cls: type[LoopBase]) -> Kernel:
    sig = inspect([cls.var, *cls.params], cls.summand)
    return pipeline.optimise(lower(sig, cls.c_name), pipeline.function())


def _loop_text(cls: type[LoopBase], k: Kernel) -> str:
    printer = SymcompileCPrinter()
    n = len(cls.params)
    params = "".join(f", double p{j}" for j in range(n))
    identity, step = ("0.0", "+=") if cls.kind == "Sum" else ("1.0", "*=")
    lines = [f"static double {cls.c_name}(double lo, double hi{params})", "{",
             f"    /* {cls.kind}({str(cls.summand).replace('*/', '* /')[:200]}, ({cls.var}, lo, hi)) as a loop: "
             "none when hi < lo (lambdify's range); NaN unless lo and hi are finite integers */",
             "    if (!isfinite(lo) || !isfinite(hi) || lo != floor(lo) || hi != floor(hi)) return NAN;",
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


def definitions(kernel: Kernel) -> tuple[list[str], list[str]]:
    """(scalar definitions, vector forms) of the carried functions the kernel calls, each after its callees."""
    order: list[type] = []
    texts: dict[type, str] = {}

    def visit(cls: type) -> None:
        if cls in texts:
            return
        texts[cls] = ""
        if issubclass(cls, LoopBase):
            k = _summand_kernel(cls)
            for inner in _called([a.rhs for a in k.assignments] + list(k.output_values())):
                visit(inner)
            texts[cls] = _loop_text(cls, k)
        elif issubclass(cls, CFunctionBase):
            texts[cls] = cls.c_source.rstrip() + "\n"
        order.append(cls)

    for cls in _called([a.rhs for a in kernel.assignments] + list(kernel.output_values())):
        visit(cls)
    return [texts[c] for c in order], [_vector_text(c) for c in order]

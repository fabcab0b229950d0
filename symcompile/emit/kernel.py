"""The kernel's C: signature, pixel loop, and the printed assignments.

`generate(variant)` is the whole compiler front half, read top to bottom:
derive → dead-code elimination → joint cse → hoisting → C text.  The text is
a pure function of the variant and the front end's source, so regeneration is
byte-identical; the header records a fingerprint of that source so that a
stale committed kernel is recognised.
"""

from __future__ import annotations

from symcompile.derive.chambers import derive_kernel
from symcompile.emit.abi import ENTRY, front_end_fingerprint
from symcompile.emit.printer import HELPERS, ccode
from symcompile.ir import Assignment, Kernel
from symcompile.passes.cse import common_subexpressions, eliminate_dead
from symcompile.passes.hoist import hoist_invariants
from symcompile.variant import Variant


def optimise(kernel: Kernel) -> Kernel:
    return hoist_invariants(common_subexpressions(eliminate_dead(kernel)))


def _declare(a: Assignment, indent: str) -> str:
    ctype = "int" if a.is_bool else "double"
    return f"{indent}const {ctype} {a.lhs} = {ccode(a.rhs)};"


def emit_c(kernel: Kernel, variant: Variant, fingerprint: str) -> str:
    """The C99 text of one optimised kernel."""
    names = [str(p) for p in kernel.params]
    flags = {str(f) for f in kernel.flags}
    lines = [
        f"/* symcompile kernel {variant.name} — generated from the sympy front end, do not edit.",
        f" * front end {fingerprint}; regenerate with `python build.py`.",
        f" * model={variant.model} selftest={variant.selftest} depth={variant.depth}"
        f" assembly={variant.assembly} */",
        "#include <math.h>",
        "#include <stdint.h>",
        "",
        HELPERS,
        f'const char *symc_param_names(void) {{ return "{" ".join(names)}"; }}',
        f'const char *symc_variant(void) {{ return "{variant.name}"; }}',
        "",
        f"void {ENTRY}(const double *params, int64_t width, int64_t height, int64_t row0,"
        " int64_t row1,",
        "                 double *radiance, uint8_t *pcode, uint8_t *rcode, double *tvals)",
        "{",
    ]
    for k, name in enumerate(names):
        if name in flags:
            lines.append(f"    const int {name} = params[{k}] != 0.0;")
        else:
            lines.append(f"    const double {name} = params[{k}];")
    lines += ["    const double W = (double)width;", "    const double H = (double)height;",
              "    /* per image */"]
    by_stage = {s: [a for a in kernel.assignments if a.stage == s] for s in ("image", "row", "pixel")}
    lines += [_declare(a, "    ") for a in by_stage["image"]]
    lines += ["    for (int64_t row = row0; row < row1; ++row) {",
              "        const double j = (double)row;",
              "        /* per row */"]
    lines += [_declare(a, "        ") for a in by_stage["row"]]
    lines += ["        for (int64_t col = 0; col < width; ++col) {",
              "            const double i = (double)col;",
              "            const int64_t k = (row - row0) * width + col;"]
    lines += [_declare(a, "            ") for a in by_stage["pixel"]]
    out = kernel.outputs
    for c, ch in enumerate("rgb"):
        lines.append(f"            radiance[3 * k + {c}] = {ccode(out[f'radiance_{ch}'])};")
    lines.append(f"            pcode[k] = (uint8_t)({ccode(out['pcode'])});")
    lines.append(f"            rcode[k] = (uint8_t)({ccode(out['rcode'])});")
    lines.append(f"            tvals[2 * k] = {ccode(out['t_primary'])};")
    lines.append(f"            tvals[2 * k + 1] = {ccode(out['t_reflected'])};")
    lines += ["        }", "    }", "}", ""]
    return "\n".join(lines)


def generate(variant: Variant) -> str:
    """derive → passes → C text, for one variant."""
    kernel = optimise(derive_kernel(variant))
    return emit_c(kernel, variant, front_end_fingerprint())

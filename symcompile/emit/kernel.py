"""The kernel's C: signature, pixel loop, and the printed assignments.

`generate(variant)` is the whole compiler front half, read top to bottom:
derive → dead-code elimination → value numbering → joint cse → hoisting → C
text.  The text is a pure function of the variant and the front end's source,
so regeneration is byte-identical; the header records a fingerprint of that
source so that a stale committed kernel is recognised.
"""

from __future__ import annotations

import itertools

import sympy as sp

from symcompile.derive.chambers import derive_kernel
from symcompile.emit.abi import ENTRY, SHARED_ENTRY, front_end_fingerprint
from symcompile.emit.printer import HELPERS, ccode
from symcompile.emit.vector import VECTOR_HELPERS, VectorCPrinter
from symcompile.ir import Assignment, Kernel
from symcompile.passes.cse import common_subexpressions, eliminate_dead
from symcompile.passes.hoist import hoist_invariants
from symcompile.passes.numbering import number_values
from symcompile.variant import Variant


def optimise(kernel: Kernel) -> Kernel:
    return hoist_invariants(common_subexpressions(number_values(eliminate_dead(kernel))))


SHARED_WRAPPER = f"""
void {SHARED_ENTRY}(const double *params, int64_t width, int64_t height, int64_t row0, int64_t row1,
                    int64_t chunk, int64_t *next, double *radiance, uint8_t *pcode, uint8_t *rcode,
                    double *tvals)
{{
    /* rows are claimed `chunk` at a time from *next (rows after row0 already taken) */
    for (;;) {{
        const int64_t a = __atomic_fetch_add(next, chunk, __ATOMIC_RELAXED);
        if (a >= row1 - row0) return;
        const int64_t b = a + chunk < row1 - row0 ? a + chunk : row1 - row0;
        {ENTRY}(params, width, height, row0 + a, row0 + b, radiance + 3 * a * width, pcode + a * width,
                rcode + a * width, tvals ? tvals + 2 * a * width : tvals);
    }}
}}
"""


def _declare(a: Assignment, indent: str) -> str:
    ctype = "int" if a.is_bool else "double"
    return f"{indent}const {ctype} {a.lhs} = {ccode(a.rhs)};"


def _pixel_statements(pixel: list[Assignment], vprint: VectorCPrinter, outputs: set,
                      indent: str) -> list[str]:
    """The pixel loop body; each run of assignments under one guard goes in `if (vany(guard))`.

    Values a guarded run defines and later statements use are declared before
    the `if` with a default of zero: every later use selects them by the guard,
    so in a block where the guard is false everywhere the default is never seen.
    """
    last_use: dict[sp.Basic, int] = {}
    for n, a in enumerate(pixel):
        for sym in a.rhs.free_symbols:
            last_use[sym] = n
    for sym in outputs:
        last_use[sym] = len(pixel)
    runs = [list(group) for _, group in itertools.groupby(enumerate(pixel), key=lambda na: na[1].guard)]
    lines = []
    for run in runs:
        guard, end = run[0][1].guard, run[-1][0]
        vtype = lambda a: "vm" if a.is_bool else "vd"  # noqa: E731
        if guard is None:
            lines += [f"{indent}const {vtype(a)} {a.lhs} = {vprint.doprint(a.rhs)};" for _, a in run]
            continue
        exported = {a.lhs for _, a in run if last_use.get(a.lhs, -1) > end}
        lines += [f"{indent}{vtype(a)} {a.lhs} = {'vbool(0)' if a.is_bool else 'VB(0.0)'};"
                  for _, a in run if a.lhs in exported]
        lines.append(f"{indent}if (vany({guard})) {{")
        for _, a in run:
            if a.lhs in exported:
                lines.append(f"{indent}    {a.lhs} = {vprint.doprint(a.rhs)};")
            else:
                lines.append(f"{indent}    const {vtype(a)} {a.lhs} = {vprint.doprint(a.rhs)};")
        lines.append(f"{indent}}}")
    return lines


def emit_c(kernel: Kernel, variant: Variant, fingerprint: str) -> str:
    """The C text of one optimised kernel: C99 plus GCC/Clang vector extensions in the pixel loop."""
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
        VECTOR_HELPERS,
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
    vector = {kernel.inputs["i"]} | {a.lhs for a in by_stage["pixel"]}
    vprint = VectorCPrinter(vector)
    lines += ["        for (int64_t col0 = 0; col0 < width; col0 += SYMC_W) {",
              "            vd i;",
              "            for (int l = 0; l < SYMC_W; ++l) i[l] = (double)(col0 + l);"]
    out = kernel.outputs
    lines += _pixel_statements(by_stage["pixel"], vprint, set(out.values()), "            ")

    def lane(name: str) -> str:
        expr = out[name]
        return f"{expr}[l]" if expr in vector else ccode(expr)

    stores = [f"radiance[3 * k + {c}] = {lane(f'radiance_{ch}')};" for c, ch in enumerate("rgb")]
    stores += [f"pcode[k] = (uint8_t)({lane('pcode')});", f"rcode[k] = (uint8_t)({lane('rcode')});",
               f"if (tvals) {{ tvals[2 * k] = {lane('t_primary')}; tvals[2 * k + 1] = {lane('t_reflected')}; }}"]
    def block(name: str) -> str:
        expr = out[name]
        return str(expr) if expr in vector else f"VB({ccode(expr)})"

    vector_stores = [f"vstore_rgb(radiance + 3 * k, {block('radiance_r')}, {block('radiance_g')}, "
                     f"{block('radiance_b')});",
                     f"vstore_code(pcode + k, {block('pcode')});", f"vstore_code(rcode + k, {block('rcode')});",
                     f"if (tvals) vstore_pair(tvals + 2 * k, {block('t_primary')}, {block('t_reflected')});"]
    # a whole block stores by vectors (or a fixed trip count); the row's last block checks each lane
    lines += ["            const int lanes = width - col0 < SYMC_W ? (int)(width - col0) : SYMC_W;",
              "            if (lanes == SYMC_W) {",
              "#ifdef SYMC_VECTOR_STORES",
              "                const int64_t k = (row - row0) * width + col0;",
              *(f"                {st}" for st in vector_stores),
              "#else",
              "                for (int l = 0; l < SYMC_W; ++l) {",
              "                    const int64_t k = (row - row0) * width + col0 + l;",
              *(f"                    {st}" for st in stores),
              "                }",
              "#endif",
              "            } else {",
              "                for (int l = 0; l < lanes; ++l) {",
              "                    const int64_t k = (row - row0) * width + col0 + l;",
              *(f"                    {st}" for st in stores),
              "                }",
              "            }"]
    lines += ["        }", "    }", "}", SHARED_WRAPPER]
    return "\n".join(lines)


def generate(variant: Variant) -> str:
    """derive → passes → C text, for one variant."""
    kernel = optimise(derive_kernel(variant))
    return emit_c(kernel, variant, front_end_fingerprint())

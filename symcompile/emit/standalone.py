"""Standalone C of a compiled function (`f.export_c`): a header and a C99 file that link libm alone.

The kernel is the one `compile()`'s one-state call runs: the one pipeline's
output for the pattern where every input is a per-call scalar
(`function_kernel.specialised`), so every assignment sits at the per-call
level and is printed by the one scalar printer (`SymcompileCPrinter`) with
exactly the helpers it calls (`helpers_for` over `HELPERS`).  There are no
vector types, no runtime entry point, no info string and no scipy loops: what
needs them is refused by `refusal` before any text is made.

The one-point function holds the code; the batch function runs the same
statements for 4 points at a time in loops over the points that a C99 compiler
vectorises at -O2 (`standalone_block.py`: the one-point function alone, one
point per call, was 2.3-2.5x compile()'s one-thread call on the 10-link
pendulum), and the last n % 4 points through the one-point function.  Every
point's statements are the one-point function's, so the two give the same bits.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import sympy as sp
from sympy.printing.c import get_math_macros

from symcompile.emit import carried
from symcompile.emit.printer import SCIPY_LOOPS, SymcompileCPrinter, helpers, helpers_for
from symcompile.emit.reals import F64, Real
from symcompile.emit.standalone_block import Load, Statement, batch, block
from symcompile.ir import Kernel
from symcompile.mathfunctions import TABLE

# C99's lgamma in place of the kernels' lgamma_r (POSIX, not C99): the same values (glibc computes lgamma
# through lgamma_r), but lgamma sets the global `signgam`, so it is not thread-safe on every libm
_C99_HELPERS = {"symc_lgamma": """static @real@ symc_lgamma(@real@ x)
{
    /* log|gamma(x)| as scipy.special.gammaln: -inf at -inf, where C's lgamma gives +inf.  C99's lgamma
       (symcompile's own kernels call lgamma_r, which C99 lacks: the same values); it sets signgam */
    return x == -INFINITY ? x : lgamma@f@(x);
}
"""}


def _registry(real: Real) -> dict[str, str]:
    """The kernels' scalar helpers of `real` type, with C99 stand-ins where they use POSIX."""
    return {**helpers(real), **{name: real.typed(text) for name, text in _C99_HELPERS.items()}}


# libm's constants that sympy's printer uses (M_PI_2, M_SQRT1_2, …: sympy.printing.c.get_math_macros) are
# POSIX, not C99: defined where missing, by glibc's <math.h> digits (so the same doubles as the kernels')
_MACROS = {
    "M_E": "2.7182818284590452354", "M_LOG2E": "1.4426950408889634074", "M_LOG10E": "0.43429448190325182765",
    "M_LN2": "0.69314718055994530942", "M_LN10": "2.30258509299404568402", "M_PI": "3.14159265358979323846",
    "M_PI_2": "1.57079632679489661923", "M_PI_4": "0.78539816339744830962", "M_1_PI": "0.31830988618379067154",
    "M_2_PI": "0.63661977236758134308", "M_2_SQRTPI": "1.12837916709551257390", "M_SQRT2": "1.41421356237309504880",
    "M_SQRT1_2": "0.70710678118654752440"}
assert set(get_math_macros().values()) <= set(_MACROS), "sympy prints a libm constant _MACROS does not define"
_MACRO = re.compile(r"\bM_[A-Z0-9_]+\b")
_CALL = re.compile(r"\b([A-Za-z_]\w*)\s*\(")
C_KEYWORDS = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if inline int long "
    "register restrict return short signed sizeof static struct switch typedef union unsigned void volatile "
    "while _Bool _Complex _Imaginary".split())
BUILD_NOTES = (
    "Build: cc -std=c99 -O2 -c NAME.c, link with -lm. No flag that changes IEEE semantics (-ffast-math);",
    "with GNU modes or -march=native add -ffp-contract=off (ISO -std=c99 implies it), and the values are",
    "the bits of the Python call on one point (f(*floats)); an array call's SIMD loop uses libmvec, within",
    "a few ulp of libm.  Inputs and outputs are REAL; NaN and inf propagate as in the Python call.")
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def scipy_functions(kernel: Kernel) -> list[str]:
    """`scipy.special.<ufunc>` of every scipy loop the kernel's assignments call, sorted."""
    found = set()
    for a in kernel.assignments:
        for node in sp.preorder_traversal(a.rhs):
            f = TABLE.get(type(node))
            if f is not None and f.scipy is not None:
                found.add(f"{f.scipy[0]}.{f.scipy[1]}".replace("._ufuncs", "").replace("._special_ufuncs", ""))
    return sorted(found)


def check_name(name: object) -> str:
    """`name` if it may name the C functions (`name`, `name_batch`) and the macros, else a ValueError."""
    if not isinstance(name, str) or not IDENTIFIER.match(name):
        raise ValueError(f"name: must be a C identifier (a letter or _, then letters, digits or _), got {name!r}")
    if name in C_KEYWORDS or name.startswith("__") or (name[0] == "_" and name[1:2].isupper()):
        raise ValueError(f"name: {name!r} is a C keyword or an identifier C reserves (__…, _ and a capital)")
    if name.startswith("symc_"):
        raise ValueError(f"name: {name!r} starts with symc_, the prefix of the helpers the file defines")
    return name


class Standalone:
    """The two files' text for one all-scalar kernel (`kernel`), named `name`.

    `inputs`: each input's description, in the kernel's input order; `outputs`:
    (description, first index, count) per block of flat outputs; `title`: the
    opening lines of both files' comments.
    """

    def __init__(self, kernel: Kernel, name: str, inputs: Sequence[str],
                 outputs: Sequence[tuple[str, int, int]], arguments: Sequence[str], title: Sequence[str],
                 notes: Sequence[str] = (), real: Real = F64):
        if kernel.arrays or kernel.loop or any(a.level != 0 for a in kernel.assignments):
            raise ValueError("standalone C is printed from the kernel of per-call scalars only")
        self.k, self.name, self.title, self.real = kernel, check_name(name), list(title), real
        self.registry = _registry(real)
        real_name = "float64" if real is F64 else "float32"
        self.inputs, self.outputs, self.arguments = list(inputs), list(outputs), list(arguments)
        self.notes = [*notes, *(line.replace("NAME.c", f"{name}.c").replace("REAL", real_name) for line in BUILD_NOTES)]
        self.values = kernel.output_values()
        self.n_in, self.n_out = len(kernel.params), len(self.values)
        self.macro = name.upper()
        self.loads, self.statements = self._code()
        self.body = self._body()
        called = set(_CALL.findall("\n".join(self.body)))
        if {name, f"{name}_batch", f"{name}_block"} & called:
            raise ValueError(f"name: {name!r} is a function the generated code calls ({sorted(called)})")

    # --- the code ------------------------------------------------------------------
    def _code(self) -> tuple[list[Load], list[Statement]]:
        """The inputs the code reads and its statements, as the one-point function and the block print them."""
        printer, real = SymcompileCPrinter(real=self.real), self.real.c
        bools = self.k.bool_symbols
        used: set[sp.Basic] = set()
        for a in self.k.assignments:
            used |= a.rhs.free_symbols
        for v in self.values:
            used |= sp.sympify(v).free_symbols
        # a flag (a truth-valued input) is true where nonzero, as the kernels read it
        loads = [Load(str(p), "int" if p in self.k.flags else real, n, p in self.k.flags)
                 for n, p in enumerate(self.k.params) if p in used]
        statements = [Statement("int" if a.lhs in bools else real, printer.code(a.rhs), name=str(a.lhs))
                      for a in self.k.assignments]
        for n, v in enumerate(self.values):
            text = printer.code(v)
            is_bool = v in bools if isinstance(v, sp.Symbol) else isinstance(v, sp.logic.boolalg.Boolean)
            statements.append(Statement(real, f"({real})({text})" if is_bool else text, out=n))
        return loads, statements

    def _body(self) -> list[str]:
        lines = [load.line(f"in[{load.index}]") for load in self.loads]
        for s in self.statements:
            lines.append(f"const {s.ctype} {s.name} = {s.text};" if s.name else f"out[{s.out}] = {s.text};")
        return lines

    def scipy_loops(self) -> list[str]:
        """The scipy.special loops the code would call, its carried functions' (a Sum's summand) included."""
        carried_c, _ = carried.definitions(self.k)
        return [h for h in helpers_for("\n".join([*self.body, *carried_c]), self.registry) if h in SCIPY_LOOPS]

    def c(self) -> str:
        """`name.c`: the helpers the code calls, the one-point function, the 4-point block, the batch loop."""
        carried_c, _ = carried.definitions(self.k)  # a user's C functions, Sums' loops: scalar C, after the helpers
        code = "\n".join([*self.body, *carried_c])
        used = [self.registry[h] for h in helpers_for(code, self.registry)]
        macros = sorted(set(_MACRO.findall(code + "".join(used))))
        unknown = [m for m in macros if m not in _MACROS]
        if unknown:
            raise ValueError(f"standalone C: no C99 definition of {unknown}")
        defines = [f"#ifndef {m}\n#define {m} {_MACROS[m]}\n#endif" for m in macros]
        unused = [] if self.loads else ["(void)in;"]
        return "\n".join([
            *self._comment(["C99; links libm only (-lm). See " + f"{self.name}.h for the inputs and outputs."]),
            f'#include "{self.name}.h"',
            "",
            "#include <math.h>",
            "#include <stdint.h>",
            "",
            *(["/* libm's constants the code uses: POSIX defines them, C99 does not */", *defines, ""]
              if defines else []),
            *used,
            *carried_c,
            f"void {self.name}(const {self.real.c} *in, {self.real.c} *out)",
            "{",
            *(f"    {line}" for line in unused + self.body),
            "}",
            "",
            *block(self.name, self.macro, self.loads, self.statements, self.real.c),
            "",
            *batch(self.name, self.macro, self.real.c),
            "",
        ])

    # --- the header ------------------------------------------------------------------
    def h(self) -> str:
        """`name.h`: the functions, the sizes, and every input and output documented, in order."""
        ins = [(f"in[{n}]", text) for n, text in enumerate(self.inputs)]
        outs = [(f"out[{first}]" if count == 1 else f"out[{first}..{first + count - 1}]", text)
                for text, first, count in self.outputs]
        width = max((len(label) for label, _ in ins + outs), default=0)
        r = self.real.c
        doc = ["", f"void {self.name}(const {r} *in, {r} *out);",
               f"    one point: in[{self.macro}_N_IN] -> out[{self.macro}_N_OUT]",
               f"void {self.name}_batch(int64_t n, const {r} *in, {r} *out);",
               f"    n points, points first: in is n x {self.macro}_N_IN, out n x {self.macro}_N_OUT (row-major),",
               f"    point i at in + i*{self.macro}_N_IN and out + i*{self.macro}_N_OUT; in and out must not overlap.",
               "    The same bits as the one-point function at every point (4 points at a time in loops a",
               "    compiler vectorises, the same statements per point).", "",
               "Arguments (as the Python call takes them) and their inputs:", *(f"  {a}" for a in self.arguments),
               "", f"Inputs ({self.macro}_N_IN = {self.n_in} {r}s per point):"]
        doc += [f"  {label:<{width}}  {text}" for label, text in ins] or ["  (none)"]
        doc += ["", f"Outputs ({self.macro}_N_OUT = {self.n_out} {r}s per point), in the order the Python call",
                "returns them, each flattened row-major:"]
        doc += [f"  {label:<{width}}  {text}" for label, text in outs]
        doc += ["", *self.notes]
        guard = f"{self.macro}_H"
        return "\n".join([
            *self._comment(doc),
            f"#ifndef {guard}",
            f"#define {guard}",
            "",
            "#include <stdint.h>",
            "",
            f"#define {self.macro}_N_IN {self.n_in}",
            f"#define {self.macro}_N_OUT {self.n_out}",
            "",
            "#ifdef __cplusplus",
            'extern "C" {',
            "#endif",
            "",
            f"void {self.name}(const {r} *in, {r} *out);",
            f"void {self.name}_batch(int64_t n, const {r} *in, {r} *out);",
            "",
            "#ifdef __cplusplus",
            "}",
            "#endif",
            "",
            f"#endif  /* {guard} */",
            "",
        ])

    def _comment(self, lines: Sequence[str]) -> list[str]:
        text = [*self.title, *lines]
        return ["/* " + text[0].replace("*/", "* /"),
                *((" * " + line.replace("*/", "* /")).rstrip() for line in text[1:]), " */", ""]

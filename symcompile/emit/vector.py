"""SIMD over elements: the element loop's assignments printed on GCC vector types.

An element-level value becomes a `vd` holding SYMC_W neighbouring elements of a
row (pixels of an image row; points of a compiled function), a truth value a
`vm` mask (all-ones or zero per lane).  Per-row scalars mix in directly (GCC
broadcasts a scalar operand of an arithmetic or comparison operator); a
per-call number that element code reads is read from its vector copy
(`<name>_vb`, made once per call: `VectorCPrinter.broadcast`), as an operand
from memory rather than a broadcast at each use.  The printer is
`SymcompileCPrinter` with these overrides for expressions that hold a vector:

- ``_print``: a per-call symbol of `broadcast` as its vector copy; other scalars by the scalar printer.
- ``_select`` (each case of a Piecewise): nested ``vsel(mask, a, b)`` (lane-wise select: one
  ``vblendvpd`` per AVX register); onto +0, ``vkeep(mask, a)`` / ``vdrop(mask, b)`` (one AND).  A
  branch that calls ``sin`` or a symbolic ``pow`` is guarded by ``vany(mask)``,
  so a block of elements none of which is in that chamber skips the work.
- ``_print_And`` / ``_print_Or`` / ``_print_Not``: ``&``, ``|``, ``~`` on masks
  (a scalar flag is widened with ``vbool``).
- ``_print_Relational``: ``vlt``, ``vle``, ``vgt``, ``vge``, ``veq``, ``vne`` (an 8-lane
  comparison without AVX-512 compares the two AVX halves: GCC would go lane by lane).
- ``_print_Pow``: ``vsqrt`` for square roots, products or ``vpowi`` for integer
  powers, ``vpow`` for a scalar symbolic exponent (the shininess: integers by
  squaring), ``vpowv`` for an exponent that varies per element.
- ``_print_Max`` / ``_print_Min`` (through ``_fold_call``): NaN-propagating ``vmax`` / ``vmin``; with a
  number first (SymPy sorts them there), ``vmaxn`` / ``vminn``: one ``vmaxpd`` / ``vminpd``.
- ``_print_<function>`` for every function of the one table (symcompile/mathfunctions.py), by its
  vector form: ``v<name>``, glibc's vector version (libmvec) where the build has it (x86-64, AVX2 for
  4 lanes or AVX-512 for 8, `-DSYMC_USE_MVEC`), else libm's function lane by lane ("mvec"); the scalar
  function lane by lane ("lanes"); a hand-written lane-wise form of a scalar helper (``vabs``,
  ``vsign``, ``vheaviside``, ``vfloor``, ``vceil``, ``vsinsign``: "own"); or ``vsp_<ufunc>``, one call of
  scipy.special's ufunc loop on the block's SYMC_W lanes ("scipy").

Lane-wise arithmetic is that of the scalar helpers: the same IEEE operations
in the same order, selected rather than branched (and `-ffp-contract=off`
keeps the compiler from fusing them).  The vector width is chosen when the C
is compiled: 8 lanes where the target has AVX-512, else 4 (`-DSYMC_W=…`
overrides it; 1 builds the same code one element at a time).  A float32 kernel
(`real`, emit/reals.py) has `vd` of floats and `vm` of int32 masks, twice the
lanes (16 or 8: one AVX-512 or AVX register), the same helpers typed for float
and libmvec's float forms (`_ZGVdN8v_sinf`).
"""

from __future__ import annotations

import functools

import sympy as sp

from symcompile.carried import CarriedBase
from symcompile.complexparts import ComplexCall
from symcompile.emit import complex_calls
from symcompile.emit.ctext import c_text
from symcompile.emit.printer import (
    MAX_POWI,
    MAX_UNROLLED_POWER,
    SymcompileCPrinter,
    c_name,
    is_half,
    scipy_helpers,
    scipy_name,
)
from symcompile.emit.reals import F64, Real
from symcompile.mathfunctions import TABLE, TABLE_ENTRIES, Function
from symcompile.sinsign import SinSign


def vector_base(real: Real = F64) -> str:
    """The parts every kernel needs: the vector types, selects, the "any lane" test, loads and stores; a double
    kernel's also its block stores of several values per element (4x4 shuffles of one AVX register of doubles)."""
    base = real.typed(c_text("vector_base.h"))
    return base + c_text("vector_stores.h") if real is F64 else base


VECTOR_BASE = vector_base(F64)



def vector_name(f: Function) -> str:
    """The vector helper a table function is printed as."""
    if f.vector == "own":
        return f.vc
    if f.vector == "scipy":
        return scipy_name(f, vector=True)
    return f"v{f.name}"


def _lanewise(name: str, cfunc: str, arity: int, mvec: bool, real: Real = F64) -> str:
    params = ", ".join(f"vd a{k}" for k in range(arity))
    lanes = ", ".join(f"a{k}[l]" for k in range(arity))
    fallback = (f"static inline vd {name}({params})\n{{\n    vd r;\n"
                f"    for (int l = 0; l < SYMC_W; ++l) r[l] = {cfunc}({lanes});\n    return r;\n}}\n")
    if not mvec:
        return fallback
    v = "v" * arity
    arms = []
    one, two, reg, half = (real.typed(f"@{k}@") for k in ("avx", "avx2", "reg", "half"))
    for isa, width, vtype, feature in (("d", one, reg, "__AVX2__"), ("e", two, real.typed("@m512@"), "__AVX512F__")):
        sym = f"_ZGV{isa}N{width}{v}_{cfunc}"
        casts = ", ".join(f"({vtype})a{k}" for k in range(arity))
        arms.append(f"defined(SYMC_USE_MVEC) && SYMC_W == {width} && defined({feature})\n"
                    f"extern {vtype} {sym}({', '.join([vtype] * arity)});  /* glibc's libmvec */\n"
                    f"static inline vd {name}({params}) {{ return (vd){sym}({casts}); }}\n")
    sym = f"_ZGVdN{one}{v}_{cfunc}"
    lo, hi = (", ".join(f"({reg}){h}(a{k})" for k in range(arity)) for h in ("LO", "HI"))
    arms.append(f"defined(SYMC_USE_MVEC) && SYMC_W == {two} && defined(__AVX2__)\n"
                f"extern {reg} {sym}({', '.join([reg] * arity)});\n"
                f"static inline vd {name}({params}) {{ return JOIN(({half}){sym}({lo}), ({half}){sym}({hi})); }}\n")
    return f"#if {arms[0]}#elif {arms[1]}#elif {arms[2]}#else\n{fallback}#endif\n"


def _number_first(name: str, op: str, rule: str, real: Real = F64) -> str:
    """v<op>(c, x) for a number c that is not NaN: one vmaxpd/vminpd (`rule`), else the NaN-testing helper."""
    return real.typed(f"static inline vd {name}(vd c, vd x)\n{{\n"
                      f"    /* v{op}(c, x) for a number c that is not NaN: {rule} */\n"
                      f"#if defined(__AVX__) && SYMC_W == @avx@\n"
                      f"    return (vd)__builtin_ia32_{op}@p@256((@reg@)c, (@reg@)x);\n"
                      f"#elif defined(__AVX512F__) && SYMC_W == @avx2@\n"
                      f"    return (vd)_mm512_{op}_@p@((@m512@)c, (@m512@)x);\n"
                      f"#elif defined(__AVX__) && SYMC_W == @avx2@\n"
                      f"    return JOIN((@half@)__builtin_ia32_{op}@p@256((@reg@)LO(c), (@reg@)LO(x)),\n"
                      f"                (@half@)__builtin_ia32_{op}@p@256((@reg@)HI(c), (@reg@)HI(x)));\n"
                      f"#else\n    return v{op}(c, x);\n#endif\n}}\n")


@functools.cache
def vector_helpers(real: Real = F64) -> dict[str, str]:
    """name → C text of a `real` kernel, emitted (in this order) when a kernel calls the name: hand-written ones
    from emit/csrc/vector/<name>.h (typed: emit/reals.py), the lane-wise and number-first ones printed from one
    pattern each above.  Complex values' helpers are a double kernel's only."""
    def own(name: str) -> str:
        return real.typed(c_text(f"vector/{name}.h"))

    return {
        "vsqrt": own("vsqrt"),
        "vmax": own("vmax"),
        "vmin": own("vmin"),
        "vmaxn": _number_first("vmaxn", "max", "c where c > x, else x (NaN or not; of two zeros, x's),\n"
                               "       which is vmaxpd's rule with c first: one instruction where vmax takes five",
                               real),
        "vminn": _number_first("vminn", "min", "c where c < x, else x (vminpd's rule with c first)", real),
        "vpow": own("vpow"),
        "vpowi": own("vpowi"),
        "vpowv": _lanewise("vpowv", real.libm("pow"), 2, True, real),
        "vabs": own("vabs"),
        "vsign": own("vsign"),
        "vheaviside": own("vheaviside"),
        "vfloor": own("vfloor"),
        "vceil": own("vceil"),
        # the exact sign of a sine: the double helper's, of each float lane (exact too), in a float kernel
        "vsinsign": own("vsinsign") if real is F64 else _lanewise("vsinsign", "symc_sinsign", 1, False),
        **{vector_name(f): _lanewise(vector_name(f), c_name(f, real), f.arity[0], f.vector == "mvec", real)
           for f in TABLE_ENTRIES if f.vector in ("mvec", "lanes")},
        **scipy_helpers(vector=True, real=real),
        **complex_calls.helpers(vector=True),
    }


VECTOR_HELPERS = vector_helpers(F64)

_COMPARE = {"<": "vlt", "<=": "vle", ">": "vgt", ">=": "vge", "==": "veq", "!=": "vne"}

# how `_vd` prints +0 (a Piecewise's final 0): the selects onto it are one AND (`vkeep`)
_POSITIVE_ZERO = ("VB(0)", "VB(0.0)")

_EXPENSIVE = (sp.sin, sp.cos, sp.exp, sp.log, sp.tan, SinSign, ComplexCall, CarriedBase,
              *(f.cls for f in TABLE_ENTRIES if f.vector == "scipy"))


def _expensive(expr: sp.Basic) -> bool:
    if expr.atoms(*_EXPENSIVE):
        return True
    return any(not p.exp.is_number for p in expr.atoms(sp.Pow))


class VectorCPrinter(SymcompileCPrinter):
    """Prints expressions over `vector` symbols as vd/vm code (overrides: module docstring)."""

    MAX_FUNCTION, MIN_FUNCTION = "vmax", "vmin"

    def __init__(self, vector: set[sp.Symbol], real: Real = F64):
        super().__init__(real=real)
        self.vector = vector  # the element-level symbols: everything else is a scalar
        self.scalar = SymcompileCPrinter(real=real)
        self._is_vector: dict[sp.Basic, bool] = {}
        # per-call scalars the kernel also holds as vectors (`broadcast_name`), and those printed so
        # far: GCC broadcast a scalar operand afresh at each use (a vbroadcastsd from its stack slot),
        # where a vector copy is an operand straight from memory (2 % of a frame; broadcasts were
        # 5 % of the executed instructions)
        self.broadcast: set[sp.Symbol] = set()
        self.broadcasted: set[sp.Symbol] = set()

    def broadcast_name(self, sym: sp.Symbol) -> str:
        return f"{self.scalar._print(sym)}_vb"

    def is_vector(self, expr: sp.Basic) -> bool:
        if isinstance(expr, sp.Symbol):
            return expr in self.vector
        if not expr.args:
            return False
        known = self._is_vector.get(expr)
        if known is None:
            known = self._is_vector[expr] = any(self.is_vector(a) for a in expr.args)
        return known

    def _print(self, expr, **kwargs) -> str:
        if isinstance(expr, sp.Symbol) and expr in self.broadcast:
            self.broadcasted.add(expr)
            return self.broadcast_name(expr)
        if isinstance(expr, sp.Basic) and not self.is_vector(expr):
            return self.scalar._print(expr, **kwargs)
        return super()._print(expr, **kwargs)

    def _operand(self, expr: sp.Basic) -> str:
        return self._vd(expr)

    def _fold_call(self, name: str, arg: sp.Basic) -> str:
        # SymPy puts a Max's or Min's numbers first; one that is not NaN needs no NaN test (vmaxn, vminn)
        return f"{name}n" if arg.is_number and arg.is_extended_real else name

    def _vd(self, expr: sp.Basic) -> str:
        text = self._print(expr)
        return text if self.is_vector(expr) or expr in self.broadcast else f"VB({text})"

    def _vm(self, expr: sp.Basic) -> str:
        text = self._print(expr)
        return text if self.is_vector(expr) else f"vbool({text})"

    def _select(self, cond: sp.Basic, value: sp.Basic, otherwise: str) -> str:
        if otherwise in _POSITIVE_ZERO:
            chosen = f"vkeep({self._vm(cond)}, {self._vd(value)})"
        elif value.is_Number and value.is_zero:  # SymPy has no -0: a zero prints as +0
            chosen = f"vdrop({self._vm(cond)}, {otherwise})"
        else:
            chosen = f"vsel({self._vm(cond)}, {self._vd(value)}, {otherwise})"
        return f"(vany({self._vm(cond)}) ? {chosen} : {otherwise})" if _expensive(value) else chosen

    def _print_And(self, expr: sp.And) -> str:
        return "(" + " & ".join(self._vm(a) for a in expr.args) + ")"

    def _print_Or(self, expr: sp.Or) -> str:
        return "(" + " | ".join(self._vm(a) for a in expr.args) + ")"

    def _print_Not(self, expr: sp.Not) -> str:
        return f"(~{self._vm(expr.args[0])})"

    def _print_Relational(self, expr) -> str:
        return f"{_COMPARE[expr.rel_op]}({self._vd(expr.lhs)}, {self._vd(expr.rhs)})"

    def _print_Pow(self, expr: sp.Pow) -> str:
        base, exp = expr.args
        if is_half(exp):
            return f"vsqrt({self._vd(base)})"
        if exp == sp.Rational(-1, 2):
            return f"(1.0/vsqrt({self._vd(base)}))"
        if exp.is_Integer and (abs(int(exp)) <= MAX_UNROLLED_POWER or 0 < int(exp) <= MAX_POWI):
            return super()._print_Pow(expr)
        if self.is_vector(exp):
            return f"vpowv({self._vd(base)}, {self._vd(exp)})"
        if not exp.is_number:
            return f"vpow({self._vd(base)}, {self.scalar._print(exp)})"
        return f"vpowv({self._vd(base)}, VB({self.scalar._print(exp)}))"

    def _powi(self, base: sp.Basic, n: int) -> str:
        return f"vpowi({self._vd(base)}, {n})"

    def _call(self, name: str, *args: sp.Basic) -> str:
        return f"{name}({', '.join(self._vd(a) for a in args)})"

    def _print_Function(self, expr) -> str:
        raise ValueError(f"no vector form for {expr.func}")

    def _print_CarriedBase(self, expr) -> str:
        return self._call(f"vcarried_{type(expr).c_name}", *expr.args)  # lane by lane (emit/carried.py)

    def _print_isnan(self, expr) -> str:
        x = self._vd(expr.args[0])
        return f"vne({x}, {x})"

    def _print_isinf(self, expr) -> str:
        return f"veq(vabs({self._vd(expr.args[0])}), VB({self.real.literal(float('inf'))}))"

    def _print_ComplexCallBase(self, expr) -> str:
        """One part of a complex ufunc loop's value on the block's lanes (emit/complex_calls.py)."""
        return self._call(complex_calls.helper_name(expr.loop, expr.part, vector=True), *expr.args)

    def _print_table_function(self, expr) -> str:
        """A function of the one table (symcompile/mathfunctions.py) on blocks: its vector form."""
        f = TABLE[type(expr)]
        return self._call(vector_name(f), *(f.c_args(expr.args) if f.c_args else expr.args))


for _f in TABLE_ENTRIES:
    if _f.rewrite is None:
        setattr(VectorCPrinter, f"_print_{_f.name}", VectorCPrinter._print_table_function)

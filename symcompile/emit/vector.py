"""SIMD over pixels: the pixel loop's assignments printed on GCC vector types.

A pixel-stage value becomes a `vd` holding SYMC_W neighbouring pixels of a
row, a truth value a `vm` mask (all-ones or zero per lane).  Scalars (scene
parameters, per-image and per-row values) mix in directly: GCC broadcasts a
scalar operand of an arithmetic or comparison operator.  The printer is
`SymcompileCPrinter` with these overrides for expressions that hold a vector:

- ``_select`` (each case of a Piecewise): nested ``vsel(mask, a, b)`` (lane-wise select).  A
  branch that calls ``sin`` or a symbolic ``pow`` is guarded by ``vany(mask)``,
  so a block of pixels none of which is in that chamber skips the work.
- ``_print_And`` / ``_print_Or`` / ``_print_Not``: ``&``, ``|``, ``~`` on masks
  (a scalar flag is widened with ``vbool``).
- ``_print_Pow``: ``vsqrt`` for square roots, ``vpow`` for a symbolic exponent.
- ``_print_Max`` / ``_print_Min``: NaN-propagating ``vmax`` / ``vmin``.
- ``_print_sin``: ``vsin``: glibc's vector sine (libmvec) where the build has it
  (x86-64 with AVX2, `-DSYMC_USE_MVEC`), else libm's ``sin`` lane by lane.  The
  sines only decide the checker's parity, so their last-ulp differences can
  only move a checker edge.

Lane-wise arithmetic is that of the scalar helpers: the same IEEE operations
in the same order, selected rather than branched (and `-ffp-contract=off`
keeps the compiler from fusing them).  With AVX and 4 lanes, ``vany`` is one
``vptest``, and a whole block's outputs leave in vector shuffles and stores
(``vstore_rgb``, ``vstore_code``, ``vstore_pair``), lane-identical to the
lane-by-lane stores used otherwise.
"""

from __future__ import annotations

import sympy as sp

from symcompile.emit.printer import SymcompileCPrinter

SIMD_WIDTH = 4  # 8 (AVX-512, libmvec's 8-wide sine) measured slower here: 31 vs 27 ms at 1024², 1 thread

VECTOR_HELPERS = f"""\
#ifndef SYMC_W  /* pixels per vector; -DSYMC_W=1 builds the same code one pixel at a time */
#define SYMC_W {SIMD_WIDTH}
#endif
typedef double vd __attribute__((vector_size(SYMC_W * sizeof(double))));
typedef int64_t vm __attribute__((vector_size(SYMC_W * sizeof(double))));
#define VB(x) ((vd){{0}} + (x))
#define vbool(c) ((vm){{0}} - (int64_t)((c) != 0))

static inline vd vsel(vm m, vd a, vd b) {{ return (vd)((m & (vm)a) | (~m & (vm)b)); }}

#if defined(__AVX__) && SYMC_W == 4
#include <immintrin.h>
/* one vptest: the lane-by-lane OR below took ~8 % of a frame */
static inline int vany(vm m) {{ return !_mm256_testz_si256((__m256i)m, (__m256i)m); }}
#else
static inline int vany(vm m)
{{
    /* lanes read through memcpy: with the subscript m[l], GCC 12 at -O2 and above
       rendered wrong chambers for SYMC_W=1 (tests/test_jit.py compares it with 4 lanes) */
    int64_t lanes[SYMC_W], r = 0;
    __builtin_memcpy(lanes, &m, sizeof m);
    for (int l = 0; l < SYMC_W; ++l) r |= lanes[l];
    return r != 0;
}}
#endif

static inline vd vsqrt(vd x)
{{
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = sqrt(x[l]);
    return r;
}}

#if defined(SYMC_USE_MVEC) && defined(__AVX2__) && SYMC_W == 4
extern __m256d _ZGVdN4v_sin(__m256d);  /* glibc's libmvec: four sines at once */
static inline vd vsin(vd x) {{ return (vd)_ZGVdN4v_sin((__m256d)x); }}
#else
static inline vd vsin(vd x)
{{
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = sin(x[l]);
    return r;
}}
#endif

static inline vd vmax(vd a, vd b)
{{
    /* numpy.maximum semantics: a NaN in either operand is the result */
    vm nan = (a != a) | (b != b);
    return vsel(nan, a + b, vsel(a > b, a, b));
}}

static inline vd vmin(vd a, vd b)
{{
    vm nan = (a != a) | (b != b);
    return vsel(nan, a + b, vsel(a < b, a, b));
}}

static inline vd vpow(vd x, double y)
{{
    /* as symc_pow, lane-wise: integer exponents by binary powering, others by pow() */
    if (y >= 1.0 && y <= 1024.0 && y == (double)(int)y) {{
        int n = (int)y;
        vd result = VB(1.0), base = x;
        while (n) {{
            if (n & 1) result *= base;
            base *= base;
            n >>= 1;
        }}
        return result;
    }}
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = pow(x[l], y);
    return r;
}}

#if SYMC_W == 4 && (defined(__clang__) || __GNUC__ >= 12)
/* a whole block's outputs in a few vector stores instead of lane-by-lane ones */
#define SYMC_VECTOR_STORES 1
typedef int32_t symc_vi __attribute__((vector_size(16)));
typedef uint8_t symc_vb __attribute__((vector_size(4)));

static inline void vstore_rgb(double *dst, vd r, vd g, vd b)
{{
    /* r0 g0 b0 r1 | g1 b1 r2 g2 | b2 r3 g3 b3 */
    const vd rg01 = __builtin_shufflevector(r, g, 0, 4, 1, 5), rg23 = __builtin_shufflevector(r, g, 2, 6, 3, 7);
    const vd v0 = __builtin_shufflevector(rg01, b, 0, 1, 4, 2);
    const vd v1 = __builtin_shufflevector(__builtin_shufflevector(rg01, rg23, 3, 4, 5, 0), b, 0, 5, 1, 2);
    const vd v2 = __builtin_shufflevector(rg23, b, 6, 2, 3, 7);
    __builtin_memcpy(dst, &v0, sizeof v0);
    __builtin_memcpy(dst + 4, &v1, sizeof v1);
    __builtin_memcpy(dst + 8, &v2, sizeof v2);
}}

static inline void vstore_pair(double *dst, vd a, vd b)
{{
    const vd v0 = __builtin_shufflevector(a, b, 0, 4, 1, 5), v1 = __builtin_shufflevector(a, b, 2, 6, 3, 7);
    __builtin_memcpy(dst, &v0, sizeof v0);
    __builtin_memcpy(dst + 4, &v1, sizeof v1);
}}

static inline void vstore_code(uint8_t *dst, vd code)
{{
    /* truncations, as (uint8_t)(double) lane by lane: codes are small whole numbers */
    const symc_vb bytes = __builtin_convertvector(__builtin_convertvector(code, symc_vi), symc_vb);
    __builtin_memcpy(dst, &bytes, sizeof bytes);
}}
#endif
"""

_EXPENSIVE = (sp.sin,)


def _expensive(expr: sp.Basic) -> bool:
    if expr.atoms(*_EXPENSIVE):
        return True
    return any(not p.exp.is_number for p in expr.atoms(sp.Pow))


class VectorCPrinter(SymcompileCPrinter):
    """Prints expressions over `vector` symbols as vd/vm code (overrides: module docstring)."""

    MAX_FUNCTION, MIN_FUNCTION = "vmax", "vmin"

    def __init__(self, vector: set[sp.Symbol]):
        super().__init__()
        self.vector = vector  # the pixel-stage symbols: everything else is a scalar
        self.scalar = SymcompileCPrinter()

    def is_vector(self, expr: sp.Basic) -> bool:
        return bool(expr.free_symbols & self.vector)

    def _print(self, expr, **kwargs) -> str:
        if isinstance(expr, sp.Basic) and not self.is_vector(expr):
            return self.scalar._print(expr, **kwargs)
        return super()._print(expr, **kwargs)

    def _operand(self, expr: sp.Basic) -> str:
        return self._vd(expr)

    def _vd(self, expr: sp.Basic) -> str:
        text = self._print(expr)
        return text if self.is_vector(expr) else f"VB({text})"

    def _vm(self, expr: sp.Basic) -> str:
        text = self._print(expr)
        return text if self.is_vector(expr) else f"vbool({text})"

    def _select(self, cond: sp.Basic, value: sp.Basic, otherwise: str) -> str:
        chosen = f"vsel({self._vm(cond)}, {self._vd(value)}, {otherwise})"
        return f"(vany({self._vm(cond)}) ? {chosen} : {otherwise})" if _expensive(value) else chosen

    def _print_And(self, expr: sp.And) -> str:
        return "(" + " & ".join(self._vm(a) for a in expr.args) + ")"

    def _print_Or(self, expr: sp.Or) -> str:
        return "(" + " | ".join(self._vm(a) for a in expr.args) + ")"

    def _print_Not(self, expr: sp.Not) -> str:
        return f"(~{self._vm(expr.args[0])})"

    def _print_Relational(self, expr) -> str:
        return f"({self._print(expr.lhs)} {expr.rel_op} {self._print(expr.rhs)})"

    def _print_Pow(self, expr: sp.Pow) -> str:
        base, exp = expr.args
        if exp == sp.Rational(1, 2):
            return f"vsqrt({self._vd(base)})"
        if exp == sp.Rational(-1, 2):
            return f"(1.0/vsqrt({self._vd(base)}))"
        if not exp.is_number:
            return f"vpow({self._vd(base)}, {self.scalar._print(exp)})"
        if exp.is_Integer:
            return super()._print_Pow(expr)
        raise ValueError(f"no vector form for the power {expr}")

    def _print_sin(self, expr: sp.sin) -> str:
        return f"vsin({self._vd(expr.args[0])})"

    def _print_Function(self, expr) -> str:
        raise ValueError(f"no vector form for {expr.func}")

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
- ``_print_Function`` and the functions of `VECTOR_FUNCTIONS`: ``v<name>``,
  glibc's vector version (libmvec) where the build has it (x86-64, AVX2 for 4
  lanes or AVX-512 for 8, `-DSYMC_USE_MVEC`), else libm's function lane by lane.
- ``_print_Abs``, ``_print_sign``, ``_print_Heaviside``, ``_print_floor``,
  ``_print_ceiling``, ``_print_polygamma``, ``_print_SinSign``: lane-wise forms
  of the scalar helpers.

Lane-wise arithmetic is that of the scalar helpers: the same IEEE operations
in the same order, selected rather than branched (and `-ffp-contract=off`
keeps the compiler from fusing them).  The vector width is chosen when the C
is compiled: 8 lanes where the target has AVX-512, else 4 (`-DSYMC_W=…`
overrides it; 1 builds the same code one element at a time).
"""

from __future__ import annotations

import sympy as sp

from symcompile.emit.printer import MAX_POWI, MAX_UNROLLED_POWER, SymcompileCPrinter, is_half
from symcompile.functions import SinSign

# The parts every kernel needs: the vector types, selects, the "any lane" test, loads and stores.
VECTOR_BASE = """\
#ifndef SYMC_W  /* elements per vector; -DSYMC_W=1 builds the same code one element at a time */
#if defined(__AVX512F__)
#define SYMC_W 8
#else
#define SYMC_W 4
#endif
#endif
#if defined(__AVX512F__)
#include <immintrin.h>  /* AVX-512's mask test and square root */
#endif
/* AVX's two instructions (vptest, vsqrtpd) through GCC/Clang builtins, not <immintrin.h>:
   parsing that header was half of a kernel's compile time (0.99 s -> 0.50 s at -O3 here) */
typedef double symc_v4df __attribute__((vector_size(32)));
typedef long long symc_v4di __attribute__((vector_size(32)));
typedef double vd __attribute__((vector_size(SYMC_W * sizeof(double))));
typedef int64_t vm __attribute__((vector_size(SYMC_W * sizeof(double))));
typedef double vd4 __attribute__((vector_size(4 * sizeof(double))));  /* one AVX register */
#if SYMC_W == 8
/* 8 lanes as two 4-lane halves where the CPU has no 512-bit registers: two independent blocks
   interleaved instruction by instruction (their latency chains overlap) */
#define LO(v) __builtin_shufflevector(v, v, 0, 1, 2, 3)
#define HI(v) __builtin_shufflevector(v, v, 4, 5, 6, 7)
#define JOIN(a, b) __builtin_shufflevector(a, b, 0, 1, 2, 3, 4, 5, 6, 7)
#endif
/* a scalar in every lane; x - (+0) is x for every x, where (+0) + x would turn -0 into +0 */
#define VB(x) ((x) - (vd){0})
#define vbool(c) ((vm){0} - (int64_t)((c) != 0))

/* a lane-wise select; with AVX one vblendvpd on the mask's sign bits (a mask lane is all ones or
   zero, so the same bits): GCC turned the three logic operations into a blend in few places, and
   the selects were a sixth of the kernel's instructions (7 % of a frame here) */
#if defined(__AVX__) && SYMC_W == 4
static inline vd vsel(vm m, vd a, vd b)
{
    return (vd)__builtin_ia32_blendvpd256((symc_v4df)b, (symc_v4df)a, (symc_v4df)m);
}
#elif defined(__AVX__) && !defined(__AVX512F__) && SYMC_W == 8
static inline vd vsel(vm m, vd a, vd b)
{
    return JOIN((vd4)__builtin_ia32_blendvpd256((symc_v4df)LO(b), (symc_v4df)LO(a), (symc_v4df)LO(m)),
                (vd4)__builtin_ia32_blendvpd256((symc_v4df)HI(b), (symc_v4df)HI(a), (symc_v4df)HI(m)));
}
#else
static inline vd vsel(vm m, vd a, vd b) { return (vd)((m & (vm)a) | (~m & (vm)b)); }
#endif

/* lane-wise comparisons; without AVX-512, GCC compares an 8-lane vector lane by lane (vcomisd and
   branches), so there they compare the two AVX halves */
#if SYMC_W == 8 && !defined(__AVX512F__)
#define SYMC_COMPARE(name, op) \
    static inline vm name(vd a, vd b) { return JOIN(LO(a) op LO(b), HI(a) op HI(b)); }
#else
#define SYMC_COMPARE(name, op) static inline vm name(vd a, vd b) { return a op b; }
#endif
SYMC_COMPARE(vlt, <) SYMC_COMPARE(vle, <=) SYMC_COMPARE(vgt, >) SYMC_COMPARE(vge, >=)
SYMC_COMPARE(veq, ==) SYMC_COMPARE(vne, !=)

#if defined(__AVX__) && SYMC_W == 4
/* one vptest: a lane-by-lane OR took ~8 % of a frame */
static inline int vany(vm m) { return !__builtin_ia32_ptestz256((symc_v4di)m, (symc_v4di)m); }
#elif defined(__AVX512F__) && SYMC_W == 8
static inline int vany(vm m) { return _mm512_test_epi64_mask((__m512i)m, (__m512i)m) != 0; }
#elif defined(__AVX__) && SYMC_W == 8
static inline int vany(vm m)
{
    const symc_v4di any = (symc_v4di)(LO(m) | HI(m));
    return !__builtin_ia32_ptestz256(any, any);
}
#else
static inline int vany(vm m)
{
    /* lanes read through memcpy: with the subscript m[l], GCC 12 at -O2 and above
       rendered wrong chambers for SYMC_W=1 (tests/test_jit.py compares it with 4 lanes) */
    int64_t lanes[SYMC_W], r = 0;
    __builtin_memcpy(lanes, &m, sizeof m);
    for (int l = 0; l < SYMC_W; ++l) r |= lanes[l];
    return r != 0;
}
#endif

static inline vd vramp(int64_t first)
{
    /* (first, first + 1, ...) as doubles: the column indices of a block */
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = (double)(first + l);
    return r;
}

static inline vd vload(const double *src, int lanes)
{
    /* a block of a contiguous array; a row's last, partial block reads only its lanes */
    vd r = VB(0.0);
    if (lanes == SYMC_W) __builtin_memcpy(&r, src, sizeof r);
    else for (int l = 0; l < lanes; ++l) r[l] = src[l];
    return r;
}

static inline void vstore(double *dst, vd v)
{
    __builtin_memcpy(dst, &v, sizeof v);
}

/* a select onto +0 is one AND, the same bits (a mask lane is all ones or zero): GCC made a
   blend with zero a compare and an AND.  With GCC, vandpd rather than the integer vpand that
   `m & a` gives it: with vpand the depth-2 kernel lost 2.5 %.  (Clang has no such builtins and
   picks the AND's domain itself.) */
#if defined(__AVX__) && SYMC_W == 4 && !defined(__clang__)
static inline vd vkeep(vm m, vd a)  /* a where m, else +0 */
{
    return (vd)__builtin_ia32_andpd256((symc_v4df)m, (symc_v4df)a);
}
static inline vd vdrop(vm m, vd b)  /* +0 where m, else b */
{
    return (vd)__builtin_ia32_andnpd256((symc_v4df)m, (symc_v4df)b);
}
#elif defined(__AVX__) && !defined(__AVX512F__) && SYMC_W == 8 && !defined(__clang__)
static inline vd vkeep(vm m, vd a)
{
    return JOIN((vd4)__builtin_ia32_andpd256((symc_v4df)LO(m), (symc_v4df)LO(a)),
                (vd4)__builtin_ia32_andpd256((symc_v4df)HI(m), (symc_v4df)HI(a)));
}
static inline vd vdrop(vm m, vd b)
{
    return JOIN((vd4)__builtin_ia32_andnpd256((symc_v4df)LO(m), (symc_v4df)LO(b)),
                (vd4)__builtin_ia32_andnpd256((symc_v4df)HI(m), (symc_v4df)HI(b)));
}
#else
static inline vd vkeep(vm m, vd a) { return (vd)(m & (vm)a); }
static inline vd vdrop(vm m, vd b) { return (vd)(~m & (vm)b); }
#endif

static inline vd vbits(vm m)
{
    /* a truth value as the number 1 or 0 */
    return vkeep(m, VB(1.0));
}

#if (SYMC_W == 4 || SYMC_W == 8) && (defined(__clang__) || __GNUC__ >= 12)
/* a whole block's outputs in a few vector stores instead of lane-by-lane ones */
#define SYMC_VECTOR_STORES 1
typedef int32_t symc_vi __attribute__((vector_size(16)));
typedef uint8_t symc_vb __attribute__((vector_size(4)));
typedef uint8_t symc_v16b __attribute__((vector_size(16)));

static inline void vstore_rgb4(double *dst, vd4 r, vd4 g, vd4 b)
{
    /* r0 g0 b0 r1 | g1 b1 r2 g2 | b2 r3 g3 b3 */
    const vd4 rg01 = __builtin_shufflevector(r, g, 0, 4, 1, 5), rg23 = __builtin_shufflevector(r, g, 2, 6, 3, 7);
    const vd4 v0 = __builtin_shufflevector(rg01, b, 0, 1, 4, 2);
    const vd4 v1 = __builtin_shufflevector(__builtin_shufflevector(rg01, rg23, 3, 4, 5, 0), b, 0, 5, 1, 2);
    const vd4 v2 = __builtin_shufflevector(rg23, b, 6, 2, 3, 7);
    __builtin_memcpy(dst, &v0, sizeof v0);
    __builtin_memcpy(dst + 4, &v1, sizeof v1);
    __builtin_memcpy(dst + 8, &v2, sizeof v2);
}

static inline void vstore_pair4(double *dst, vd4 a, vd4 b)
{
    const vd4 v0 = __builtin_shufflevector(a, b, 0, 4, 1, 5), v1 = __builtin_shufflevector(a, b, 2, 6, 3, 7);
    __builtin_memcpy(dst, &v0, sizeof v0);
    __builtin_memcpy(dst + 4, &v1, sizeof v1);
}

static inline void vstore_t44(double *dst, int64_t stride, vd4 a, vd4 b, vd4 c, vd4 d)
{
    /* the 4x4 block's transpose: element l's values a[l] b[l] c[l] d[l] at dst + l * stride */
    const vd4 ab01 = __builtin_shufflevector(a, b, 0, 4, 1, 5), ab23 = __builtin_shufflevector(a, b, 2, 6, 3, 7);
    const vd4 cd01 = __builtin_shufflevector(c, d, 0, 4, 1, 5), cd23 = __builtin_shufflevector(c, d, 2, 6, 3, 7);
    const vd4 r0 = __builtin_shufflevector(ab01, cd01, 0, 1, 4, 5);
    const vd4 r1 = __builtin_shufflevector(ab01, cd01, 2, 3, 6, 7);
    const vd4 r2 = __builtin_shufflevector(ab23, cd23, 0, 1, 4, 5);
    const vd4 r3 = __builtin_shufflevector(ab23, cd23, 2, 3, 6, 7);
    __builtin_memcpy(dst, &r0, sizeof r0);
    __builtin_memcpy(dst + stride, &r1, sizeof r1);
    __builtin_memcpy(dst + 2 * stride, &r2, sizeof r2);
    __builtin_memcpy(dst + 3 * stride, &r3, sizeof r3);
}

static inline void vstore_u84(uint8_t *dst, vd4 code)
{
    /* truncations, as (uint8_t)(double) lane by lane: codes are small whole numbers, so a byte is
       the low byte of its int32 (one vpshufb; GCC's int32 -> uint8 conversion went lane by lane
       through general registers, 7 instructions a pixel) */
    const symc_v16b words = (symc_v16b)__builtin_convertvector(code, symc_vi);
    const symc_vb bytes = __builtin_shufflevector(words, words, 0, 4, 8, 12);
    __builtin_memcpy(dst, &bytes, sizeof bytes);
}

#if SYMC_W == 4
#define vstore_rgb vstore_rgb4
#define vstore_pair vstore_pair4
#define vstore_t4 vstore_t44
#define vstore_u8 vstore_u84
#else
static inline void vstore_rgb(double *dst, vd r, vd g, vd b)
{
    vstore_rgb4(dst, LO(r), LO(g), LO(b));
    vstore_rgb4(dst + 12, HI(r), HI(g), HI(b));
}

static inline void vstore_pair(double *dst, vd a, vd b)
{
    vstore_pair4(dst, LO(a), LO(b));
    vstore_pair4(dst + 8, HI(a), HI(b));
}

static inline void vstore_t4(double *dst, int64_t stride, vd a, vd b, vd c, vd d)
{
    vstore_t44(dst, stride, LO(a), LO(b), LO(c), LO(d));
    vstore_t44(dst + 4 * stride, stride, HI(a), HI(b), HI(c), HI(d));
}

static inline void vstore_u8(uint8_t *dst, vd code)
{
    vstore_u84(dst, LO(code));
    vstore_u84(dst + 4, HI(code));
}
#endif
#endif
"""

# sympy function → (libm name, arity, libmvec has it).  A function not listed
# here has no vector form, and the printer refuses it.
VECTOR_FUNCTIONS: dict[str, tuple[str, int, bool]] = {
    "sin": ("sin", 1, True), "cos": ("cos", 1, True), "tan": ("tan", 1, True),
    "asin": ("asin", 1, True), "acos": ("acos", 1, True), "atan": ("atan", 1, True),
    "sinh": ("sinh", 1, True), "cosh": ("cosh", 1, True), "tanh": ("tanh", 1, True),
    "asinh": ("asinh", 1, True), "acosh": ("acosh", 1, True), "atanh": ("atanh", 1, True),
    "exp": ("exp", 1, True), "log": ("log", 1, True),
    "erf": ("erf", 1, True), "erfc": ("erfc", 1, True),
    "gamma": ("tgamma", 1, False), "loggamma": ("symc_lgamma", 1, False),
    "atan2": ("atan2", 2, True),
}


def _lanewise(name: str, cfunc: str, arity: int, mvec: bool) -> str:
    params = ", ".join(f"vd a{k}" for k in range(arity))
    lanes = ", ".join(f"a{k}[l]" for k in range(arity))
    fallback = (f"static inline vd {name}({params})\n{{\n    vd r;\n"
                f"    for (int l = 0; l < SYMC_W; ++l) r[l] = {cfunc}({lanes});\n    return r;\n}}\n")
    if not mvec:
        return fallback
    v = "v" * arity
    arms = []
    for isa, width, vtype, feature in (("d", 4, "symc_v4df", "__AVX2__"), ("e", 8, "__m512d", "__AVX512F__")):
        sym = f"_ZGV{isa}N{width}{v}_{cfunc}"
        casts = ", ".join(f"({vtype})a{k}" for k in range(arity))
        arms.append(f"defined(SYMC_USE_MVEC) && SYMC_W == {width} && defined({feature})\n"
                    f"extern {vtype} {sym}({', '.join([vtype] * arity)});  /* glibc's libmvec */\n"
                    f"static inline vd {name}({params}) {{ return (vd){sym}({casts}); }}\n")
    sym = f"_ZGVdN4{v}_{cfunc}"
    lo, hi = (", ".join(f"(symc_v4df){half}(a{k})" for k in range(arity)) for half in ("LO", "HI"))
    arms.append(f"defined(SYMC_USE_MVEC) && SYMC_W == 8 && defined(__AVX2__)\n"
                f"extern symc_v4df {sym}({', '.join(['symc_v4df'] * arity)});\n"
                f"static inline vd {name}({params}) {{ return JOIN((vd4){sym}({lo}), (vd4){sym}({hi})); }}\n")
    return f"#if {arms[0]}#elif {arms[1]}#elif {arms[2]}#else\n{fallback}#endif\n"


def _number_first(name: str, op: str, rule: str) -> str:
    """v<op>(c, x) for a number c that is not NaN: one vmaxpd/vminpd (`rule`), else the NaN-testing helper."""
    avx = f"__builtin_ia32_{op}pd256"
    return (f"static inline vd {name}(vd c, vd x)\n{{\n"
            f"    /* v{op}(c, x) for a number c that is not NaN: {rule} */\n"
            f"#if defined(__AVX__) && SYMC_W == 4\n"
            f"    return (vd){avx}((symc_v4df)c, (symc_v4df)x);\n"
            f"#elif defined(__AVX512F__) && SYMC_W == 8\n"
            f"    return (vd)_mm512_{op}_pd((__m512d)c, (__m512d)x);\n"
            f"#elif defined(__AVX__) && SYMC_W == 8\n"
            f"    return JOIN((vd4){avx}((symc_v4df)LO(c), (symc_v4df)LO(x)),\n"
            f"                (vd4){avx}((symc_v4df)HI(c), (symc_v4df)HI(x)));\n"
            f"#else\n    return v{op}(c, x);\n#endif\n}}\n")


VECTOR_HELPERS: dict[str, str] = {
    "vsqrt": """\
static inline vd vsqrt(vd x)
{
#if defined(__AVX__) && SYMC_W == 4
    return (vd)__builtin_ia32_sqrtpd256((symc_v4df)x);
#elif defined(__AVX512F__) && SYMC_W == 8
    return (vd)_mm512_sqrt_pd((__m512d)x);
#elif defined(__AVX__) && SYMC_W == 8
    return JOIN((vd4)__builtin_ia32_sqrtpd256((symc_v4df)LO(x)), (vd4)__builtin_ia32_sqrtpd256((symc_v4df)HI(x)));
#else
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = sqrt(x[l]);
    return r;
#endif
}
""",
    "vmax": """\
static inline vd vmax(vd a, vd b)
{
    /* numpy.maximum semantics: a NaN in either operand is the result */
    vm nan = vne(a, a) | vne(b, b);
    return vsel(nan, a + b, vsel(vgt(a, b), a, b));
}
""",
    "vmin": """\
static inline vd vmin(vd a, vd b)
{
    vm nan = vne(a, a) | vne(b, b);
    return vsel(nan, a + b, vsel(vlt(a, b), a, b));
}
""",
    "vmaxn": _number_first("vmaxn", "max", "c where c > x, else x (NaN or not; of two zeros, x's),\n"
                           "       which is vmaxpd's rule with c first: one instruction where vmax takes five"),
    "vminn": _number_first("vminn", "min", "c where c < x, else x (vminpd's rule with c first)"),
    "vpow": """\
static inline vd vpow(vd x, double y)
{
    /* as symc_pow, lane-wise: integer exponents by binary powering, others by pow().  The same
       products, less two: symc_pow's first, 1.0 * base, is base exactly, and its last squaring is
       never used (x^16: 4 multiplies, not 6) */
    if (y >= 1.0 && y <= 1024.0 && y == (double)(int)y) {
        int n = (int)y;
        vd base = x;
        for (; !(n & 1); n >>= 1) base *= base;
        vd result = base;
        for (n >>= 1; n; n >>= 1) {
            base *= base;
            if (n & 1) result *= base;
        }
        return result;
    }
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = pow(x[l], y);
    return r;
}
""",
    "vpowi": """\
static inline vd vpowi(vd x, int n)
{
    /* as symc_powi, lane-wise */
    vd result = VB(1.0), base = x;
    for (unsigned m = n < 0 ? -(unsigned)n : (unsigned)n; m; m >>= 1) {
        if (m & 1) result *= base;
        base *= base;
    }
    return n < 0 ? 1.0 / result : result;
}
""",
    "vpowv": _lanewise("vpowv", "pow", 2, True),
    "vabs": """\
static inline vd vabs(vd x)
{
    const vm sign = (vm){0} + (-0x7fffffffffffffffLL - 1);  /* the sign bit: VB(-0.0) would be +0.0 */
    return (vd)((vm)x & ~sign);  /* cleared, as fabs */
}
""",
    "vsign": """\
static inline vd vsign(vd x)
{
    return vsel(vgt(x, VB(0.0)), VB(1.0), vsel(vlt(x, VB(0.0)), VB(-1.0), vsel(veq(x, VB(0.0)), VB(0.0), x)));
}
""",
    "vheaviside": """\
static inline vd vheaviside(vd x, vd h0)
{
    return vsel(vgt(x, VB(0.0)), VB(1.0), vsel(vlt(x, VB(0.0)), VB(0.0), vsel(veq(x, VB(0.0)), h0, x)));
}
""",
    "vfloor": """\
static inline vd vfloor(vd x)
{
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = floor(x[l]);
    return r;
}
""",
    "vceil": """\
static inline vd vceil(vd x)
{
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = ceil(x[l]);
    return r;
}
""",
    "vdigamma": _lanewise("vdigamma", "symc_digamma", 1, False),
    "vsinsign": """\
static inline vd vsinsign(vd p)
{
    /* as symc_sinsign, on whole vectors: adding 1.5*2^52 rounds p/pi to the nearest integer k (below
       2^51), whose parity is then the sum's last bit; far lanes take sin()'s sign */
    const vd t = p * 0.31830988618379067154 + 6755399441055744.0;
    const vd k = t - 6755399441055744.0;
    const vd r = (((p - k * 3.14159265346825122834) - k * 1.21542010126079319532e-10)
                  - k * 4.04453249742233291160e-21) - k * 1.69568553207377991399e-31;
    const vm odd = (vm){0} - ((vm)t & 1);  /* the last bit as a whole-lane mask */
    const vd s = vsel(vgt(r, VB(0.0)), VB(1.0), vsel(vlt(r, VB(0.0)), VB(-1.0), VB(0.0)));
    vd sign = vsel(odd, -s, s);
    const vm far = ~vlt(vabs(p), VB(3.2e6));
    if (vany(far)) {
        const vd sine = vsin(p);
        sign = vsel(far, vsel(vgt(sine, VB(0.0)), VB(1.0), vsel(vlt(sine, VB(0.0)), VB(-1.0), p)), sign);
    }
    return sign;
}
""",    **{f"v{name}": _lanewise(f"v{name}", cfunc, arity, mvec)
       for name, (cfunc, arity, mvec) in VECTOR_FUNCTIONS.items()},
}

_COMPARE = {"<": "vlt", "<=": "vle", ">": "vgt", ">=": "vge", "==": "veq", "!=": "vne"}

# how `_vd` prints +0 (a Piecewise's final 0): the selects onto it are one AND (`vkeep`)
_POSITIVE_ZERO = ("VB(0)", "VB(0.0)")

_EXPENSIVE = (sp.sin, sp.cos, sp.exp, sp.log, sp.tan, SinSign)


def _expensive(expr: sp.Basic) -> bool:
    if expr.atoms(*_EXPENSIVE):
        return True
    return any(not p.exp.is_number for p in expr.atoms(sp.Pow))


class VectorCPrinter(SymcompileCPrinter):
    """Prints expressions over `vector` symbols as vd/vm code (overrides: module docstring)."""

    MAX_FUNCTION, MIN_FUNCTION = "vmax", "vmin"

    def __init__(self, vector: set[sp.Symbol]):
        super().__init__()
        self.vector = vector  # the element-level symbols: everything else is a scalar
        self.scalar = SymcompileCPrinter()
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
        name = type(expr).__name__
        if name not in VECTOR_FUNCTIONS or len(expr.args) != VECTOR_FUNCTIONS[name][1]:
            raise ValueError(f"no vector form for {expr.func}")
        return self._call(f"v{name}", *expr.args)

    # sympy's C printer routes these through its known-function table; on vectors they are ours
    def _print_sin(self, expr) -> str:
        return self._print_Function(expr)

    _print_cos = _print_tan = _print_asin = _print_acos = _print_atan = _print_sin
    _print_sinh = _print_cosh = _print_tanh = _print_asinh = _print_acosh = _print_atanh = _print_sin
    _print_exp = _print_log = _print_erf = _print_erfc = _print_gamma = _print_loggamma = _print_sin
    _print_atan2 = _print_sin

    def _print_Abs(self, expr) -> str:
        return self._call("vabs", expr.args[0])

    def _print_sign(self, expr) -> str:
        return self._call("vsign", expr.args[0])

    def _print_floor(self, expr) -> str:
        return self._call("vfloor", expr.args[0])

    def _print_ceiling(self, expr) -> str:
        return self._call("vceil", expr.args[0])

    def _print_Heaviside(self, expr) -> str:
        x, *h0 = expr.args
        return self._call("vheaviside", x, h0[0] if h0 else sp.S.Half)

    def _print_SinSign(self, expr) -> str:
        return self._call("vsinsign", expr.args[0])

    def _print_polygamma(self, expr) -> str:
        order, x = expr.args
        if order != 0:
            raise ValueError(f"no vector form for {expr}: only polygamma(0, x) (digamma)")
        return self._call("vdigamma", x)

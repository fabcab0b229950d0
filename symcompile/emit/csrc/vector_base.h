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
#define SYMC_COMPARE(name, op)     static inline vm name(vd a, vd b) { return JOIN(LO(a) op LO(b), HI(a) op HI(b)); }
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

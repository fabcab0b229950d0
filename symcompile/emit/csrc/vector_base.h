#ifndef SYMC_W  /* elements per vector; -DSYMC_W=1 builds the same code one element at a time */
#if defined(__AVX512F__)
#define SYMC_W @avx2@
#else
#define SYMC_W @avx@
#endif
#endif
#if defined(__AVX512F__)
#include <immintrin.h>  /* AVX-512's mask test and square root */
#endif
/* AVX's two instructions (vptest, vsqrtpd) through GCC/Clang builtins, not <immintrin.h>:
   parsing that header was half of a kernel's compile time (0.99 s -> 0.50 s at -O3 here) */
typedef @real@ @reg@ __attribute__((vector_size(32)));
typedef long long symc_v4di __attribute__((vector_size(32)));
typedef @real@ vd __attribute__((vector_size(SYMC_W * sizeof(@real@))));
typedef @mask@ vm __attribute__((vector_size(SYMC_W * sizeof(@real@))));
typedef @real@ @half@ __attribute__((vector_size(@avx@ * sizeof(@real@))));  /* one AVX register */
#if SYMC_W == @avx2@
/* 8 lanes as two 4-lane halves where the CPU has no 512-bit registers: two independent blocks
   interleaved instruction by instruction (their latency chains overlap) */
#define LO(v) __builtin_shufflevector(v, v, @lo@)
#define HI(v) __builtin_shufflevector(v, v, @hi@)
#define JOIN(a, b) __builtin_shufflevector(a, b, @join@)
#endif
/* a scalar in every lane; x - (+0) is x for every x, where (+0) + x would turn -0 into +0 */
#define VB(x) ((x) - (vd){0})
#define vbool(c) ((vm){0} - (@mask@)((c) != 0))

/* a lane-wise select; with AVX one vblendvpd on the mask's sign bits (a mask lane is all ones or
   zero, so the same bits): GCC turned the three logic operations into a blend in few places, and
   the selects were a sixth of the kernel's instructions (7 % of a frame here) */
#if defined(__AVX__) && SYMC_W == @avx@
static inline vd vsel(vm m, vd a, vd b)
{
    return (vd)__builtin_ia32_blendv@p@256((@reg@)b, (@reg@)a, (@reg@)m);
}
#elif defined(__AVX__) && !defined(__AVX512F__) && SYMC_W == @avx2@
static inline vd vsel(vm m, vd a, vd b)
{
    return JOIN((@half@)__builtin_ia32_blendv@p@256((@reg@)LO(b), (@reg@)LO(a), (@reg@)LO(m)),
                (@half@)__builtin_ia32_blendv@p@256((@reg@)HI(b), (@reg@)HI(a), (@reg@)HI(m)));
}
#else
static inline vd vsel(vm m, vd a, vd b) { return (vd)((m & (vm)a) | (~m & (vm)b)); }
#endif

/* lane-wise comparisons; without AVX-512, GCC compares an 8-lane vector lane by lane (vcomisd and
   branches), so there they compare the two AVX halves */
#if SYMC_W == @avx2@ && !defined(__AVX512F__)
#define SYMC_COMPARE(name, op)     static inline vm name(vd a, vd b) { return JOIN(LO(a) op LO(b), HI(a) op HI(b)); }
#else
#define SYMC_COMPARE(name, op) static inline vm name(vd a, vd b) { return a op b; }
#endif
SYMC_COMPARE(vlt, <) SYMC_COMPARE(vle, <=) SYMC_COMPARE(vgt, >) SYMC_COMPARE(vge, >=)
SYMC_COMPARE(veq, ==) SYMC_COMPARE(vne, !=)

#if defined(__AVX__) && SYMC_W == @avx@
/* one vptest: a lane-by-lane OR took ~8 % of a frame */
static inline int vany(vm m) { return !__builtin_ia32_ptestz256((symc_v4di)m, (symc_v4di)m); }
#elif defined(__AVX512F__) && SYMC_W == @avx2@
static inline int vany(vm m) { return _mm512_test_epi@bits@_mask((__m512i)m, (__m512i)m) != 0; }
#elif defined(__AVX__) && SYMC_W == @avx2@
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
    @mask@ lanes[SYMC_W], r = 0;
    __builtin_memcpy(lanes, &m, sizeof m);
    for (int l = 0; l < SYMC_W; ++l) r |= lanes[l];
    return r != 0;
}
#endif

static inline vd vramp(int64_t first)
{
    /* (first, first + 1, ...) as @real@s: the column indices of a block */
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = (@real@)(first + l);
    return r;
}

static inline vd vload(const @real@ *src, int lanes)
{
    /* a block of a contiguous array; a row's last, partial block reads only its lanes */
    vd r = VB(0.0);
    if (lanes == SYMC_W) __builtin_memcpy(&r, src, sizeof r);
    else for (int l = 0; l < lanes; ++l) r[l] = src[l];
    return r;
}

static inline void vstore(@real@ *dst, vd v)
{
    __builtin_memcpy(dst, &v, sizeof v);
}

/* a select onto +0 is one AND, the same bits (a mask lane is all ones or zero): GCC made a
   blend with zero a compare and an AND.  With GCC, vandpd rather than the integer vpand that
   `m & a` gives it: with vpand the depth-2 kernel lost 2.5 %.  (Clang has no such builtins and
   picks the AND's domain itself.) */
#if defined(__AVX__) && SYMC_W == @avx@ && !defined(__clang__)
static inline vd vkeep(vm m, vd a)  /* a where m, else +0 */
{
    return (vd)__builtin_ia32_and@p@256((@reg@)m, (@reg@)a);
}
static inline vd vdrop(vm m, vd b)  /* +0 where m, else b */
{
    return (vd)__builtin_ia32_andn@p@256((@reg@)m, (@reg@)b);
}
#elif defined(__AVX__) && !defined(__AVX512F__) && SYMC_W == @avx2@ && !defined(__clang__)
static inline vd vkeep(vm m, vd a)
{
    return JOIN((@half@)__builtin_ia32_and@p@256((@reg@)LO(m), (@reg@)LO(a)),
                (@half@)__builtin_ia32_and@p@256((@reg@)HI(m), (@reg@)HI(a)));
}
static inline vd vdrop(vm m, vd b)
{
    return JOIN((@half@)__builtin_ia32_andn@p@256((@reg@)LO(m), (@reg@)LO(b)),
                (@half@)__builtin_ia32_andn@p@256((@reg@)HI(m), (@reg@)HI(b)));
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


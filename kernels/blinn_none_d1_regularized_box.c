/* symcompile kernel blinn_none_d1_regularized_box — generated from the sympy front end, do not edit.
 * front end f118e3c147718ce8; regenerate with `python build.py`.
 * model=blinn selftest=none depth=1 assembly=regularized filter=box
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

static inline double symc_min(double a, double b)
{
    if (a != a || b != b) return a + b;
    return a < b ? a : b;
}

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

static inline vd vmax(vd a, vd b)
{
    /* numpy.maximum semantics: a NaN in either operand is the result */
    vm nan = vne(a, a) | vne(b, b);
    return vsel(nan, a + b, vsel(vgt(a, b), a, b));
}

static inline vd vmin(vd a, vd b)
{
    vm nan = vne(a, a) | vne(b, b);
    return vsel(nan, a + b, vsel(vlt(a, b), a, b));
}

static inline vd vmaxn(vd c, vd x)
{
    /* vmax(c, x) for a number c that is not NaN: c where c > x, else x (NaN or not; of two zeros, x's),
       which is vmaxpd's rule with c first: one instruction where vmax takes five */
#if defined(__AVX__) && SYMC_W == 4
    return (vd)__builtin_ia32_maxpd256((symc_v4df)c, (symc_v4df)x);
#elif defined(__AVX512F__) && SYMC_W == 8
    return (vd)_mm512_max_pd((__m512d)c, (__m512d)x);
#elif defined(__AVX__) && SYMC_W == 8
    return JOIN((vd4)__builtin_ia32_maxpd256((symc_v4df)LO(c), (symc_v4df)LO(x)),
                (vd4)__builtin_ia32_maxpd256((symc_v4df)HI(c), (symc_v4df)HI(x)));
#else
    return vmax(c, x);
#endif
}

static inline vd vminn(vd c, vd x)
{
    /* vmin(c, x) for a number c that is not NaN: c where c < x, else x (vminpd's rule with c first) */
#if defined(__AVX__) && SYMC_W == 4
    return (vd)__builtin_ia32_minpd256((symc_v4df)c, (symc_v4df)x);
#elif defined(__AVX512F__) && SYMC_W == 8
    return (vd)_mm512_min_pd((__m512d)c, (__m512d)x);
#elif defined(__AVX__) && SYMC_W == 8
    return JOIN((vd4)__builtin_ia32_minpd256((symc_v4df)LO(c), (symc_v4df)LO(x)),
                (vd4)__builtin_ia32_minpd256((symc_v4df)HI(c), (symc_v4df)HI(x)));
#else
    return vmin(c, x);
#endif
}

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

static inline vd vabs(vd x)
{
    const vm sign = (vm){0} + (-0x7fffffffffffffffLL - 1);  /* the sign bit: VB(-0.0) would be +0.0 */
    return (vd)((vm)x & ~sign);  /* cleared, as fabs */
}

static inline vd vfloor(vd x)
{
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = floor(x[l]);
    return r;
}

#if defined(SYMC_USE_MVEC) && SYMC_W == 4 && defined(__AVX2__)
extern symc_v4df _ZGVdN4v_sin(symc_v4df);  /* glibc's libmvec */
static inline vd vsin(vd a0) { return (vd)_ZGVdN4v_sin((symc_v4df)a0); }
#elif defined(SYMC_USE_MVEC) && SYMC_W == 8 && defined(__AVX512F__)
extern __m512d _ZGVeN8v_sin(__m512d);  /* glibc's libmvec */
static inline vd vsin(vd a0) { return (vd)_ZGVeN8v_sin((__m512d)a0); }
#elif defined(SYMC_USE_MVEC) && SYMC_W == 8 && defined(__AVX2__)
extern symc_v4df _ZGVdN4v_sin(symc_v4df);
static inline vd vsin(vd a0) { return JOIN((vd4)_ZGVdN4v_sin((symc_v4df)LO(a0)), (vd4)_ZGVdN4v_sin((symc_v4df)HI(a0))); }
#else
static inline vd vsin(vd a0)
{
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = sin(a0[l]);
    return r;
}
#endif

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

const char *symc_info(void) { return "{\"name\":\"blinn_none_d1_regularized_box\",\"params\":[\"R\",\"e\",\"R2\",\"Cb_x\",\"Cb_y\",\"Cb_z\",\"b_on\",\"floor_on\",\"L0_x\",\"L0_y\",\"L0_z\",\"L0_r\",\"L0_g\",\"L0_b\",\"L0_on\",\"L1_x\",\"L1_y\",\"L1_z\",\"L1_r\",\"L1_g\",\"L1_b\",\"L1_on\",\"ambient_r\",\"ambient_g\",\"ambient_b\",\"matA_r\",\"matA_g\",\"matA_b\",\"matB_r\",\"matB_g\",\"matB_b\",\"ka\",\"kd\",\"ks\",\"shin\",\"krA\",\"krB\",\"krf\",\"alpha\",\"eps\",\"magnify\",\"cx\",\"cy\"],\"flags\":[\"L0_on\",\"L1_on\",\"b_on\",\"floor_on\"],\"arrays\":[],\"outputs\":[[\"radiance\",\"f64\",3,false],[\"pcode\",\"u8\",1,false],[\"rcode\",\"u8\",1,false],[\"t\",\"f64\",2,true]]}"; }

int symc_run(const double *sc, const double *const *arrays, const int64_t *strides,
              int64_t n_rows, int64_t n_cols, int64_t r0, int64_t r1, int64_t c0, int64_t c1,
              void *const *outputs, int64_t tile_rows, int64_t tile_cols, int64_t *next)
{
    (void)arrays; (void)strides; (void)n_rows; (void)n_cols;
    double *const o0 = (double *)outputs[0];
    uint8_t *const o1 = (uint8_t *)outputs[1];
    uint8_t *const o2 = (uint8_t *)outputs[2];
    double *const o3 = (double *)outputs[3];
    /* per call */
    const double R = sc[0];
    const double e = sc[1];
    const double R2 = sc[2];
    const double Cb_x = sc[3];
    const double Cb_y = sc[4];
    const double Cb_z = sc[5];
    const int b_on = sc[6] != 0.0;
    const int floor_on = sc[7] != 0.0;
    const double L0_x = sc[8];
    const double L0_y = sc[9];
    const double L0_z = sc[10];
    const double L0_r = sc[11];
    const double L0_g = sc[12];
    const double L0_b = sc[13];
    const int L0_on = sc[14] != 0.0;
    const double L1_x = sc[15];
    const double L1_y = sc[16];
    const double L1_z = sc[17];
    const double L1_r = sc[18];
    const double L1_g = sc[19];
    const double L1_b = sc[20];
    const int L1_on = sc[21] != 0.0;
    const double ambient_r = sc[22];
    const double ambient_g = sc[23];
    const double ambient_b = sc[24];
    const double matA_r = sc[25];
    const double matA_g = sc[26];
    const double matA_b = sc[27];
    const double matB_r = sc[28];
    const double matB_g = sc[29];
    const double matB_b = sc[30];
    const double ka = sc[31];
    const double kd = sc[32];
    const double ks = sc[33];
    const double shin = sc[34];
    const double krA = sc[35];
    const double krB = sc[36];
    const double krf = sc[37];
    const double alpha = sc[38];
    const double eps = sc[39];
    const double magnify = sc[40];
    const double cx = sc[41];
    const double cy = sc[42];
    const double H = (double)n_rows;
    const double W = (double)n_cols;
    const double cs0 = (R*R);
    const double cs1 = (e*e);
    const double cs2 = -cs1;
    const double cs3 = -cs0 - cs2;
    const double view_half = (5.0/4.0)*R*e*magnify/sqrt(cs3);
    const double view_s = 2*view_half/symc_min(H, W);
    const double p_A_b = cs2;
    const double p_A_c = cs3;
    const double p_B_oc_x = -Cb_x;
    const double p_B_oc_y = -Cb_y;
    const double cs6 = -e;
    const double p_B_oc_z = -Cb_z - cs6;
    const double cs7 = -(R2*R2);
    const double p_B_c = cs7 + (p_B_oc_x*p_B_oc_x) + (p_B_oc_y*p_B_oc_y) + (p_B_oc_z*p_B_oc_z);
    const int cs8 = !floor_on;
    const double cs22 = (1.0/2.0)*view_s;
    const double cs25 = 1 - alpha;
    const double cs28 = -cs0;
    const double cs30 = (1.0/2.0)*shin;
    const double cs31 = ambient_r*ka;
    const double cs35 = ambient_g*ka;
    const double cs37 = ambient_b*ka;
    const vd L0_b_vb = VB(L0_b);
    const vd L0_g_vb = VB(L0_g);
    const vd L0_r_vb = VB(L0_r);
    const vd L0_x_vb = VB(L0_x);
    const vd L0_y_vb = VB(L0_y);
    const vd L0_z_vb = VB(L0_z);
    const vd L1_b_vb = VB(L1_b);
    const vd L1_g_vb = VB(L1_g);
    const vd L1_r_vb = VB(L1_r);
    const vd L1_x_vb = VB(L1_x);
    const vd L1_y_vb = VB(L1_y);
    const vd L1_z_vb = VB(L1_z);
    const vd R2_vb = VB(R2);
    const vd R_vb = VB(R);
    const vd cs1_vb = VB(cs1);
    const vd cs22_vb = VB(cs22);
    const vd cs25_vb = VB(cs25);
    const vd cs28_vb = VB(cs28);
    const vd cs31_vb = VB(cs31);
    const vd cs35_vb = VB(cs35);
    const vd cs37_vb = VB(cs37);
    const vd cs7_vb = VB(cs7);
    const vd cx_vb = VB(cx);
    const vd e_vb = VB(e);
    const vd kd_vb = VB(kd);
    const vd krA_vb = VB(krA);
    const vd krB_vb = VB(krB);
    const vd krf_vb = VB(krf);
    const vd ks_vb = VB(ks);
    const vd matA_b_vb = VB(matA_b);
    const vd matA_g_vb = VB(matA_g);
    const vd matA_r_vb = VB(matA_r);
    const vd matB_b_vb = VB(matB_b);
    const vd matB_g_vb = VB(matB_g);
    const vd matB_r_vb = VB(matB_r);
    const vd p_A_c_vb = VB(p_A_c);
    const vd p_B_c_vb = VB(p_B_c);
    const vd p_B_oc_x_vb = VB(p_B_oc_x);
    const vd view_s_vb = VB(view_s);
    const int64_t wc = c1 - c0;
    const int64_t tiles_per_row = next ? (wc + tile_cols - 1) / tile_cols : 1;
    const int64_t tiles = next ? tiles_per_row * ((r1 - r0 + tile_rows - 1) / tile_rows) : 1;
    for (int64_t t = next ? __atomic_fetch_add(next, 1, __ATOMIC_RELAXED) : 0; t < tiles;
         t = next ? __atomic_fetch_add(next, 1, __ATOMIC_RELAXED) : tiles) {
        /* a tile of the window: all of it when no counter is shared */
        const int64_t ra = next ? r0 + (t / tiles_per_row) * tile_rows : r0;
        const int64_t rb = next && ra + tile_rows < r1 ? ra + tile_rows : r1;
        const int64_t ca = next ? c0 + (t % tiles_per_row) * tile_cols : c0;
        const int64_t cb = next && ca + tile_cols < c1 ? ca + tile_cols : c1;
        for (int64_t row = ra; row < rb; ++row) {
            /* per row */
            const double j = (double)row;
            const double y = cy - view_s*((-1.0/2.0)*H + j + 1.0/2.0);
            for (int64_t col = ca; col < cb; col += SYMC_W) {
                const int lanes = cb - col < SYMC_W ? (int)(cb - col) : SYMC_W;
                const int64_t idx = (row - r0) * wc + (col - c0);  /* place in the outputs */
                (void)lanes;
                const vd i = vramp(col);
                const vd x = cx_vb + view_s_vb*((-1.0/2.0)*W + i + 1.0/2.0);
                const vd cs4 = cs1_vb + (x*x) + (y*y);
                const vd p_inv_Dn = (1.0/vsqrt(cs4));
                const vd p_v_x = -p_inv_Dn*x;
                const vd p_v_y = -p_inv_Dn*y;
                const vd p_v_z = e_vb*p_inv_Dn;
                const vd p_A_a = cs4;
                const vd p_A_disc = -p_A_a*p_A_c_vb + (p_A_b*p_A_b);
                const vm p_A_meets = vge(p_A_disc, VB(0));
                vd p_A_near = VB(0.0);
                if (vany(p_A_meets)) {
                    const vd p_A_sqrt = vsqrt(vmaxn(VB(0), p_A_disc));
                    p_A_near = (-p_A_b - p_A_sqrt)/p_A_a;
                }
                const vm p_A_ok = (p_A_meets & vgt(p_A_near, VB(0)));
                const vd p_B_b = -e*p_B_oc_z + p_B_oc_x_vb*x + p_B_oc_y*y;
                const vd p_B_disc = -p_A_a*p_B_c_vb + (p_B_b*p_B_b);
                const vm p_B_meets = vge(p_B_disc, VB(0));
                vd p_B_near = VB(0.0);
                if (vany(p_B_meets)) {
                    const vd p_B_sqrt = vsqrt(vmaxn(VB(0), p_B_disc));
                    p_B_near = (-p_B_b - p_B_sqrt)/p_A_a;
                }
                const vm p_B_ok = (vbool(b_on) & p_B_meets & vgt(p_B_near, VB(0)));
                const vm cs9 = (~p_B_ok);
                const vm p_selA = (p_A_ok & (vbool(cs8) | vle(p_A_near, VB(1))) & (cs9 | vle(p_A_near, p_B_near)));
                const vm cs10 = (~p_A_ok);
                const vm p_selB = (p_B_ok & (cs10 | vlt(p_B_near, p_A_near)) & (vbool(cs8) | vle(p_B_near, VB(1))));
                const vm p_selF = (vbool(floor_on) & (cs10 | vlt(VB(1), p_A_near)) & (cs9 | vlt(VB(1), p_B_near)));
                const vd p_t = vsel(p_selA, p_A_near, vsel(p_selB, p_B_near, vkeep(p_selF, VB(1))));
                const vm p_hit = (p_selA | p_selB | p_selF);
                vd p_P_x = VB(0.0);
                vd p_P_y = VB(0.0);
                vd p_P_z = VB(0.0);
                if (vany(p_hit)) {
                    p_P_x = p_t*x;
                    p_P_y = p_t*y;
                    p_P_z = -cs6 - e_vb*p_t;
                }
                const vd cs11 = -p_P_x;
                const vd cs12 = -Cb_x - cs11;
                vd p_N_x = VB(0.0);
                if (vany(p_hit)) {
                    p_N_x = vsel(p_selA, p_P_x/R_vb, vkeep(p_selB, cs12/R2_vb));
                }
                const vd cs13 = -p_P_y;
                const vd cs14 = -Cb_y - cs13;
                vd p_N_y = VB(0.0);
                if (vany(p_hit)) {
                    p_N_y = vsel(p_selA, p_P_y/R_vb, vkeep(p_selB, cs14/R2_vb));
                }
                const vd cs15 = -p_P_z;
                const vd cs16 = -Cb_z - cs15;
                vd p_N_z = VB(0.0);
                vm p_pos = vbool(0);
                if (vany(p_hit)) {
                    p_N_z = vsel(p_selA, p_P_z/R_vb, vsel(p_selB, cs16/R2_vb, vkeep(p_selF, VB(1))));
                    const vd p_chk = (vany(p_selF) ? vkeep(p_selF, vsinsign(3.141592653589793*p_P_x)*vsinsign(3.141592653589793*p_P_y)) : VB(0));
                    p_pos = vge(p_chk, VB(0));
                }
                const vd cs17 = p_N_x*x;
                const vd cs18 = p_N_y*y;
                const vd cs19 = e_vb*p_N_z;
                vd cs20 = VB(0.0);
                vd p_dPx_x = VB(0.0);
                vd p_dPx_y = VB(0.0);
                vd p_dPx_z = VB(0.0);
                vd p_dNx_x = VB(0.0);
                vd p_dNx_y = VB(0.0);
                vd p_dNx_z = VB(0.0);
                vd p_dPy_x = VB(0.0);
                vd p_dPy_y = VB(0.0);
                vd p_dPy_z = VB(0.0);
                vd p_dNy_x = VB(0.0);
                vd p_dNy_y = VB(0.0);
                vd p_dNy_z = VB(0.0);
                vd p_rx = VB(0.0);
                vd p_ry = VB(0.0);
                if (vany(p_hit)) {
                    cs20 = cs17 + cs18 - cs19;
                    const vd p_dNV = cs20;
                    const vd cs21 = p_t/p_dNV;
                    const vd p_dtx = -cs21*p_N_x;
                    p_dPx_x = p_dtx*x + p_t;
                    p_dPx_y = p_dtx*y;
                    p_dPx_z = -e_vb*p_dtx;
                    p_dNx_x = vsel(p_selA, p_dPx_x/R_vb, vkeep(p_selB, p_dPx_x/R2_vb));
                    p_dNx_y = vsel(p_selA, p_dPx_y/R_vb, vkeep(p_selB, p_dPx_y/R2_vb));
                    p_dNx_z = vsel(p_selA, p_dPx_z/R_vb, vkeep(p_selB, p_dPx_z/R2_vb));
                    const vd p_dty = -cs21*p_N_y;
                    p_dPy_x = p_dty*x;
                    p_dPy_y = p_dty*y + p_t;
                    p_dPy_z = -e_vb*p_dty;
                    p_dNy_x = vsel(p_selA, p_dPy_x/R_vb, vkeep(p_selB, p_dPy_x/R2_vb));
                    p_dNy_y = vsel(p_selA, p_dPy_y/R_vb, vkeep(p_selB, p_dPy_y/R2_vb));
                    p_dNy_z = vsel(p_selA, p_dPy_z/R_vb, vkeep(p_selB, p_dPy_z/R2_vb));
                    p_rx = cs22_vb*(vabs(p_dPx_x) + vabs(p_dPy_x));
                    p_ry = cs22_vb*(vabs(p_dPx_y) + vabs(p_dPy_y));
                }
                vd p_box_base = VB(0.0);
                if (vany(p_selF)) {
                    const vd p_box_x_lo = p_P_x - p_rx;
                    const vd p_box_x_hi = p_P_x + p_rx;
                    const vd p_box_x_fl = vfloor(p_box_x_lo);
                    const vd p_box_x_n = 1 + p_box_x_fl;
                    const vm p_box_x_in0 = vle(p_box_x_hi, p_box_x_n);
                    const vm p_box_x_in1 = vle(p_box_x_hi, 1 + p_box_x_n);
                    const vd p_box_x_mhi = p_box_x_hi - 2*vfloor((1.0/2.0)*p_box_x_hi);
                    const vd p_box_x_mlo = p_box_x_lo - 2*vfloor((1.0/2.0)*p_box_x_lo);
                    const vd p_box_x_S = vsel(p_box_x_in0, (-2)*p_box_x_fl + 4*vfloor((1.0/2.0)*p_box_x_fl) + 1, vsel(p_box_x_in1, (p_P_x - p_box_x_n)*((-2)*p_box_x_n + 4*vfloor((1.0/2.0)*p_box_x_n) + 1)/p_rx, (1.0/2.0)*(-p_box_x_mhi + p_box_x_mlo + 2*vminn(VB(1), p_box_x_mhi) - 2*vminn(VB(1), p_box_x_mlo))/p_rx));
                    const vd p_box_Sx = vkeep(vlt(p_rx, VB(1000000000000000.0)), p_box_x_S);
                    const vd p_box_y_lo = p_P_y - p_ry;
                    const vd p_box_y_hi = p_P_y + p_ry;
                    const vd p_box_y_fl = vfloor(p_box_y_lo);
                    const vd p_box_y_n = 1 + p_box_y_fl;
                    const vm p_box_y_in0 = vle(p_box_y_hi, p_box_y_n);
                    const vm p_box_y_in1 = vle(p_box_y_hi, 1 + p_box_y_n);
                    const vd p_box_y_mhi = p_box_y_hi - 2*vfloor((1.0/2.0)*p_box_y_hi);
                    const vd p_box_y_mlo = p_box_y_lo - 2*vfloor((1.0/2.0)*p_box_y_lo);
                    const vd p_box_y_S = vsel(p_box_y_in0, (-2)*p_box_y_fl + 4*vfloor((1.0/2.0)*p_box_y_fl) + 1, vsel(p_box_y_in1, (p_P_y - p_box_y_n)*((-2)*p_box_y_n + 4*vfloor((1.0/2.0)*p_box_y_n) + 1)/p_ry, (1.0/2.0)*(-p_box_y_mhi + p_box_y_mlo + 2*vminn(VB(1), p_box_y_mhi) - 2*vminn(VB(1), p_box_y_mlo))/p_ry));
                    const vd p_box_Sy = vkeep(vlt(p_ry, VB(1000000000000000.0)), p_box_y_S);
                    const vm p_box_flat = (veq(p_rx, VB(0)) | veq(p_ry, VB(0)));
                    p_box_base = vsel(p_box_flat, vsel(p_pos, VB(17.0/20.0), VB(3.0/20.0)), (7*(p_box_Sx*p_box_Sy))/20.0 + 1.0/2.0);
                }
                vd p_rho_r = VB(0.0);
                vd p_rho_g = VB(0.0);
                vd p_rho_b = VB(0.0);
                vm p_testA = vbool(0);
                vm p_testB = vbool(0);
                vd p_L0_w_x = VB(0.0);
                vd p_L0_w_y = VB(0.0);
                vd p_L0_w_z = VB(0.0);
                vd cs27 = VB(0.0);
                vd p_L0_a2 = VB(0.0);
                vd p_L0_A_b2 = VB(0.0);
                if (vany(p_hit)) {
                    const vd cs26 = cs25_vb*p_box_base;
                    p_rho_r = vsel(p_selA, matA_r_vb, vsel(p_selB, matB_r_vb, vkeep(p_selF, cs26)));
                    p_rho_g = vsel(p_selA, matA_g_vb, vsel(p_selB, matB_g_vb, vkeep(p_selF, cs26)));
                    p_rho_b = vsel(p_selA, matA_b_vb, vsel(p_selB, matB_b_vb, vkeep(p_selF, p_box_base)));
                    p_testA = (p_selB | p_selF);
                    p_testB = (vbool(b_on) & (p_selA | p_selF));
                    p_L0_w_x = L0_x_vb + cs11;
                    p_L0_w_y = L0_y_vb + cs13;
                    p_L0_w_z = L0_z_vb + cs15;
                    cs27 = (p_L0_w_x*p_L0_w_x) + (p_L0_w_y*p_L0_w_y) + (p_L0_w_z*p_L0_w_z);
                    p_L0_a2 = cs27;
                    p_L0_A_b2 = p_L0_w_x*p_P_x + p_L0_w_y*p_P_y + p_L0_w_z*p_P_z;
                }
                const vd p_L0_A_c2 = cs28_vb + (p_P_x*p_P_x) + (p_P_y*p_P_y) + (p_P_z*p_P_z);
                vm p_L0_A_blocked = vbool(0);
                if (vany(p_hit)) {
                    const vd p_L0_A_disc = (p_L0_A_b2*p_L0_A_b2) - p_L0_A_c2*p_L0_a2;
                    p_L0_A_blocked = (vge(p_L0_A_disc, VB(0)) & vlt(p_L0_A_b2, VB(0)) & vgt(p_L0_A_b2 + p_L0_a2, VB(0)));
                }
                const vd p_L0_B_q_x = cs12;
                const vd p_L0_B_q_y = cs14;
                const vd p_L0_B_q_z = cs16;
                vd p_L0_B_b2 = VB(0.0);
                if (vany(p_hit)) {
                    p_L0_B_b2 = p_L0_B_q_x*p_L0_w_x + p_L0_B_q_y*p_L0_w_y + p_L0_B_q_z*p_L0_w_z;
                }
                const vd p_L0_B_c2 = cs7_vb + (p_L0_B_q_x*p_L0_B_q_x) + (p_L0_B_q_y*p_L0_B_q_y) + (p_L0_B_q_z*p_L0_B_q_z);
                vm p_L0_lit = vbool(0);
                vm p_L1_lit = vbool(0);
                vd p_rgb_r = VB(0.0);
                vd p_rgb_g = VB(0.0);
                vd p_rgb_b = VB(0.0);
                vd p_kr = VB(0.0);
                if (vany(p_hit)) {
                    const vd p_L0_B_disc = (p_L0_B_b2*p_L0_B_b2) - p_L0_B_c2*p_L0_a2;
                    const vm p_L0_B_blocked = (vge(p_L0_B_disc, VB(0)) & vlt(p_L0_B_b2, VB(0)) & vgt(p_L0_B_b2 + p_L0_a2, VB(0)));
                    p_L0_lit = (vbool(L0_on) & (~(p_L0_A_blocked & p_testA)) & (~(p_L0_B_blocked & p_testB)));
                    const vd p_L1_w_x = L1_x_vb + cs11;
                    const vd p_L1_w_y = L1_y_vb + cs13;
                    const vd p_L1_w_z = L1_z_vb + cs15;
                    const vd cs29 = (p_L1_w_x*p_L1_w_x) + (p_L1_w_y*p_L1_w_y) + (p_L1_w_z*p_L1_w_z);
                    const vd p_L1_a2 = cs29;
                    const vd p_L1_A_b2 = p_L1_w_x*p_P_x + p_L1_w_y*p_P_y + p_L1_w_z*p_P_z;
                    const vd p_L1_A_disc = -p_L0_A_c2*p_L1_a2 + (p_L1_A_b2*p_L1_A_b2);
                    const vm p_L1_A_blocked = (vge(p_L1_A_disc, VB(0)) & vlt(p_L1_A_b2, VB(0)) & vgt(p_L1_A_b2 + p_L1_a2, VB(0)));
                    const vd p_L1_B_b2 = p_L0_B_q_x*p_L1_w_x + p_L0_B_q_y*p_L1_w_y + p_L0_B_q_z*p_L1_w_z;
                    const vd p_L1_B_disc = -p_L0_B_c2*p_L1_a2 + (p_L1_B_b2*p_L1_B_b2);
                    const vm p_L1_B_blocked = (vge(p_L1_B_disc, VB(0)) & vlt(p_L1_B_b2, VB(0)) & vgt(p_L1_B_b2 + p_L1_a2, VB(0)));
                    p_L1_lit = (vbool(L1_on) & (~(p_L1_A_blocked & p_testA)) & (~(p_L1_B_blocked & p_testB)));
                    const vd p_L0_inv_wn = (1.0/vsqrt(cs27));
                    const vd p_L0_what_x = p_L0_inv_wn*p_L0_w_x;
                    const vd p_L0_what_y = p_L0_inv_wn*p_L0_w_y;
                    const vd p_L0_what_z = p_L0_inv_wn*p_L0_w_z;
                    const vd p_L0_mu = p_L0_what_x*p_N_x + p_L0_what_y*p_N_y + p_L0_what_z*p_N_z;
                    const vd p_L0_h_x = p_L0_what_x + p_v_x;
                    const vd p_L0_h_y = p_L0_what_y + p_v_y;
                    const vd p_L0_h_z = p_L0_what_z + p_v_z;
                    const vd p_L0_hN = p_L0_h_x*p_N_x + p_L0_h_y*p_N_y + p_L0_h_z*p_N_z;
                    const vd p_L0_cos2 = (p_L0_hN*p_L0_hN)/((p_L0_h_x*p_L0_h_x) + (p_L0_h_y*p_L0_h_y) + (p_L0_h_z*p_L0_h_z));
                    const vd p_L0_spec = (vany((p_L0_lit & vgt(p_L0_hN, VB(0)))) ? vkeep((p_L0_lit & vgt(p_L0_hN, VB(0))), vpow(p_L0_cos2, cs30)) : VB(0));
                    const vd p_L0_diff = vmaxn(VB(0), p_L0_mu);
                    const vd p_L1_inv_wn = (1.0/vsqrt(cs29));
                    const vd p_L1_what_x = p_L1_inv_wn*p_L1_w_x;
                    const vd p_L1_what_y = p_L1_inv_wn*p_L1_w_y;
                    const vd p_L1_what_z = p_L1_inv_wn*p_L1_w_z;
                    const vd p_L1_mu = p_L1_what_x*p_N_x + p_L1_what_y*p_N_y + p_L1_what_z*p_N_z;
                    const vd p_L1_h_x = p_L1_what_x + p_v_x;
                    const vd p_L1_h_y = p_L1_what_y + p_v_y;
                    const vd p_L1_h_z = p_L1_what_z + p_v_z;
                    const vd p_L1_hN = p_L1_h_x*p_N_x + p_L1_h_y*p_N_y + p_L1_h_z*p_N_z;
                    const vd p_L1_cos2 = (p_L1_hN*p_L1_hN)/((p_L1_h_x*p_L1_h_x) + (p_L1_h_y*p_L1_h_y) + (p_L1_h_z*p_L1_h_z));
                    const vd p_L1_spec = (vany((p_L1_lit & vgt(p_L1_hN, VB(0)))) ? vkeep((p_L1_lit & vgt(p_L1_hN, VB(0))), vpow(p_L1_cos2, cs30)) : VB(0));
                    const vd p_L1_diff = vmaxn(VB(0), p_L1_mu);
                    const vd cs32 = ks_vb*p_L0_spec;
                    const vd cs33 = kd_vb*p_rho_r;
                    const vd cs34 = ks_vb*p_L1_spec;
                    p_rgb_r = cs31_vb + vkeep(p_L0_lit, L0_r_vb*(cs32 + cs33*p_L0_diff)) + vkeep(p_L1_lit, L1_r_vb*(cs33*p_L1_diff + cs34));
                    const vd cs36 = kd_vb*p_rho_g;
                    p_rgb_g = cs35_vb + vkeep(p_L0_lit, L0_g_vb*(cs32 + cs36*p_L0_diff)) + vkeep(p_L1_lit, L1_g_vb*(cs34 + cs36*p_L1_diff));
                    const vd cs38 = kd_vb*p_rho_b;
                    p_rgb_b = cs37_vb + vkeep(p_L0_lit, L0_b_vb*(cs32 + cs38*p_L0_diff)) + vkeep(p_L1_lit, L1_b_vb*(cs34 + cs38*p_L1_diff));
                    p_kr = vsel(p_selA, krA_vb, vsel(p_selB, krB_vb, vkeep(p_selF, krf_vb)));
                }
                const vd cs39 = 2*cs17 + 2*cs18 + (-2)*cs19;
                const vd r1_V_x = -cs39*p_N_x + x;
                const vd r1_V_y = -cs39*p_N_y + y;
                const vd r1_V_z = -cs39*p_N_z - e;
                const vd cs40 = (r1_V_x*r1_V_x) + (r1_V_y*r1_V_y) + (r1_V_z*r1_V_z);
                const vd r1_A_a = cs40;
                const vd r1_A_b = p_P_x*r1_V_x + p_P_y*r1_V_y + p_P_z*r1_V_z;
                const vd r1_A_disc = -p_L0_A_c2*r1_A_a + (r1_A_b*r1_A_b);
                const vm r1_A_meets = vge(r1_A_disc, VB(0));
                const vm r1_A_live = (p_hit & r1_A_meets);
                vd r1_A_near = VB(0.0);
                vd r1_A_far = VB(0.0);
                if (vany(r1_A_live)) {
                    const vd r1_A_sqrt = vsqrt(vmaxn(VB(0), r1_A_disc));
                    r1_A_near = (-r1_A_b - r1_A_sqrt)/r1_A_a;
                    r1_A_far = (-r1_A_b + r1_A_sqrt)/r1_A_a;
                }
                const vm cs42 = vgt(r1_A_near, VB(0));
                const vd r1_A_t = vsel(cs42, r1_A_near, r1_A_far);
                const vm r1_A_ok = (p_hit & r1_A_meets & (cs42 | vgt(r1_A_far, VB(0))));
                const vd r1_B_b = p_L0_B_q_x*r1_V_x + p_L0_B_q_y*r1_V_y + p_L0_B_q_z*r1_V_z;
                const vd r1_B_disc = -p_L0_B_c2*r1_A_a + (r1_B_b*r1_B_b);
                const vm r1_B_meets = vge(r1_B_disc, VB(0));
                const vm r1_B_live = (p_hit & r1_B_meets);
                vd r1_B_near = VB(0.0);
                vd r1_B_far = VB(0.0);
                if (vany(r1_B_live)) {
                    const vd r1_B_sqrt = vsqrt(vmaxn(VB(0), r1_B_disc));
                    r1_B_near = (-r1_B_b - r1_B_sqrt)/r1_A_a;
                    r1_B_far = (-r1_B_b + r1_B_sqrt)/r1_A_a;
                }
                const vm cs43 = vgt(r1_B_near, VB(0));
                const vd r1_B_t = vsel(cs43, r1_B_near, r1_B_far);
                const vm r1_B_ok = (vbool(b_on) & p_hit & r1_B_meets & (cs43 | vgt(r1_B_far, VB(0))));
                const vm r1_F_down = (vbool(floor_on) & p_hit & vlt(r1_V_z, VB(0)));
                vd r1_F_t = VB(0.0);
                if (vany(r1_F_down)) {
                    r1_F_t = -p_P_z/r1_V_z;
                }
                const vm r1_F_ok = (r1_F_down & vgt(r1_F_t, VB(0)));
                const vm cs44 = (~r1_B_ok);
                const vm cs45 = (~r1_F_ok);
                const vm r1_selA = (r1_A_ok & (cs44 | vle(r1_A_t, r1_B_t)) & (cs45 | vle(r1_A_t, r1_F_t)));
                const vm cs46 = (~r1_A_ok);
                const vm r1_selB = (r1_B_ok & (cs45 | vle(r1_B_t, r1_F_t)) & (cs46 | vlt(r1_B_t, r1_A_t)));
                const vm r1_selF = (r1_F_ok & (cs44 | vlt(r1_F_t, r1_B_t)) & (cs46 | vlt(r1_F_t, r1_A_t)));
                const vd r1_t = vsel(r1_selA, r1_A_t, vsel(r1_selB, r1_B_t, vkeep(r1_selF, r1_F_t)));
                vd r1_dVx_x = VB(0.0);
                vd r1_dVx_y = VB(0.0);
                vd r1_dVx_z = VB(0.0);
                vd r1_dVy_x = VB(0.0);
                vd r1_dVy_y = VB(0.0);
                vd r1_dVy_z = VB(0.0);
                if (vany(p_hit)) {
                    const vd cs47 = 2*cs20;
                    const vd cs48 = (-2)*e_vb*p_dNx_z + 2*p_N_x + 2*p_dNx_x*x + 2*p_dNx_y*y;
                    r1_dVx_x = -cs47*p_dNx_x - cs48*p_N_x + 1;
                    r1_dVx_y = -cs47*p_dNx_y - cs48*p_N_y;
                    r1_dVx_z = -cs47*p_dNx_z - cs48*p_N_z;
                    const vd cs49 = (-2)*e_vb*p_dNy_z + 2*p_N_y + 2*p_dNy_x*x + 2*p_dNy_y*y;
                    r1_dVy_x = -cs47*p_dNy_x - cs49*p_N_x;
                    r1_dVy_y = -cs47*p_dNy_y - cs49*p_N_y + 1;
                    r1_dVy_z = -cs47*p_dNy_z - cs49*p_N_z;
                }
                const vm r1_hit = (r1_selA | r1_selB | r1_selF);
                vd r1_P_x = VB(0.0);
                vd r1_P_y = VB(0.0);
                vd r1_P_z = VB(0.0);
                vd cs50 = VB(0.0);
                vd cs51 = VB(0.0);
                vd r1_N_x = VB(0.0);
                vd cs52 = VB(0.0);
                vd cs53 = VB(0.0);
                vd r1_N_y = VB(0.0);
                vd cs54 = VB(0.0);
                vd cs55 = VB(0.0);
                vd r1_N_z = VB(0.0);
                vd r1_v_x = VB(0.0);
                vd r1_v_y = VB(0.0);
                vd r1_v_z = VB(0.0);
                vm r1_pos = vbool(0);
                vd r1_dPx_x = VB(0.0);
                vd r1_dPx_y = VB(0.0);
                vd r1_dPy_x = VB(0.0);
                vd r1_dPy_y = VB(0.0);
                vd r1_rx = VB(0.0);
                vd r1_ry = VB(0.0);
                if (vany(r1_hit)) {
                    r1_P_x = p_P_x + r1_V_x*r1_t;
                    r1_P_y = p_P_y + r1_V_y*r1_t;
                    r1_P_z = p_P_z + r1_V_z*r1_t;
                    cs50 = -r1_P_x;
                    cs51 = -Cb_x - cs50;
                    r1_N_x = vsel(r1_selA, r1_P_x/R_vb, vkeep(r1_selB, cs51/R2_vb));
                    cs52 = -r1_P_y;
                    cs53 = -Cb_y - cs52;
                    r1_N_y = vsel(r1_selA, r1_P_y/R_vb, vkeep(r1_selB, cs53/R2_vb));
                    cs54 = -r1_P_z;
                    cs55 = -Cb_z - cs54;
                    r1_N_z = vsel(r1_selA, r1_P_z/R_vb, vsel(r1_selB, cs55/R2_vb, vkeep(r1_selF, VB(1))));
                    const vd r1_inv_Vn = (1.0/vsqrt(cs40));
                    r1_v_x = -r1_V_x*r1_inv_Vn;
                    r1_v_y = -r1_V_y*r1_inv_Vn;
                    r1_v_z = -r1_V_z*r1_inv_Vn;
                    const vd r1_chk = (vany(r1_selF) ? vkeep(r1_selF, vsinsign(3.141592653589793*r1_P_x)*vsinsign(3.141592653589793*r1_P_y)) : VB(0));
                    r1_pos = vge(r1_chk, VB(0));
                    const vd r1_dNV = r1_N_x*r1_V_x + r1_N_y*r1_V_y + r1_N_z*r1_V_z;
                    const vd r1_dqx_x = p_dPx_x + r1_dVx_x*r1_t;
                    const vd r1_dqx_y = p_dPx_y + r1_dVx_y*r1_t;
                    const vd r1_dqx_z = p_dPx_z + r1_dVx_z*r1_t;
                    const vd r1_dtx = (-r1_N_x*r1_dqx_x - r1_N_y*r1_dqx_y - r1_N_z*r1_dqx_z)/r1_dNV;
                    r1_dPx_x = r1_V_x*r1_dtx + r1_dqx_x;
                    r1_dPx_y = r1_V_y*r1_dtx + r1_dqx_y;
                    const vd r1_dqy_x = p_dPy_x + r1_dVy_x*r1_t;
                    const vd r1_dqy_y = p_dPy_y + r1_dVy_y*r1_t;
                    const vd r1_dqy_z = p_dPy_z + r1_dVy_z*r1_t;
                    const vd r1_dty = (-r1_N_x*r1_dqy_x - r1_N_y*r1_dqy_y - r1_N_z*r1_dqy_z)/r1_dNV;
                    r1_dPy_x = r1_V_x*r1_dty + r1_dqy_x;
                    r1_dPy_y = r1_V_y*r1_dty + r1_dqy_y;
                    r1_rx = cs22_vb*(vabs(r1_dPx_x) + vabs(r1_dPy_x));
                    r1_ry = cs22_vb*(vabs(r1_dPx_y) + vabs(r1_dPy_y));
                }
                vm cs60 = vbool(0);
                vd r1_box_Sx = VB(0.0);
                vm cs64 = vbool(0);
                vd r1_box_Sy = VB(0.0);
                vm r1_box_flat = vbool(0);
                vd r1_box_p_cu = VB(0.0);
                vd r1_box_p_cv = VB(0.0);
                vd r1_box_p_au = VB(0.0);
                vd r1_box_p_av = VB(0.0);
                vd r1_box_p_bu = VB(0.0);
                vd r1_box_p_bv = VB(0.0);
                vd r1_box_p_top = VB(0.0);
                vm r1_box_p_straight = vbool(0);
                vd r1_box_p_cntv = VB(0.0);
                if (vany(r1_selF)) {
                    const vd cs57 = r1_P_x - r1_rx;
                    const vd r1_box_x_lo = cs57;
                    const vd cs58 = r1_P_x + r1_rx;
                    const vd r1_box_x_hi = cs58;
                    const vd r1_box_x_fl = vfloor(r1_box_x_lo);
                    const vd r1_box_x_n = 1 + r1_box_x_fl;
                    const vm r1_box_x_in0 = vle(r1_box_x_hi, r1_box_x_n);
                    const vm r1_box_x_in1 = vle(r1_box_x_hi, 1 + r1_box_x_n);
                    const vd r1_box_x_mhi = r1_box_x_hi - 2*vfloor((1.0/2.0)*r1_box_x_hi);
                    const vd r1_box_x_mlo = r1_box_x_lo - 2*vfloor((1.0/2.0)*r1_box_x_lo);
                    const vd r1_box_x_S = vsel(r1_box_x_in0, (-2)*r1_box_x_fl + 4*vfloor((1.0/2.0)*r1_box_x_fl) + 1, vsel(r1_box_x_in1, (r1_P_x - r1_box_x_n)*((-2)*r1_box_x_n + 4*vfloor((1.0/2.0)*r1_box_x_n) + 1)/r1_rx, (1.0/2.0)*(-r1_box_x_mhi + r1_box_x_mlo + 2*vminn(VB(1), r1_box_x_mhi) - 2*vminn(VB(1), r1_box_x_mlo))/r1_rx));
                    cs60 = vlt(r1_rx, VB(1000000000000000.0));
                    r1_box_Sx = vkeep(cs60, r1_box_x_S);
                    const vd cs61 = r1_P_y - r1_ry;
                    const vd r1_box_y_lo = cs61;
                    const vd cs62 = r1_P_y + r1_ry;
                    const vd r1_box_y_hi = cs62;
                    const vd r1_box_y_fl = vfloor(r1_box_y_lo);
                    const vd r1_box_y_n = 1 + r1_box_y_fl;
                    const vm r1_box_y_in0 = vle(r1_box_y_hi, r1_box_y_n);
                    const vm r1_box_y_in1 = vle(r1_box_y_hi, 1 + r1_box_y_n);
                    const vd r1_box_y_mhi = r1_box_y_hi - 2*vfloor((1.0/2.0)*r1_box_y_hi);
                    const vd r1_box_y_mlo = r1_box_y_lo - 2*vfloor((1.0/2.0)*r1_box_y_lo);
                    const vd r1_box_y_S = vsel(r1_box_y_in0, (-2)*r1_box_y_fl + 4*vfloor((1.0/2.0)*r1_box_y_fl) + 1, vsel(r1_box_y_in1, (r1_P_y - r1_box_y_n)*((-2)*r1_box_y_n + 4*vfloor((1.0/2.0)*r1_box_y_n) + 1)/r1_ry, (1.0/2.0)*(-r1_box_y_mhi + r1_box_y_mlo + 2*vminn(VB(1), r1_box_y_mhi) - 2*vminn(VB(1), r1_box_y_mlo))/r1_ry));
                    cs64 = vlt(r1_ry, VB(1000000000000000.0));
                    r1_box_Sy = vkeep(cs64, r1_box_y_S);
                    r1_box_flat = (veq(r1_rx, VB(0)) | veq(r1_ry, VB(0)));
                    const vd r1_box_p_cntx = -vfloor(cs57) + vfloor(cs58);
                    const vd r1_box_p_cnty = -vfloor(cs61) + vfloor(cs62);
                    const vm r1_box_p_swap = vgt(r1_box_p_cnty, r1_box_p_cntx);
                    r1_box_p_cu = vsel(r1_box_p_swap, r1_P_y, r1_P_x);
                    r1_box_p_cv = vsel(r1_box_p_swap, r1_P_x, r1_P_y);
                    const vd cs65 = r1_dPx_y*view_s_vb;
                    const vd cs66 = r1_dPx_x*view_s_vb;
                    r1_box_p_au = vsel(r1_box_p_swap, cs65, cs66);
                    r1_box_p_av = vsel(r1_box_p_swap, cs66, cs65);
                    const vd cs67 = r1_dPy_y*view_s_vb;
                    const vd cs68 = r1_dPy_x*view_s_vb;
                    r1_box_p_bu = vsel(r1_box_p_swap, cs67, cs68);
                    r1_box_p_bv = vsel(r1_box_p_swap, cs68, cs67);
                    r1_box_p_top = vsel(r1_box_p_swap, cs58, cs62);
                    const vd r1_box_p_cntu = vsel(r1_box_p_swap, r1_box_p_cnty, r1_box_p_cntx);
                    r1_box_p_straight = veq(r1_box_p_cntu, VB(0));
                    r1_box_p_cntv = vsel(r1_box_p_swap, r1_box_p_cntx, r1_box_p_cnty);
                }
                const vd cs69 = r1_box_p_au*r1_box_p_bv - r1_box_p_av*r1_box_p_bu;
                vm r1_box_p_exact = vbool(0);
                if (vany(r1_selF)) {
                    r1_box_p_exact = (cs60 & cs64 & vle(r1_box_p_cntv, VB(1)) & vne(cs69, VB(0)));
                }
                vd r1_box_p_mean = VB(0.0);
                if (vany(r1_box_p_exact)) {
                    const vd r1_box_p_m = vfloor(r1_box_p_top);
                    const vd r1_box_p_mu = -r1_box_p_cv + r1_box_p_m;
                    const vd r1_box_p_mc = r1_box_p_cu - 2*vfloor((1.0/2.0)*r1_box_p_cu);
                    const vd cs70 = (1.0/2.0)*r1_box_p_av;
                    const vd cs71 = (1.0/2.0)*r1_box_p_bv;
                    const vd cs72 = cs70 + cs71;
                    const vd cs73 = cs72 + r1_box_p_mu;
                    const vd cs74 = -cs73;
                    const vd cs75 = -cs70 + cs71;
                    const vd cs76 = cs75 + r1_box_p_mu;
                    const vd cs77 = -cs76;
                    const vm r1_box_p_e0x = vlt(cs74*cs77, VB(0));
                    const vd r1_box_p_e0f = vsel(r1_box_p_e0x, cs73/r1_box_p_av, VB(1));
                    const vd cs79 = (1.0/2.0)*r1_box_p_au;
                    const vd cs80 = (1.0/2.0)*r1_box_p_bu;
                    const vd cs81 = cs79 + cs80;
                    const vd r1_box_p_e0u = -cs81 + r1_box_p_au*r1_box_p_e0f;
                    const vd cs82 = cs70 - cs71;
                    const vd r1_box_p_e0v = vsel(r1_box_p_e0x, r1_box_p_mu, cs82);
                    const vd cs83 = r1_box_p_cu + r1_box_p_e0u;
                    const vd cs84 = -cs81 + r1_box_p_cu;
                    const vd r1_box_p_e0p0_lo = vmin(cs83, cs84);
                    const vd r1_box_p_e0p0_hi = vmax(cs83, cs84);
                    const vd r1_box_p_e0p0_n = vfloor(r1_box_p_e0p0_lo) + 1;
                    const vm r1_box_p_e0p0_in0 = vle(r1_box_p_e0p0_hi, r1_box_p_e0p0_n);
                    const vm r1_box_p_e0p0_in1 = vle(r1_box_p_e0p0_hi, 1 + r1_box_p_e0p0_n);
                    const vd cs85 = (1.0/2.0)*r1_box_p_e0p0_hi;
                    const vd cs86 = (1.0/2.0)*r1_box_p_e0p0_lo;
                    const vd r1_box_p_e0p0_mmid = cs85 + cs86 - 2*vfloor((1.0/4.0)*r1_box_p_e0p0_hi + (1.0/4.0)*r1_box_p_e0p0_lo);
                    const vd r1_box_p_e0p0_Uhi = r1_box_p_e0p0_hi - 2*vfloor(cs85);
                    const vd r1_box_p_e0p0_Ulo = r1_box_p_e0p0_lo - 2*vfloor(cs86);
                    const vd cs87 = -r1_box_p_e0p0_n;
                    const vd cs88 = vfloor((1.0/2.0)*r1_box_p_e0p0_n);
                    const vd cs89 = 2*cs88;
                    const vd cs90 = vminn(VB(1), r1_box_p_e0p0_Uhi);
                    const vd cs91 = vminn(VB(1), r1_box_p_e0p0_Ulo);
                    const vd r1_box_p_e0p0_M = vsel(r1_box_p_e0p0_in0, -r1_box_p_e0p0_mmid + 2*vminn(VB(1), r1_box_p_e0p0_mmid), vsel(r1_box_p_e0p0_in1, cs87 + cs89 + 2*vminn(VB(1), -cs89 + r1_box_p_e0p0_n) + (((-cs87 - r1_box_p_e0p0_lo)*(-cs87 - r1_box_p_e0p0_lo)) + ((cs87 + r1_box_p_e0p0_hi)*(cs87 + r1_box_p_e0p0_hi)))*(4*cs88 + (-2)*r1_box_p_e0p0_n + 1)/(2*r1_box_p_e0p0_hi + (-2)*r1_box_p_e0p0_lo), (-cs86 + (cs90*cs90) + (-2)*cs90 - (cs91*cs91) + 2*cs91 - 1.0/2.0*(r1_box_p_e0p0_Uhi*r1_box_p_e0p0_Uhi) + (3.0/2.0)*r1_box_p_e0p0_Uhi + (1.0/2.0)*(r1_box_p_e0p0_Ulo*r1_box_p_e0p0_Ulo) + (-3.0/2.0)*r1_box_p_e0p0_Ulo + (1.0/2.0)*r1_box_p_e0p0_hi)/(r1_box_p_e0p0_hi - r1_box_p_e0p0_lo)));
                    const vd cs92 = vfloor(r1_box_p_cu);
                    const vd cs93 = -cs92 + 2*vfloor((1.0/2.0)*cs92) + 1.0/2.0;
                    const vd cs94 = r1_box_p_mc - 2*vminn(VB(1), r1_box_p_mc);
                    const vd r1_box_p_e0p0 = vsel(r1_box_p_straight, cs93*(-cs81 + r1_box_p_e0u), cs94 + r1_box_p_e0p0_M);
                    const vd cs95 = cs79 - cs80;
                    const vd cs96 = cs95 + r1_box_p_cu;
                    const vd r1_box_p_e0p1_lo = vmin(cs83, cs96);
                    const vd r1_box_p_e0p1_hi = vmax(cs83, cs96);
                    const vd r1_box_p_e0p1_n = vfloor(r1_box_p_e0p1_lo) + 1;
                    const vm r1_box_p_e0p1_in0 = vle(r1_box_p_e0p1_hi, r1_box_p_e0p1_n);
                    const vm r1_box_p_e0p1_in1 = vle(r1_box_p_e0p1_hi, 1 + r1_box_p_e0p1_n);
                    const vd cs97 = (1.0/2.0)*r1_box_p_e0p1_hi;
                    const vd cs98 = (1.0/2.0)*r1_box_p_e0p1_lo;
                    const vd r1_box_p_e0p1_mmid = cs97 + cs98 - 2*vfloor((1.0/4.0)*r1_box_p_e0p1_hi + (1.0/4.0)*r1_box_p_e0p1_lo);
                    const vd r1_box_p_e0p1_Uhi = r1_box_p_e0p1_hi - 2*vfloor(cs97);
                    const vd r1_box_p_e0p1_Ulo = r1_box_p_e0p1_lo - 2*vfloor(cs98);
                    const vd cs99 = -r1_box_p_e0p1_n;
                    const vd cs100 = vfloor((1.0/2.0)*r1_box_p_e0p1_n);
                    const vd cs101 = 2*cs100;
                    const vd cs102 = vminn(VB(1), r1_box_p_e0p1_Uhi);
                    const vd cs103 = vminn(VB(1), r1_box_p_e0p1_Ulo);
                    const vd r1_box_p_e0p1_M = vsel(r1_box_p_e0p1_in0, -r1_box_p_e0p1_mmid + 2*vminn(VB(1), r1_box_p_e0p1_mmid), vsel(r1_box_p_e0p1_in1, cs101 + cs99 + 2*vminn(VB(1), -cs101 + r1_box_p_e0p1_n) + (((-cs99 - r1_box_p_e0p1_lo)*(-cs99 - r1_box_p_e0p1_lo)) + ((cs99 + r1_box_p_e0p1_hi)*(cs99 + r1_box_p_e0p1_hi)))*(4*cs100 + (-2)*r1_box_p_e0p1_n + 1)/(2*r1_box_p_e0p1_hi + (-2)*r1_box_p_e0p1_lo), ((cs102*cs102) + (-2)*cs102 - (cs103*cs103) + 2*cs103 - cs98 - 1.0/2.0*(r1_box_p_e0p1_Uhi*r1_box_p_e0p1_Uhi) + (3.0/2.0)*r1_box_p_e0p1_Uhi + (1.0/2.0)*(r1_box_p_e0p1_Ulo*r1_box_p_e0p1_Ulo) + (-3.0/2.0)*r1_box_p_e0p1_Ulo + (1.0/2.0)*r1_box_p_e0p1_hi)/(r1_box_p_e0p1_hi - r1_box_p_e0p1_lo)));
                    const vd r1_box_p_e0p1 = vsel(r1_box_p_straight, cs93*(cs95 + r1_box_p_e0u), cs94 + r1_box_p_e0p1_M);
                    const vd cs104 = cs72 - r1_box_p_mu;
                    const vm r1_box_p_e1x = vlt(cs104*cs77, VB(0));
                    const vd r1_box_p_e1f = vsel(r1_box_p_e1x, cs76/r1_box_p_bv, VB(1));
                    const vd r1_box_p_e1u = cs95 + r1_box_p_bu*r1_box_p_e1f;
                    const vd r1_box_p_e1v = vsel(r1_box_p_e1x, r1_box_p_mu, cs72);
                    const vd cs106 = r1_box_p_cu + r1_box_p_e1u;
                    const vd r1_box_p_e1p0_lo = vmin(cs106, cs96);
                    const vd r1_box_p_e1p0_hi = vmax(cs106, cs96);
                    const vd r1_box_p_e1p0_n = vfloor(r1_box_p_e1p0_lo) + 1;
                    const vm r1_box_p_e1p0_in0 = vle(r1_box_p_e1p0_hi, r1_box_p_e1p0_n);
                    const vm r1_box_p_e1p0_in1 = vle(r1_box_p_e1p0_hi, 1 + r1_box_p_e1p0_n);
                    const vd cs107 = (1.0/2.0)*r1_box_p_e1p0_hi;
                    const vd cs108 = (1.0/2.0)*r1_box_p_e1p0_lo;
                    const vd r1_box_p_e1p0_mmid = cs107 + cs108 - 2*vfloor((1.0/4.0)*r1_box_p_e1p0_hi + (1.0/4.0)*r1_box_p_e1p0_lo);
                    const vd r1_box_p_e1p0_Uhi = r1_box_p_e1p0_hi - 2*vfloor(cs107);
                    const vd r1_box_p_e1p0_Ulo = r1_box_p_e1p0_lo - 2*vfloor(cs108);
                    const vd cs109 = -r1_box_p_e1p0_n;
                    const vd cs110 = vfloor((1.0/2.0)*r1_box_p_e1p0_n);
                    const vd cs111 = 2*cs110;
                    const vd cs112 = vminn(VB(1), r1_box_p_e1p0_Uhi);
                    const vd cs113 = vminn(VB(1), r1_box_p_e1p0_Ulo);
                    const vd r1_box_p_e1p0_M = vsel(r1_box_p_e1p0_in0, -r1_box_p_e1p0_mmid + 2*vminn(VB(1), r1_box_p_e1p0_mmid), vsel(r1_box_p_e1p0_in1, cs109 + cs111 + 2*vminn(VB(1), -cs111 + r1_box_p_e1p0_n) + (((-cs109 - r1_box_p_e1p0_lo)*(-cs109 - r1_box_p_e1p0_lo)) + ((cs109 + r1_box_p_e1p0_hi)*(cs109 + r1_box_p_e1p0_hi)))*(4*cs110 + (-2)*r1_box_p_e1p0_n + 1)/(2*r1_box_p_e1p0_hi + (-2)*r1_box_p_e1p0_lo), (-cs108 + (cs112*cs112) + (-2)*cs112 - (cs113*cs113) + 2*cs113 - 1.0/2.0*(r1_box_p_e1p0_Uhi*r1_box_p_e1p0_Uhi) + (3.0/2.0)*r1_box_p_e1p0_Uhi + (1.0/2.0)*(r1_box_p_e1p0_Ulo*r1_box_p_e1p0_Ulo) + (-3.0/2.0)*r1_box_p_e1p0_Ulo + (1.0/2.0)*r1_box_p_e1p0_hi)/(r1_box_p_e1p0_hi - r1_box_p_e1p0_lo)));
                    const vd r1_box_p_e1p0 = vsel(r1_box_p_straight, cs93*(cs95 + r1_box_p_e1u), cs94 + r1_box_p_e1p0_M);
                    const vd cs114 = cs81 + r1_box_p_cu;
                    const vd r1_box_p_e1p1_lo = vmin(cs106, cs114);
                    const vd r1_box_p_e1p1_hi = vmax(cs106, cs114);
                    const vd r1_box_p_e1p1_n = vfloor(r1_box_p_e1p1_lo) + 1;
                    const vm r1_box_p_e1p1_in0 = vle(r1_box_p_e1p1_hi, r1_box_p_e1p1_n);
                    const vm r1_box_p_e1p1_in1 = vle(r1_box_p_e1p1_hi, 1 + r1_box_p_e1p1_n);
                    const vd cs115 = (1.0/2.0)*r1_box_p_e1p1_hi;
                    const vd cs116 = (1.0/2.0)*r1_box_p_e1p1_lo;
                    const vd r1_box_p_e1p1_mmid = cs115 + cs116 - 2*vfloor((1.0/4.0)*r1_box_p_e1p1_hi + (1.0/4.0)*r1_box_p_e1p1_lo);
                    const vd r1_box_p_e1p1_Uhi = r1_box_p_e1p1_hi - 2*vfloor(cs115);
                    const vd r1_box_p_e1p1_Ulo = r1_box_p_e1p1_lo - 2*vfloor(cs116);
                    const vd cs117 = -r1_box_p_e1p1_n;
                    const vd cs118 = vfloor((1.0/2.0)*r1_box_p_e1p1_n);
                    const vd cs119 = 2*cs118;
                    const vd cs120 = vminn(VB(1), r1_box_p_e1p1_Uhi);
                    const vd cs121 = vminn(VB(1), r1_box_p_e1p1_Ulo);
                    const vd r1_box_p_e1p1_M = vsel(r1_box_p_e1p1_in0, -r1_box_p_e1p1_mmid + 2*vminn(VB(1), r1_box_p_e1p1_mmid), vsel(r1_box_p_e1p1_in1, cs117 + cs119 + 2*vminn(VB(1), -cs119 + r1_box_p_e1p1_n) + (((-cs117 - r1_box_p_e1p1_lo)*(-cs117 - r1_box_p_e1p1_lo)) + ((cs117 + r1_box_p_e1p1_hi)*(cs117 + r1_box_p_e1p1_hi)))*(4*cs118 + (-2)*r1_box_p_e1p1_n + 1)/(2*r1_box_p_e1p1_hi + (-2)*r1_box_p_e1p1_lo), (-cs116 + (cs120*cs120) + (-2)*cs120 - (cs121*cs121) + 2*cs121 - 1.0/2.0*(r1_box_p_e1p1_Uhi*r1_box_p_e1p1_Uhi) + (3.0/2.0)*r1_box_p_e1p1_Uhi + (1.0/2.0)*(r1_box_p_e1p1_Ulo*r1_box_p_e1p1_Ulo) + (-3.0/2.0)*r1_box_p_e1p1_Ulo + (1.0/2.0)*r1_box_p_e1p1_hi)/(r1_box_p_e1p1_hi - r1_box_p_e1p1_lo)));
                    const vd r1_box_p_e1p1 = vsel(r1_box_p_straight, cs93*(cs81 + r1_box_p_e1u), cs94 + r1_box_p_e1p1_M);
                    const vd cs122 = cs82 + r1_box_p_mu;
                    const vd cs123 = -cs122;
                    const vm r1_box_p_e2x = vlt(cs104*cs123, VB(0));
                    const vd r1_box_p_e2f = vsel(r1_box_p_e2x, cs104/r1_box_p_av, VB(1));
                    const vd r1_box_p_e2u = cs81 - r1_box_p_au*r1_box_p_e2f;
                    const vd r1_box_p_e2v = vsel(r1_box_p_e2x, r1_box_p_mu, -cs82);
                    const vd cs124 = r1_box_p_cu + r1_box_p_e2u;
                    const vd r1_box_p_e2p0_lo = vmin(cs114, cs124);
                    const vd r1_box_p_e2p0_hi = vmax(cs114, cs124);
                    const vd r1_box_p_e2p0_n = vfloor(r1_box_p_e2p0_lo) + 1;
                    const vm r1_box_p_e2p0_in0 = vle(r1_box_p_e2p0_hi, r1_box_p_e2p0_n);
                    const vm r1_box_p_e2p0_in1 = vle(r1_box_p_e2p0_hi, 1 + r1_box_p_e2p0_n);
                    const vd cs125 = (1.0/2.0)*r1_box_p_e2p0_hi;
                    const vd cs126 = (1.0/2.0)*r1_box_p_e2p0_lo;
                    const vd r1_box_p_e2p0_mmid = cs125 + cs126 - 2*vfloor((1.0/4.0)*r1_box_p_e2p0_hi + (1.0/4.0)*r1_box_p_e2p0_lo);
                    const vd r1_box_p_e2p0_Uhi = r1_box_p_e2p0_hi - 2*vfloor(cs125);
                    const vd r1_box_p_e2p0_Ulo = r1_box_p_e2p0_lo - 2*vfloor(cs126);
                    const vd cs127 = -r1_box_p_e2p0_n;
                    const vd cs128 = vfloor((1.0/2.0)*r1_box_p_e2p0_n);
                    const vd cs129 = 2*cs128;
                    const vd cs130 = vminn(VB(1), r1_box_p_e2p0_Uhi);
                    const vd cs131 = vminn(VB(1), r1_box_p_e2p0_Ulo);
                    const vd r1_box_p_e2p0_M = vsel(r1_box_p_e2p0_in0, -r1_box_p_e2p0_mmid + 2*vminn(VB(1), r1_box_p_e2p0_mmid), vsel(r1_box_p_e2p0_in1, cs127 + cs129 + 2*vminn(VB(1), -cs129 + r1_box_p_e2p0_n) + (((-cs127 - r1_box_p_e2p0_lo)*(-cs127 - r1_box_p_e2p0_lo)) + ((cs127 + r1_box_p_e2p0_hi)*(cs127 + r1_box_p_e2p0_hi)))*(4*cs128 + (-2)*r1_box_p_e2p0_n + 1)/(2*r1_box_p_e2p0_hi + (-2)*r1_box_p_e2p0_lo), (-cs126 + (cs130*cs130) + (-2)*cs130 - (cs131*cs131) + 2*cs131 - 1.0/2.0*(r1_box_p_e2p0_Uhi*r1_box_p_e2p0_Uhi) + (3.0/2.0)*r1_box_p_e2p0_Uhi + (1.0/2.0)*(r1_box_p_e2p0_Ulo*r1_box_p_e2p0_Ulo) + (-3.0/2.0)*r1_box_p_e2p0_Ulo + (1.0/2.0)*r1_box_p_e2p0_hi)/(r1_box_p_e2p0_hi - r1_box_p_e2p0_lo)));
                    const vd r1_box_p_e2p0 = vsel(r1_box_p_straight, cs93*(cs81 + r1_box_p_e2u), cs94 + r1_box_p_e2p0_M);
                    const vd cs132 = -cs79 + cs80;
                    const vd cs133 = cs132 + r1_box_p_cu;
                    const vd r1_box_p_e2p1_lo = vmin(cs124, cs133);
                    const vd r1_box_p_e2p1_hi = vmax(cs124, cs133);
                    const vd r1_box_p_e2p1_n = vfloor(r1_box_p_e2p1_lo) + 1;
                    const vm r1_box_p_e2p1_in0 = vle(r1_box_p_e2p1_hi, r1_box_p_e2p1_n);
                    const vm r1_box_p_e2p1_in1 = vle(r1_box_p_e2p1_hi, 1 + r1_box_p_e2p1_n);
                    const vd cs134 = (1.0/2.0)*r1_box_p_e2p1_hi;
                    const vd cs135 = (1.0/2.0)*r1_box_p_e2p1_lo;
                    const vd r1_box_p_e2p1_mmid = cs134 + cs135 - 2*vfloor((1.0/4.0)*r1_box_p_e2p1_hi + (1.0/4.0)*r1_box_p_e2p1_lo);
                    const vd r1_box_p_e2p1_Uhi = r1_box_p_e2p1_hi - 2*vfloor(cs134);
                    const vd r1_box_p_e2p1_Ulo = r1_box_p_e2p1_lo - 2*vfloor(cs135);
                    const vd cs136 = -r1_box_p_e2p1_n;
                    const vd cs137 = vfloor((1.0/2.0)*r1_box_p_e2p1_n);
                    const vd cs138 = 2*cs137;
                    const vd cs139 = vminn(VB(1), r1_box_p_e2p1_Uhi);
                    const vd cs140 = vminn(VB(1), r1_box_p_e2p1_Ulo);
                    const vd r1_box_p_e2p1_M = vsel(r1_box_p_e2p1_in0, -r1_box_p_e2p1_mmid + 2*vminn(VB(1), r1_box_p_e2p1_mmid), vsel(r1_box_p_e2p1_in1, cs136 + cs138 + 2*vminn(VB(1), -cs138 + r1_box_p_e2p1_n) + (((-cs136 - r1_box_p_e2p1_lo)*(-cs136 - r1_box_p_e2p1_lo)) + ((cs136 + r1_box_p_e2p1_hi)*(cs136 + r1_box_p_e2p1_hi)))*(4*cs137 + (-2)*r1_box_p_e2p1_n + 1)/(2*r1_box_p_e2p1_hi + (-2)*r1_box_p_e2p1_lo), (-cs135 + (cs139*cs139) + (-2)*cs139 - (cs140*cs140) + 2*cs140 - 1.0/2.0*(r1_box_p_e2p1_Uhi*r1_box_p_e2p1_Uhi) + (3.0/2.0)*r1_box_p_e2p1_Uhi + (1.0/2.0)*(r1_box_p_e2p1_Ulo*r1_box_p_e2p1_Ulo) + (-3.0/2.0)*r1_box_p_e2p1_Ulo + (1.0/2.0)*r1_box_p_e2p1_hi)/(r1_box_p_e2p1_hi - r1_box_p_e2p1_lo)));
                    const vd r1_box_p_e2p1 = vsel(r1_box_p_straight, cs93*(cs132 + r1_box_p_e2u), cs94 + r1_box_p_e2p1_M);
                    const vm r1_box_p_e3x = vlt(cs123*cs74, VB(0));
                    const vd r1_box_p_e3f = vsel(r1_box_p_e3x, -cs122/r1_box_p_bv, VB(1));
                    const vd r1_box_p_e3u = -cs95 - r1_box_p_bu*r1_box_p_e3f;
                    const vd r1_box_p_e3v = vsel(r1_box_p_e3x, r1_box_p_mu, -cs72);
                    const vd cs141 = r1_box_p_cu + r1_box_p_e3u;
                    const vd r1_box_p_e3p0_lo = vmin(cs133, cs141);
                    const vd r1_box_p_e3p0_hi = vmax(cs133, cs141);
                    const vd r1_box_p_e3p0_n = vfloor(r1_box_p_e3p0_lo) + 1;
                    const vm r1_box_p_e3p0_in0 = vle(r1_box_p_e3p0_hi, r1_box_p_e3p0_n);
                    const vm r1_box_p_e3p0_in1 = vle(r1_box_p_e3p0_hi, 1 + r1_box_p_e3p0_n);
                    const vd cs142 = (1.0/2.0)*r1_box_p_e3p0_hi;
                    const vd cs143 = (1.0/2.0)*r1_box_p_e3p0_lo;
                    const vd r1_box_p_e3p0_mmid = cs142 + cs143 - 2*vfloor((1.0/4.0)*r1_box_p_e3p0_hi + (1.0/4.0)*r1_box_p_e3p0_lo);
                    const vd r1_box_p_e3p0_Uhi = r1_box_p_e3p0_hi - 2*vfloor(cs142);
                    const vd r1_box_p_e3p0_Ulo = r1_box_p_e3p0_lo - 2*vfloor(cs143);
                    const vd cs144 = -r1_box_p_e3p0_n;
                    const vd cs145 = vfloor((1.0/2.0)*r1_box_p_e3p0_n);
                    const vd cs146 = 2*cs145;
                    const vd cs147 = vminn(VB(1), r1_box_p_e3p0_Uhi);
                    const vd cs148 = vminn(VB(1), r1_box_p_e3p0_Ulo);
                    const vd r1_box_p_e3p0_M = vsel(r1_box_p_e3p0_in0, -r1_box_p_e3p0_mmid + 2*vminn(VB(1), r1_box_p_e3p0_mmid), vsel(r1_box_p_e3p0_in1, cs144 + cs146 + 2*vminn(VB(1), -cs146 + r1_box_p_e3p0_n) + (((-cs144 - r1_box_p_e3p0_lo)*(-cs144 - r1_box_p_e3p0_lo)) + ((cs144 + r1_box_p_e3p0_hi)*(cs144 + r1_box_p_e3p0_hi)))*(4*cs145 + (-2)*r1_box_p_e3p0_n + 1)/(2*r1_box_p_e3p0_hi + (-2)*r1_box_p_e3p0_lo), (-cs143 + (cs147*cs147) + (-2)*cs147 - (cs148*cs148) + 2*cs148 - 1.0/2.0*(r1_box_p_e3p0_Uhi*r1_box_p_e3p0_Uhi) + (3.0/2.0)*r1_box_p_e3p0_Uhi + (1.0/2.0)*(r1_box_p_e3p0_Ulo*r1_box_p_e3p0_Ulo) + (-3.0/2.0)*r1_box_p_e3p0_Ulo + (1.0/2.0)*r1_box_p_e3p0_hi)/(r1_box_p_e3p0_hi - r1_box_p_e3p0_lo)));
                    const vd r1_box_p_e3p0 = vsel(r1_box_p_straight, cs93*(cs132 + r1_box_p_e3u), cs94 + r1_box_p_e3p0_M);
                    const vd r1_box_p_e3p1_lo = vmin(cs141, cs84);
                    const vd r1_box_p_e3p1_hi = vmax(cs141, cs84);
                    const vd r1_box_p_e3p1_n = vfloor(r1_box_p_e3p1_lo) + 1;
                    const vm r1_box_p_e3p1_in0 = vle(r1_box_p_e3p1_hi, r1_box_p_e3p1_n);
                    const vm r1_box_p_e3p1_in1 = vle(r1_box_p_e3p1_hi, 1 + r1_box_p_e3p1_n);
                    const vd cs149 = (1.0/2.0)*r1_box_p_e3p1_hi;
                    const vd cs150 = (1.0/2.0)*r1_box_p_e3p1_lo;
                    const vd r1_box_p_e3p1_mmid = cs149 + cs150 - 2*vfloor((1.0/4.0)*r1_box_p_e3p1_hi + (1.0/4.0)*r1_box_p_e3p1_lo);
                    const vd r1_box_p_e3p1_Uhi = r1_box_p_e3p1_hi - 2*vfloor(cs149);
                    const vd r1_box_p_e3p1_Ulo = r1_box_p_e3p1_lo - 2*vfloor(cs150);
                    const vd cs151 = -r1_box_p_e3p1_n;
                    const vd cs152 = vfloor((1.0/2.0)*r1_box_p_e3p1_n);
                    const vd cs153 = 2*cs152;
                    const vd cs154 = vminn(VB(1), r1_box_p_e3p1_Uhi);
                    const vd cs155 = vminn(VB(1), r1_box_p_e3p1_Ulo);
                    const vd r1_box_p_e3p1_M = vsel(r1_box_p_e3p1_in0, -r1_box_p_e3p1_mmid + 2*vminn(VB(1), r1_box_p_e3p1_mmid), vsel(r1_box_p_e3p1_in1, cs151 + cs153 + 2*vminn(VB(1), -cs153 + r1_box_p_e3p1_n) + (((-cs151 - r1_box_p_e3p1_lo)*(-cs151 - r1_box_p_e3p1_lo)) + ((cs151 + r1_box_p_e3p1_hi)*(cs151 + r1_box_p_e3p1_hi)))*(4*cs152 + (-2)*r1_box_p_e3p1_n + 1)/(2*r1_box_p_e3p1_hi + (-2)*r1_box_p_e3p1_lo), (-cs150 + (cs154*cs154) + (-2)*cs154 - (cs155*cs155) + 2*cs155 - 1.0/2.0*(r1_box_p_e3p1_Uhi*r1_box_p_e3p1_Uhi) + (3.0/2.0)*r1_box_p_e3p1_Uhi + (1.0/2.0)*(r1_box_p_e3p1_Ulo*r1_box_p_e3p1_Ulo) + (-3.0/2.0)*r1_box_p_e3p1_Ulo + (1.0/2.0)*r1_box_p_e3p1_hi)/(r1_box_p_e3p1_hi - r1_box_p_e3p1_lo)));
                    const vd r1_box_p_e3p1 = vsel(r1_box_p_straight, cs93*(-cs81 + r1_box_p_e3u), cs94 + r1_box_p_e3p1_M);
                    const vd r1_box_p_area = cs69;
                    const vd cs156 = (-2)*r1_box_p_m + 4*vfloor((1.0/2.0)*r1_box_p_m) + 1;
                    const vd cs157 = (1.0/4.0)*r1_box_p_av;
                    const vd cs158 = (1.0/4.0)*r1_box_p_bv;
                    const vd cs159 = cs157 + cs158;
                    const vd cs160 = -cs156;
                    const vd cs161 = (1.0/2.0)*r1_box_p_e1v;
                    const vd cs162 = cs157 - cs158;
                    const vd cs163 = (1.0/2.0)*r1_box_p_e2v;
                    const vd cs164 = -cs157 + cs158;
                    r1_box_p_mean = (r1_box_p_e0p0*(cs72 + r1_box_p_e0v)*vsel(vle(r1_box_p_mu, -cs159 + (1.0/2.0)*r1_box_p_e0v), cs156, cs160) + r1_box_p_e0p1*(-cs75 - r1_box_p_e0v)*vsel(vle(r1_box_p_mu, cs162 + (1.0/2.0)*r1_box_p_e0v), cs156, cs160) + r1_box_p_e1p0*(cs75 + r1_box_p_e1v)*vsel(vle(r1_box_p_mu, cs161 + cs162), cs156, cs160) + r1_box_p_e1p1*(cs72 - r1_box_p_e1v)*vsel(vle(r1_box_p_mu, cs159 + cs161), cs156, cs160) + r1_box_p_e2p0*(-cs72 + r1_box_p_e2v)*vsel(vle(r1_box_p_mu, cs159 + cs163), cs156, cs160) + r1_box_p_e2p1*(-cs82 - r1_box_p_e2v)*vsel(vle(r1_box_p_mu, cs163 + cs164), cs156, cs160) + r1_box_p_e3p0*(cs82 + r1_box_p_e3v)*vsel(vle(r1_box_p_mu, cs164 + (1.0/2.0)*r1_box_p_e3v), cs156, cs160) + r1_box_p_e3p1*(-cs72 - r1_box_p_e3v)*vsel(vle(r1_box_p_mu, -cs159 + (1.0/2.0)*r1_box_p_e3v), cs156, cs160))/r1_box_p_area;
                }
                vd r1_box_base = VB(0.0);
                if (vany(r1_selF)) {
                    const vd r1_box_pmean = vsel(r1_box_p_exact, r1_box_p_mean, r1_box_Sx*r1_box_Sy);
                    r1_box_base = vsel(r1_box_flat, vsel(r1_pos, VB(17.0/20.0), VB(3.0/20.0)), (7*r1_box_pmean)/20.0 + 1.0/2.0);
                }
                vm r1_L0_lit = vbool(0);
                vm r1_L1_lit = vbool(0);
                vd r1_rgb_r = VB(0.0);
                vd r1_rgb_g = VB(0.0);
                vd r1_rgb_b = VB(0.0);
                if (vany(r1_hit)) {
                    const vd cs165 = cs25_vb*r1_box_base;
                    const vd r1_rho_r = vsel(r1_selA, matA_r_vb, vsel(r1_selB, matB_r_vb, vkeep(r1_selF, cs165)));
                    const vd r1_rho_g = vsel(r1_selA, matA_g_vb, vsel(r1_selB, matB_g_vb, vkeep(r1_selF, cs165)));
                    const vd r1_rho_b = vsel(r1_selA, matA_b_vb, vsel(r1_selB, matB_b_vb, vkeep(r1_selF, r1_box_base)));
                    const vm r1_testA = (r1_selB | r1_selF);
                    const vm r1_testB = (vbool(b_on) & (r1_selA | r1_selF));
                    const vd r1_L0_w_x = L0_x_vb + cs50;
                    const vd r1_L0_w_y = L0_y_vb + cs52;
                    const vd r1_L0_w_z = L0_z_vb + cs54;
                    const vd cs166 = (r1_L0_w_x*r1_L0_w_x) + (r1_L0_w_y*r1_L0_w_y) + (r1_L0_w_z*r1_L0_w_z);
                    const vd r1_L0_a2 = cs166;
                    const vd r1_L0_A_b2 = r1_L0_w_x*r1_P_x + r1_L0_w_y*r1_P_y + r1_L0_w_z*r1_P_z;
                    const vd r1_L0_A_c2 = cs28_vb + (r1_P_x*r1_P_x) + (r1_P_y*r1_P_y) + (r1_P_z*r1_P_z);
                    const vd r1_L0_A_disc = (r1_L0_A_b2*r1_L0_A_b2) - r1_L0_A_c2*r1_L0_a2;
                    const vm r1_L0_A_blocked = (vge(r1_L0_A_disc, VB(0)) & vlt(r1_L0_A_b2, VB(0)) & vgt(r1_L0_A_b2 + r1_L0_a2, VB(0)));
                    const vd r1_L0_B_q_x = cs51;
                    const vd r1_L0_B_q_y = cs53;
                    const vd r1_L0_B_q_z = cs55;
                    const vd r1_L0_B_b2 = r1_L0_B_q_x*r1_L0_w_x + r1_L0_B_q_y*r1_L0_w_y + r1_L0_B_q_z*r1_L0_w_z;
                    const vd r1_L0_B_c2 = cs7_vb + (r1_L0_B_q_x*r1_L0_B_q_x) + (r1_L0_B_q_y*r1_L0_B_q_y) + (r1_L0_B_q_z*r1_L0_B_q_z);
                    const vd r1_L0_B_disc = (r1_L0_B_b2*r1_L0_B_b2) - r1_L0_B_c2*r1_L0_a2;
                    const vm r1_L0_B_blocked = (vge(r1_L0_B_disc, VB(0)) & vlt(r1_L0_B_b2, VB(0)) & vgt(r1_L0_B_b2 + r1_L0_a2, VB(0)));
                    r1_L0_lit = (vbool(L0_on) & (~(r1_L0_A_blocked & r1_testA)) & (~(r1_L0_B_blocked & r1_testB)));
                    const vd r1_L1_w_x = L1_x_vb + cs50;
                    const vd r1_L1_w_y = L1_y_vb + cs52;
                    const vd r1_L1_w_z = L1_z_vb + cs54;
                    const vd cs167 = (r1_L1_w_x*r1_L1_w_x) + (r1_L1_w_y*r1_L1_w_y) + (r1_L1_w_z*r1_L1_w_z);
                    const vd r1_L1_a2 = cs167;
                    const vd r1_L1_A_b2 = r1_L1_w_x*r1_P_x + r1_L1_w_y*r1_P_y + r1_L1_w_z*r1_P_z;
                    const vd r1_L1_A_disc = -r1_L0_A_c2*r1_L1_a2 + (r1_L1_A_b2*r1_L1_A_b2);
                    const vm r1_L1_A_blocked = (vge(r1_L1_A_disc, VB(0)) & vlt(r1_L1_A_b2, VB(0)) & vgt(r1_L1_A_b2 + r1_L1_a2, VB(0)));
                    const vd r1_L1_B_b2 = r1_L0_B_q_x*r1_L1_w_x + r1_L0_B_q_y*r1_L1_w_y + r1_L0_B_q_z*r1_L1_w_z;
                    const vd r1_L1_B_disc = -r1_L0_B_c2*r1_L1_a2 + (r1_L1_B_b2*r1_L1_B_b2);
                    const vm r1_L1_B_blocked = (vge(r1_L1_B_disc, VB(0)) & vlt(r1_L1_B_b2, VB(0)) & vgt(r1_L1_B_b2 + r1_L1_a2, VB(0)));
                    r1_L1_lit = (vbool(L1_on) & (~(r1_L1_A_blocked & r1_testA)) & (~(r1_L1_B_blocked & r1_testB)));
                    const vd r1_L0_inv_wn = (1.0/vsqrt(cs166));
                    const vd r1_L0_what_x = r1_L0_inv_wn*r1_L0_w_x;
                    const vd r1_L0_what_y = r1_L0_inv_wn*r1_L0_w_y;
                    const vd r1_L0_what_z = r1_L0_inv_wn*r1_L0_w_z;
                    const vd r1_L0_mu = r1_L0_what_x*r1_N_x + r1_L0_what_y*r1_N_y + r1_L0_what_z*r1_N_z;
                    const vd r1_L0_h_x = r1_L0_what_x + r1_v_x;
                    const vd r1_L0_h_y = r1_L0_what_y + r1_v_y;
                    const vd r1_L0_h_z = r1_L0_what_z + r1_v_z;
                    const vd r1_L0_hN = r1_L0_h_x*r1_N_x + r1_L0_h_y*r1_N_y + r1_L0_h_z*r1_N_z;
                    const vd r1_L0_cos2 = (r1_L0_hN*r1_L0_hN)/((r1_L0_h_x*r1_L0_h_x) + (r1_L0_h_y*r1_L0_h_y) + (r1_L0_h_z*r1_L0_h_z));
                    const vd r1_L0_spec = (vany((r1_L0_lit & vgt(r1_L0_hN, VB(0)))) ? vkeep((r1_L0_lit & vgt(r1_L0_hN, VB(0))), vpow(r1_L0_cos2, cs30)) : VB(0));
                    const vd r1_L0_diff = vmaxn(VB(0), r1_L0_mu);
                    const vd r1_L1_inv_wn = (1.0/vsqrt(cs167));
                    const vd r1_L1_what_x = r1_L1_inv_wn*r1_L1_w_x;
                    const vd r1_L1_what_y = r1_L1_inv_wn*r1_L1_w_y;
                    const vd r1_L1_what_z = r1_L1_inv_wn*r1_L1_w_z;
                    const vd r1_L1_mu = r1_L1_what_x*r1_N_x + r1_L1_what_y*r1_N_y + r1_L1_what_z*r1_N_z;
                    const vd r1_L1_h_x = r1_L1_what_x + r1_v_x;
                    const vd r1_L1_h_y = r1_L1_what_y + r1_v_y;
                    const vd r1_L1_h_z = r1_L1_what_z + r1_v_z;
                    const vd r1_L1_hN = r1_L1_h_x*r1_N_x + r1_L1_h_y*r1_N_y + r1_L1_h_z*r1_N_z;
                    const vd r1_L1_cos2 = (r1_L1_hN*r1_L1_hN)/((r1_L1_h_x*r1_L1_h_x) + (r1_L1_h_y*r1_L1_h_y) + (r1_L1_h_z*r1_L1_h_z));
                    const vd r1_L1_spec = (vany((r1_L1_lit & vgt(r1_L1_hN, VB(0)))) ? vkeep((r1_L1_lit & vgt(r1_L1_hN, VB(0))), vpow(r1_L1_cos2, cs30)) : VB(0));
                    const vd r1_L1_diff = vmaxn(VB(0), r1_L1_mu);
                    const vd cs168 = ks_vb*r1_L0_spec;
                    const vd cs169 = kd_vb*r1_rho_r;
                    const vd cs170 = ks_vb*r1_L1_spec;
                    r1_rgb_r = cs31_vb + vkeep(r1_L0_lit, L0_r_vb*(cs168 + cs169*r1_L0_diff)) + vkeep(r1_L1_lit, L1_r_vb*(cs169*r1_L1_diff + cs170));
                    const vd cs171 = kd_vb*r1_rho_g;
                    r1_rgb_g = cs35_vb + vkeep(r1_L0_lit, L0_g_vb*(cs168 + cs171*r1_L0_diff)) + vkeep(r1_L1_lit, L1_g_vb*(cs170 + cs171*r1_L1_diff));
                    const vd cs172 = kd_vb*r1_rho_b;
                    r1_rgb_b = cs37_vb + vkeep(r1_L0_lit, L0_b_vb*(cs168 + cs172*r1_L0_diff)) + vkeep(r1_L1_lit, L1_b_vb*(cs170 + cs172*r1_L1_diff));
                }
                const vd out_r = vkeep(p_hit, p_kr*vkeep(r1_hit, r1_rgb_r) + p_rgb_r);
                const vd out_g = vkeep(p_hit, p_kr*vkeep(r1_hit, r1_rgb_g) + p_rgb_g);
                const vd out_b = vkeep(p_hit, p_kr*vkeep(r1_hit, r1_rgb_b) + p_rgb_b);
                const vd p_code = 4*vkeep((p_L0_lit & p_hit), VB(1)) + 8*vkeep((p_L1_lit & p_hit), VB(1)) + 16*vkeep((p_pos & p_selF), VB(1)) + vsel(p_selA, VB(1), vsel(p_selB, VB(2), vkeep(p_selF, VB(3))));
                const vd r1_code = 4*vkeep((r1_L0_lit & r1_hit), VB(1)) + 8*vkeep((r1_L1_lit & r1_hit), VB(1)) + 16*vkeep((r1_pos & r1_selF), VB(1)) + vsel(r1_selA, VB(1), vsel(r1_selB, VB(2), vkeep(r1_selF, VB(3))));
                if (lanes == SYMC_W) {
                    {
                        const vd b0_0 = out_r;
                        const vd b0_1 = out_g;
                        const vd b0_2 = out_b;
#ifdef SYMC_VECTOR_STORES
                        vstore_rgb(o0 + 3 * idx, b0_0, b0_1, b0_2);
#else
                        for (int l = 0; l < lanes; ++l) {
                            o0[(idx + l) * 3 + 0] = b0_0[l];
                            o0[(idx + l) * 3 + 1] = b0_1[l];
                            o0[(idx + l) * 3 + 2] = b0_2[l];
                        }
#endif
                    }
                    {
                        const vd b1_0 = p_code;
#ifdef SYMC_VECTOR_STORES
                        vstore_u8(o1 + idx, b1_0);
#else
                        for (int l = 0; l < lanes; ++l) {
                            o1[idx + l] = (uint8_t)b1_0[l];
                        }
#endif
                    }
                    {
                        const vd b2_0 = r1_code;
#ifdef SYMC_VECTOR_STORES
                        vstore_u8(o2 + idx, b2_0);
#else
                        for (int l = 0; l < lanes; ++l) {
                            o2[idx + l] = (uint8_t)b2_0[l];
                        }
#endif
                    }
                    if (o3) {
                        const vd b3_0 = p_t;
                        const vd b3_1 = r1_t;
#ifdef SYMC_VECTOR_STORES
                        vstore_pair(o3 + 2 * idx, b3_0, b3_1);
#else
                        for (int l = 0; l < lanes; ++l) {
                            o3[(idx + l) * 2 + 0] = b3_0[l];
                            o3[(idx + l) * 2 + 1] = b3_1[l];
                        }
#endif
                    }
                } else {
                    {
                        const vd b0_0 = out_r;
                        const vd b0_1 = out_g;
                        const vd b0_2 = out_b;
                        for (int l = 0; l < lanes; ++l) {
                            o0[(idx + l) * 3 + 0] = b0_0[l];
                            o0[(idx + l) * 3 + 1] = b0_1[l];
                            o0[(idx + l) * 3 + 2] = b0_2[l];
                        }
                    }
                    {
                        const vd b1_0 = p_code;
                        for (int l = 0; l < lanes; ++l) {
                            o1[idx + l] = (uint8_t)b1_0[l];
                        }
                    }
                    {
                        const vd b2_0 = r1_code;
                        for (int l = 0; l < lanes; ++l) {
                            o2[idx + l] = (uint8_t)b2_0[l];
                        }
                    }
                    if (o3) {
                        const vd b3_0 = p_t;
                        const vd b3_1 = r1_t;
                        for (int l = 0; l < lanes; ++l) {
                            o3[(idx + l) * 2 + 0] = b3_0[l];
                            o3[(idx + l) * 2 + 1] = b3_1[l];
                        }
                    }
                }
            }
        }
    }
    return 0;
}

int symc_point(const char *scalars, double *out)
{
    (void)scalars; (void)out;
    return 2;  /* array inputs or byte outputs: use symc_run */
}

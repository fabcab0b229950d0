/* symcompile kernel blinn_none_d1_raw — generated from the sympy front end, do not edit.
 * front end f118e3c147718ce8; regenerate with `python build.py`.
 * model=blinn selftest=none depth=1 assembly=raw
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

const char *symc_info(void) { return "{\"name\":\"blinn_none_d1_raw\",\"params\":[\"R\",\"e\",\"R2\",\"Cb_x\",\"Cb_y\",\"Cb_z\",\"b_on\",\"floor_on\",\"L0_x\",\"L0_y\",\"L0_z\",\"L0_r\",\"L0_g\",\"L0_b\",\"L0_on\",\"L1_x\",\"L1_y\",\"L1_z\",\"L1_r\",\"L1_g\",\"L1_b\",\"L1_on\",\"ambient_r\",\"ambient_g\",\"ambient_b\",\"matA_r\",\"matA_g\",\"matA_b\",\"matB_r\",\"matB_g\",\"matB_b\",\"ka\",\"kd\",\"ks\",\"shin\",\"krA\",\"krB\",\"krf\",\"alpha\",\"eps\",\"magnify\",\"cx\",\"cy\"],\"flags\":[\"L0_on\",\"L1_on\",\"b_on\",\"floor_on\"],\"arrays\":[],\"outputs\":[[\"radiance\",\"f64\",3,false],[\"pcode\",\"u8\",1,false],[\"rcode\",\"u8\",1,false],[\"t\",\"f64\",2,true]]}"; }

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
    const double cs22 = 1 - alpha;
    const double cs26 = -cs0;
    const double cs28 = (1.0/2.0)*shin;
    const double cs29 = ambient_r*ka;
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
    const vd cs26_vb = VB(cs26);
    const vd cs29_vb = VB(cs29);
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
                const vd p_A_sqrt = vsqrt(p_A_disc);
                const vd p_A_near = (-p_A_b - p_A_sqrt)/p_A_a;
                const vm p_A_ok = (p_A_meets & vgt(p_A_near, VB(0)));
                const vd p_B_b = -e*p_B_oc_z + p_B_oc_x_vb*x + p_B_oc_y*y;
                const vd p_B_disc = -p_A_a*p_B_c_vb + (p_B_b*p_B_b);
                const vm p_B_meets = vge(p_B_disc, VB(0));
                const vd p_B_sqrt = vsqrt(p_B_disc);
                const vd p_B_near = (-p_B_b - p_B_sqrt)/p_A_a;
                const vm p_B_ok = (vbool(b_on) & p_B_meets & vgt(p_B_near, VB(0)));
                const vm cs9 = (~p_B_ok);
                const vm p_selA = (p_A_ok & (vbool(cs8) | vle(p_A_near, VB(1))) & (cs9 | vle(p_A_near, p_B_near)));
                const vm cs10 = (~p_A_ok);
                const vm p_selB = (p_B_ok & (cs10 | vlt(p_B_near, p_A_near)) & (vbool(cs8) | vle(p_B_near, VB(1))));
                const vm p_selF = (vbool(floor_on) & (cs10 | vlt(VB(1), p_A_near)) & (cs9 | vlt(VB(1), p_B_near)));
                const vd cs11 = vkeep(p_selF, VB(1));
                const vd cs12 = vkeep(p_selA, VB(1));
                const vd cs13 = vkeep(p_selB, VB(1));
                const vd p_t = cs11 + cs12*p_A_near + cs13*p_B_near;
                const vm p_hit = (p_selA | p_selB | p_selF);
                const vd p_P_x = p_t*x;
                const vd p_P_y = p_t*y;
                const vd p_P_z = -cs6 - e_vb*p_t;
                const vd cs14 = cs12/R_vb;
                const vd cs15 = -p_P_x;
                const vd cs16 = -Cb_x - cs15;
                const vd cs17 = cs13/R2_vb;
                const vd p_N_x = cs14*p_P_x + cs16*cs17;
                const vd cs18 = -p_P_y;
                const vd cs19 = -Cb_y - cs18;
                const vd p_N_y = cs14*p_P_y + cs17*cs19;
                const vd cs20 = -p_P_z;
                const vd cs21 = -Cb_z - cs20;
                const vd p_N_z = cs11 + cs14*p_P_z + cs17*cs21;
                const vd p_chk = cs11*vsinsign(3.141592653589793*p_P_x)*vsinsign(3.141592653589793*p_P_y);
                const vm p_pos = vge(p_chk, VB(0));
                const vd cs23 = cs11*((17*vkeep(p_pos, VB(1)))/20.0 + (3*vkeep((~p_pos), VB(1)))/20.0);
                const vd cs24 = cs22_vb*cs23;
                const vd p_rho_r = cs12*matA_r_vb + cs13*matB_r_vb + cs24;
                const vd p_rho_g = cs12*matA_g_vb + cs13*matB_g_vb + cs24;
                const vd p_rho_b = cs12*matA_b_vb + cs13*matB_b_vb + cs23;
                const vm p_testA = (p_selB | p_selF);
                const vm p_testB = (vbool(b_on) & (p_selA | p_selF));
                const vd p_L0_w_x = L0_x_vb + cs15;
                const vd p_L0_w_y = L0_y_vb + cs18;
                const vd p_L0_w_z = L0_z_vb + cs20;
                const vd cs25 = (p_L0_w_x*p_L0_w_x) + (p_L0_w_y*p_L0_w_y) + (p_L0_w_z*p_L0_w_z);
                const vd p_L0_a2 = cs25;
                const vd p_L0_A_b2 = p_L0_w_x*p_P_x + p_L0_w_y*p_P_y + p_L0_w_z*p_P_z;
                const vd p_L0_A_c2 = cs26_vb + (p_P_x*p_P_x) + (p_P_y*p_P_y) + (p_P_z*p_P_z);
                const vd p_L0_A_disc = (p_L0_A_b2*p_L0_A_b2) - p_L0_A_c2*p_L0_a2;
                const vm p_L0_A_blocked = (vge(p_L0_A_disc, VB(0)) & vlt(p_L0_A_b2, VB(0)) & vgt(p_L0_A_b2 + p_L0_a2, VB(0)));
                const vd p_L0_B_q_x = cs16;
                const vd p_L0_B_q_y = cs19;
                const vd p_L0_B_q_z = cs21;
                const vd p_L0_B_b2 = p_L0_B_q_x*p_L0_w_x + p_L0_B_q_y*p_L0_w_y + p_L0_B_q_z*p_L0_w_z;
                const vd p_L0_B_c2 = cs7_vb + (p_L0_B_q_x*p_L0_B_q_x) + (p_L0_B_q_y*p_L0_B_q_y) + (p_L0_B_q_z*p_L0_B_q_z);
                const vd p_L0_B_disc = (p_L0_B_b2*p_L0_B_b2) - p_L0_B_c2*p_L0_a2;
                const vm p_L0_B_blocked = (vge(p_L0_B_disc, VB(0)) & vlt(p_L0_B_b2, VB(0)) & vgt(p_L0_B_b2 + p_L0_a2, VB(0)));
                const vm p_L0_lit = (vbool(L0_on) & (~(p_L0_A_blocked & p_testA)) & (~(p_L0_B_blocked & p_testB)));
                const vd p_L1_w_x = L1_x_vb + cs15;
                const vd p_L1_w_y = L1_y_vb + cs18;
                const vd p_L1_w_z = L1_z_vb + cs20;
                const vd cs27 = (p_L1_w_x*p_L1_w_x) + (p_L1_w_y*p_L1_w_y) + (p_L1_w_z*p_L1_w_z);
                const vd p_L1_a2 = cs27;
                const vd p_L1_A_b2 = p_L1_w_x*p_P_x + p_L1_w_y*p_P_y + p_L1_w_z*p_P_z;
                const vd p_L1_A_disc = -p_L0_A_c2*p_L1_a2 + (p_L1_A_b2*p_L1_A_b2);
                const vm p_L1_A_blocked = (vge(p_L1_A_disc, VB(0)) & vlt(p_L1_A_b2, VB(0)) & vgt(p_L1_A_b2 + p_L1_a2, VB(0)));
                const vd p_L1_B_b2 = p_L0_B_q_x*p_L1_w_x + p_L0_B_q_y*p_L1_w_y + p_L0_B_q_z*p_L1_w_z;
                const vd p_L1_B_disc = -p_L0_B_c2*p_L1_a2 + (p_L1_B_b2*p_L1_B_b2);
                const vm p_L1_B_blocked = (vge(p_L1_B_disc, VB(0)) & vlt(p_L1_B_b2, VB(0)) & vgt(p_L1_B_b2 + p_L1_a2, VB(0)));
                const vm p_L1_lit = (vbool(L1_on) & (~(p_L1_A_blocked & p_testA)) & (~(p_L1_B_blocked & p_testB)));
                const vd p_L0_inv_wn = (1.0/vsqrt(cs25));
                const vd p_L0_what_x = p_L0_inv_wn*p_L0_w_x;
                const vd p_L0_what_y = p_L0_inv_wn*p_L0_w_y;
                const vd p_L0_what_z = p_L0_inv_wn*p_L0_w_z;
                const vd p_L0_mu = p_L0_what_x*p_N_x + p_L0_what_y*p_N_y + p_L0_what_z*p_N_z;
                const vd p_L0_h_x = p_L0_what_x + p_v_x;
                const vd p_L0_h_y = p_L0_what_y + p_v_y;
                const vd p_L0_h_z = p_L0_what_z + p_v_z;
                const vd p_L0_hN = p_L0_h_x*p_N_x + p_L0_h_y*p_N_y + p_L0_h_z*p_N_z;
                const vd p_L0_cos2 = (p_L0_hN*p_L0_hN)/((p_L0_h_x*p_L0_h_x) + (p_L0_h_y*p_L0_h_y) + (p_L0_h_z*p_L0_h_z));
                const vd p_L0_spec = vpow(p_L0_cos2, cs28)*vkeep((p_L0_lit & vgt(p_L0_hN, VB(0))), VB(1));
                const vd p_L0_diff = vmaxn(VB(0), p_L0_mu);
                const vd p_L1_inv_wn = (1.0/vsqrt(cs27));
                const vd p_L1_what_x = p_L1_inv_wn*p_L1_w_x;
                const vd p_L1_what_y = p_L1_inv_wn*p_L1_w_y;
                const vd p_L1_what_z = p_L1_inv_wn*p_L1_w_z;
                const vd p_L1_mu = p_L1_what_x*p_N_x + p_L1_what_y*p_N_y + p_L1_what_z*p_N_z;
                const vd p_L1_h_x = p_L1_what_x + p_v_x;
                const vd p_L1_h_y = p_L1_what_y + p_v_y;
                const vd p_L1_h_z = p_L1_what_z + p_v_z;
                const vd p_L1_hN = p_L1_h_x*p_N_x + p_L1_h_y*p_N_y + p_L1_h_z*p_N_z;
                const vd p_L1_cos2 = (p_L1_hN*p_L1_hN)/((p_L1_h_x*p_L1_h_x) + (p_L1_h_y*p_L1_h_y) + (p_L1_h_z*p_L1_h_z));
                const vd p_L1_spec = vpow(p_L1_cos2, cs28)*vkeep((p_L1_lit & vgt(p_L1_hN, VB(0))), VB(1));
                const vd p_L1_diff = vmaxn(VB(0), p_L1_mu);
                const vd cs30 = vkeep(p_L0_lit, VB(1));
                const vd cs31 = ks_vb*p_L0_spec;
                const vd cs32 = kd_vb*p_rho_r;
                const vd cs33 = vkeep(p_L1_lit, VB(1));
                const vd cs34 = ks_vb*p_L1_spec;
                const vd p_rgb_r = L0_r_vb*cs30*(cs31 + cs32*p_L0_diff) + L1_r_vb*cs33*(cs32*p_L1_diff + cs34) + cs29_vb;
                const vd cs36 = kd_vb*p_rho_g;
                const vd p_rgb_g = L0_g_vb*cs30*(cs31 + cs36*p_L0_diff) + L1_g_vb*cs33*(cs34 + cs36*p_L1_diff) + cs35_vb;
                const vd cs38 = kd_vb*p_rho_b;
                const vd p_rgb_b = L0_b_vb*cs30*(cs31 + cs38*p_L0_diff) + L1_b_vb*cs33*(cs34 + cs38*p_L1_diff) + cs37_vb;
                const vd p_kr = cs11*krf_vb + cs12*krA_vb + cs13*krB_vb;
                const vd cs39 = (-2)*e_vb*p_N_z + 2*p_N_x*x + 2*p_N_y*y;
                const vd r1_V_x = -cs39*p_N_x + x;
                const vd r1_V_y = -cs39*p_N_y + y;
                const vd r1_V_z = -cs39*p_N_z - e;
                const vd cs40 = (r1_V_x*r1_V_x) + (r1_V_y*r1_V_y) + (r1_V_z*r1_V_z);
                const vd r1_A_a = cs40;
                const vd r1_A_b = p_P_x*r1_V_x + p_P_y*r1_V_y + p_P_z*r1_V_z;
                const vd r1_A_disc = -p_L0_A_c2*r1_A_a + (r1_A_b*r1_A_b);
                const vm r1_A_meets = vge(r1_A_disc, VB(0));
                const vd r1_A_sqrt = vsqrt(r1_A_disc);
                const vd r1_A_near = (-r1_A_b - r1_A_sqrt)/r1_A_a;
                const vd r1_A_far = (-r1_A_b + r1_A_sqrt)/r1_A_a;
                const vm cs42 = vgt(r1_A_near, VB(0));
                const vd r1_A_t = r1_A_far*vkeep(vle(r1_A_near, VB(0)), VB(1)) + r1_A_near*vkeep(cs42, VB(1));
                const vm r1_A_ok = (p_hit & r1_A_meets & (cs42 | vgt(r1_A_far, VB(0))));
                const vd r1_B_b = p_L0_B_q_x*r1_V_x + p_L0_B_q_y*r1_V_y + p_L0_B_q_z*r1_V_z;
                const vd r1_B_disc = -p_L0_B_c2*r1_A_a + (r1_B_b*r1_B_b);
                const vm r1_B_meets = vge(r1_B_disc, VB(0));
                const vd r1_B_sqrt = vsqrt(r1_B_disc);
                const vd r1_B_near = (-r1_B_b - r1_B_sqrt)/r1_A_a;
                const vd r1_B_far = (-r1_B_b + r1_B_sqrt)/r1_A_a;
                const vm cs43 = vgt(r1_B_near, VB(0));
                const vd r1_B_t = r1_B_far*vkeep(vle(r1_B_near, VB(0)), VB(1)) + r1_B_near*vkeep(cs43, VB(1));
                const vm r1_B_ok = (vbool(b_on) & p_hit & r1_B_meets & (cs43 | vgt(r1_B_far, VB(0))));
                const vm r1_F_down = (vbool(floor_on) & p_hit & vlt(r1_V_z, VB(0)));
                const vd r1_F_t = -p_P_z/r1_V_z;
                const vm r1_F_ok = (r1_F_down & vgt(r1_F_t, VB(0)));
                const vm cs44 = (~r1_B_ok);
                const vm cs45 = (~r1_F_ok);
                const vm r1_selA = (r1_A_ok & (cs44 | vle(r1_A_t, r1_B_t)) & (cs45 | vle(r1_A_t, r1_F_t)));
                const vm cs46 = (~r1_A_ok);
                const vm r1_selB = (r1_B_ok & (cs45 | vle(r1_B_t, r1_F_t)) & (cs46 | vlt(r1_B_t, r1_A_t)));
                const vm r1_selF = (r1_F_ok & (cs44 | vlt(r1_F_t, r1_B_t)) & (cs46 | vlt(r1_F_t, r1_A_t)));
                const vd cs47 = vkeep(r1_selA, VB(1));
                const vd cs48 = vkeep(r1_selB, VB(1));
                const vd cs49 = vkeep(r1_selF, VB(1));
                const vd r1_t = cs47*r1_A_t + cs48*r1_B_t + cs49*r1_F_t;
                const vm r1_hit = (r1_selA | r1_selB | r1_selF);
                const vd r1_P_x = p_P_x + r1_V_x*r1_t;
                const vd r1_P_y = p_P_y + r1_V_y*r1_t;
                const vd r1_P_z = p_P_z + r1_V_z*r1_t;
                const vd cs50 = cs47/R_vb;
                const vd cs51 = -r1_P_x;
                const vd cs52 = -Cb_x - cs51;
                const vd cs53 = cs48/R2_vb;
                const vd r1_N_x = cs50*r1_P_x + cs52*cs53;
                const vd cs54 = -r1_P_y;
                const vd cs55 = -Cb_y - cs54;
                const vd r1_N_y = cs50*r1_P_y + cs53*cs55;
                const vd cs56 = -r1_P_z;
                const vd cs57 = -Cb_z - cs56;
                const vd r1_N_z = cs49 + cs50*r1_P_z + cs53*cs57;
                const vd r1_inv_Vn = (1.0/vsqrt(cs40));
                const vd r1_v_x = -r1_V_x*r1_inv_Vn;
                const vd r1_v_y = -r1_V_y*r1_inv_Vn;
                const vd r1_v_z = -r1_V_z*r1_inv_Vn;
                const vd r1_chk = cs49*vsinsign(3.141592653589793*r1_P_x)*vsinsign(3.141592653589793*r1_P_y);
                const vm r1_pos = vge(r1_chk, VB(0));
                const vd cs58 = cs49*((17*vkeep(r1_pos, VB(1)))/20.0 + (3*vkeep((~r1_pos), VB(1)))/20.0);
                const vd cs59 = cs22_vb*cs58;
                const vd r1_rho_r = cs47*matA_r_vb + cs48*matB_r_vb + cs59;
                const vd r1_rho_g = cs47*matA_g_vb + cs48*matB_g_vb + cs59;
                const vd r1_rho_b = cs47*matA_b_vb + cs48*matB_b_vb + cs58;
                const vm r1_testA = (r1_selB | r1_selF);
                const vm r1_testB = (vbool(b_on) & (r1_selA | r1_selF));
                const vd r1_L0_w_x = L0_x_vb + cs51;
                const vd r1_L0_w_y = L0_y_vb + cs54;
                const vd r1_L0_w_z = L0_z_vb + cs56;
                const vd cs60 = (r1_L0_w_x*r1_L0_w_x) + (r1_L0_w_y*r1_L0_w_y) + (r1_L0_w_z*r1_L0_w_z);
                const vd r1_L0_a2 = cs60;
                const vd r1_L0_A_b2 = r1_L0_w_x*r1_P_x + r1_L0_w_y*r1_P_y + r1_L0_w_z*r1_P_z;
                const vd r1_L0_A_c2 = cs26_vb + (r1_P_x*r1_P_x) + (r1_P_y*r1_P_y) + (r1_P_z*r1_P_z);
                const vd r1_L0_A_disc = (r1_L0_A_b2*r1_L0_A_b2) - r1_L0_A_c2*r1_L0_a2;
                const vm r1_L0_A_blocked = (vge(r1_L0_A_disc, VB(0)) & vlt(r1_L0_A_b2, VB(0)) & vgt(r1_L0_A_b2 + r1_L0_a2, VB(0)));
                const vd r1_L0_B_q_x = cs52;
                const vd r1_L0_B_q_y = cs55;
                const vd r1_L0_B_q_z = cs57;
                const vd r1_L0_B_b2 = r1_L0_B_q_x*r1_L0_w_x + r1_L0_B_q_y*r1_L0_w_y + r1_L0_B_q_z*r1_L0_w_z;
                const vd r1_L0_B_c2 = cs7_vb + (r1_L0_B_q_x*r1_L0_B_q_x) + (r1_L0_B_q_y*r1_L0_B_q_y) + (r1_L0_B_q_z*r1_L0_B_q_z);
                const vd r1_L0_B_disc = (r1_L0_B_b2*r1_L0_B_b2) - r1_L0_B_c2*r1_L0_a2;
                const vm r1_L0_B_blocked = (vge(r1_L0_B_disc, VB(0)) & vlt(r1_L0_B_b2, VB(0)) & vgt(r1_L0_B_b2 + r1_L0_a2, VB(0)));
                const vm r1_L0_lit = (vbool(L0_on) & (~(r1_L0_A_blocked & r1_testA)) & (~(r1_L0_B_blocked & r1_testB)));
                const vd r1_L1_w_x = L1_x_vb + cs51;
                const vd r1_L1_w_y = L1_y_vb + cs54;
                const vd r1_L1_w_z = L1_z_vb + cs56;
                const vd cs61 = (r1_L1_w_x*r1_L1_w_x) + (r1_L1_w_y*r1_L1_w_y) + (r1_L1_w_z*r1_L1_w_z);
                const vd r1_L1_a2 = cs61;
                const vd r1_L1_A_b2 = r1_L1_w_x*r1_P_x + r1_L1_w_y*r1_P_y + r1_L1_w_z*r1_P_z;
                const vd r1_L1_A_disc = -r1_L0_A_c2*r1_L1_a2 + (r1_L1_A_b2*r1_L1_A_b2);
                const vm r1_L1_A_blocked = (vge(r1_L1_A_disc, VB(0)) & vlt(r1_L1_A_b2, VB(0)) & vgt(r1_L1_A_b2 + r1_L1_a2, VB(0)));
                const vd r1_L1_B_b2 = r1_L0_B_q_x*r1_L1_w_x + r1_L0_B_q_y*r1_L1_w_y + r1_L0_B_q_z*r1_L1_w_z;
                const vd r1_L1_B_disc = -r1_L0_B_c2*r1_L1_a2 + (r1_L1_B_b2*r1_L1_B_b2);
                const vm r1_L1_B_blocked = (vge(r1_L1_B_disc, VB(0)) & vlt(r1_L1_B_b2, VB(0)) & vgt(r1_L1_B_b2 + r1_L1_a2, VB(0)));
                const vm r1_L1_lit = (vbool(L1_on) & (~(r1_L1_A_blocked & r1_testA)) & (~(r1_L1_B_blocked & r1_testB)));
                const vd r1_L0_inv_wn = (1.0/vsqrt(cs60));
                const vd r1_L0_what_x = r1_L0_inv_wn*r1_L0_w_x;
                const vd r1_L0_what_y = r1_L0_inv_wn*r1_L0_w_y;
                const vd r1_L0_what_z = r1_L0_inv_wn*r1_L0_w_z;
                const vd r1_L0_mu = r1_L0_what_x*r1_N_x + r1_L0_what_y*r1_N_y + r1_L0_what_z*r1_N_z;
                const vd r1_L0_h_x = r1_L0_what_x + r1_v_x;
                const vd r1_L0_h_y = r1_L0_what_y + r1_v_y;
                const vd r1_L0_h_z = r1_L0_what_z + r1_v_z;
                const vd r1_L0_hN = r1_L0_h_x*r1_N_x + r1_L0_h_y*r1_N_y + r1_L0_h_z*r1_N_z;
                const vd r1_L0_cos2 = (r1_L0_hN*r1_L0_hN)/((r1_L0_h_x*r1_L0_h_x) + (r1_L0_h_y*r1_L0_h_y) + (r1_L0_h_z*r1_L0_h_z));
                const vd r1_L0_spec = vpow(r1_L0_cos2, cs28)*vkeep((r1_L0_lit & vgt(r1_L0_hN, VB(0))), VB(1));
                const vd r1_L0_diff = vmaxn(VB(0), r1_L0_mu);
                const vd r1_L1_inv_wn = (1.0/vsqrt(cs61));
                const vd r1_L1_what_x = r1_L1_inv_wn*r1_L1_w_x;
                const vd r1_L1_what_y = r1_L1_inv_wn*r1_L1_w_y;
                const vd r1_L1_what_z = r1_L1_inv_wn*r1_L1_w_z;
                const vd r1_L1_mu = r1_L1_what_x*r1_N_x + r1_L1_what_y*r1_N_y + r1_L1_what_z*r1_N_z;
                const vd r1_L1_h_x = r1_L1_what_x + r1_v_x;
                const vd r1_L1_h_y = r1_L1_what_y + r1_v_y;
                const vd r1_L1_h_z = r1_L1_what_z + r1_v_z;
                const vd r1_L1_hN = r1_L1_h_x*r1_N_x + r1_L1_h_y*r1_N_y + r1_L1_h_z*r1_N_z;
                const vd r1_L1_cos2 = (r1_L1_hN*r1_L1_hN)/((r1_L1_h_x*r1_L1_h_x) + (r1_L1_h_y*r1_L1_h_y) + (r1_L1_h_z*r1_L1_h_z));
                const vd r1_L1_spec = vpow(r1_L1_cos2, cs28)*vkeep((r1_L1_lit & vgt(r1_L1_hN, VB(0))), VB(1));
                const vd r1_L1_diff = vmaxn(VB(0), r1_L1_mu);
                const vd cs62 = vkeep(r1_L0_lit, VB(1));
                const vd cs63 = ks_vb*r1_L0_spec;
                const vd cs64 = kd_vb*r1_rho_r;
                const vd cs65 = vkeep(r1_L1_lit, VB(1));
                const vd cs66 = ks_vb*r1_L1_spec;
                const vd r1_rgb_r = L0_r_vb*cs62*(cs63 + cs64*r1_L0_diff) + L1_r_vb*cs65*(cs64*r1_L1_diff + cs66) + cs29_vb;
                const vd cs67 = kd_vb*r1_rho_g;
                const vd r1_rgb_g = L0_g_vb*cs62*(cs63 + cs67*r1_L0_diff) + L1_g_vb*cs65*(cs66 + cs67*r1_L1_diff) + cs35_vb;
                const vd cs68 = kd_vb*r1_rho_b;
                const vd r1_rgb_b = L0_b_vb*cs62*(cs63 + cs68*r1_L0_diff) + L1_b_vb*cs65*(cs66 + cs68*r1_L1_diff) + cs37_vb;
                const vd cs69 = vkeep(p_hit, VB(1));
                const vd cs70 = p_kr*vkeep(r1_hit, VB(1));
                const vd out_r = cs69*(cs70*r1_rgb_r + p_rgb_r);
                const vd out_g = cs69*(cs70*r1_rgb_g + p_rgb_g);
                const vd out_b = cs69*(cs70*r1_rgb_b + p_rgb_b);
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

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

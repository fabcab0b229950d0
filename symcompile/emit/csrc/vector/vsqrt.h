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

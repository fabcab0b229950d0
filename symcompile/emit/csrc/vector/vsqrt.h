static inline vd vsqrt(vd x)
{
#if defined(__AVX__) && SYMC_W == @avx@
    return (vd)__builtin_ia32_sqrt@p@256((@reg@)x);
#elif defined(__AVX512F__) && SYMC_W == @avx2@
    return (vd)_mm512_sqrt_@p@((@m512@)x);
#elif defined(__AVX__) && SYMC_W == @avx2@
    return JOIN((@half@)__builtin_ia32_sqrt@p@256((@reg@)LO(x)), (@half@)__builtin_ia32_sqrt@p@256((@reg@)HI(x)));
#else
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = sqrt@f@(x[l]);
    return r;
#endif
}

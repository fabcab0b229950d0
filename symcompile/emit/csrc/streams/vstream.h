static inline void vstream(double *dst, const double *src, int64_t n)
{
    /* n doubles of a stage row to an output: the whole cache lines from dst on by non-temporal stores
       (a line written without being read first), the rest by plain ones */
#if defined(__AVX__)
    if (!((uintptr_t)dst & 63)) {
        for (; n >= 8; n -= 8, dst += 8, src += 8) {
            symc_v4df a, b;
            __builtin_memcpy(&a, src, sizeof a);
            __builtin_memcpy(&b, src + 4, sizeof b);
#if defined(__clang__)
            __builtin_nontemporal_store(a, (symc_v4df *)dst);
            __builtin_nontemporal_store(b, (symc_v4df *)(dst + 4));
#else
            __builtin_ia32_movntpd256(dst, a);
            __builtin_ia32_movntpd256(dst + 4, b);
#endif
        }
    }
#endif
    __builtin_memcpy(dst, src, (size_t)n * sizeof(double));
}

static void symc_unstage(double *stage)
{
    /* non-temporal stores are ordered by a fence before anyone may read the outputs */
#if defined(__SSE2__)
    __builtin_ia32_sfence();
#endif
    free(stage);
}

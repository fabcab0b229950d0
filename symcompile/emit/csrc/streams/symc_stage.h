static double *symc_stage(double *const *tbl, int m, double elements, int points, double **stbl)
{
    /* a stage of `points` values per output when the call's outputs are large and every output
       starts at the same place in its cache line (one shift of the groups then lines them all up);
       else 0, and the outputs are stored block by block */
    if (elements * m * sizeof(double) < SYMC_STREAM_BYTES) return 0;
    const uintptr_t place = (uintptr_t)tbl[0] & 63;
    for (int k = 0; k < m; ++k)
        if (((uintptr_t)tbl[k] & 63) != place || ((uintptr_t)tbl[k] & 7)) return 0;
    double *const stage = aligned_alloc(64, (size_t)m * points * sizeof(double));
    if (stage) for (int k = 0; k < m; ++k) stbl[k] = stage + (size_t)k * points;
    return stage;  /* 0 without memory: stored block by block */
}

static inline vd vpowi(vd x, int n)
{
    /* as symc_powi, lane-wise */
    vd result = VB(1.0), base = x;
    for (unsigned m = n < 0 ? -(unsigned)n : (unsigned)n; m; m >>= 1) {
        if (m & 1) result *= base;
        base *= base;
    }
    return n < 0 ? 1.0 / result : result;
}

static inline @real@ symc_powi(@real@ x, int n)
{
    /* x**n for a whole n by binary powering: log2(n) multiplies, no pow() */
    @real@ result = 1.0@f@, base = x;
    for (unsigned m = n < 0 ? -(unsigned)n : (unsigned)n; m; m >>= 1) {
        if (m & 1) result *= base;
        base *= base;
    }
    return n < 0 ? 1.0@f@ / result : result;
}

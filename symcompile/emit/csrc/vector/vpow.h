static inline vd vpow(vd x, @real@ y)
{
    /* as symc_pow, lane-wise: integer exponents by binary powering, others by pow().  The same
       products, less two: symc_pow's first, 1.0 * base, is base exactly, and its last squaring is
       never used (x^16: 4 multiplies, not 6) */
    if (y >= 1.0 && y <= 1024.0 && y == (@real@)(int)y) {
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
    for (int l = 0; l < SYMC_W; ++l) r[l] = pow@f@(x[l], y);
    return r;
}

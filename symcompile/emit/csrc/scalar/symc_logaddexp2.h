static inline double symc_logaddexp2(double x, double y)
{
    /* numpy.logaddexp2 (npy_logaddexp2): log2(2**x + 2**y) without overflow */
    const double log2e = 1.442695040888963407359924681001892137;
    if (x == y) return x + 1;
    const double tmp = x - y;
    if (tmp > 0) return x + log2e * log1p(exp2(-tmp));
    if (tmp <= 0) return y + log2e * log1p(exp2(tmp));
    return tmp;  /* NaN */
}

static inline @real@ symc_logaddexp2(@real@ x, @real@ y)
{
    /* numpy.logaddexp2 (npy_logaddexp2): log2(2**x + 2**y) without overflow */
    const @real@ log2e = 1.442695040888963407359924681001892137@f@;
    if (x == y) return x + 1;
    const @real@ tmp = x - y;
    if (tmp > 0) return x + log2e * log1p@f@(exp2@f@(-tmp));
    if (tmp <= 0) return y + log2e * log1p@f@(exp2@f@(tmp));
    return tmp;  /* NaN */
}

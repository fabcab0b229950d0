static inline @real@ symc_logaddexp(@real@ x, @real@ y)
{
    /* numpy.logaddexp (npy_logaddexp): log(exp(x) + exp(y)) without overflow */
    if (x == y) return x + 0.693147180559945309417232121458176568@f@;  /* infinities of one sign too */
    const @real@ tmp = x - y;
    if (tmp > 0) return x + log1p@f@(exp@f@(-tmp));
    if (tmp <= 0) return y + log1p@f@(exp@f@(tmp));
    return tmp;  /* NaN */
}

static inline double symc_logaddexp(double x, double y)
{
    /* numpy.logaddexp (npy_logaddexp): log(exp(x) + exp(y)) without overflow */
    if (x == y) return x + 0.693147180559945309417232121458176568;  /* infinities of one sign too */
    const double tmp = x - y;
    if (tmp > 0) return x + log1p(exp(-tmp));
    if (tmp <= 0) return y + log1p(exp(tmp));
    return tmp;  /* NaN */
}

static inline double symc_lgamma(double x)
{
    /* log|gamma(x)| as scipy.special.gammaln: lgamma_r (lgamma writes a global sign), and -inf at -inf */
    int sign;
    return x == -INFINITY ? x : lgamma_r(x, &sign);
}

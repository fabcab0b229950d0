static inline @real@ symc_lgamma(@real@ x)
{
    /* log|gamma(x)| as scipy.special.gammaln: lgamma_r (lgamma writes a global sign), and -inf at -inf */
    int sign;
    return x == -INFINITY ? x : lgamma@f@_r(x, &sign);
}

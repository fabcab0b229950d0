static inline @real@ symc_sign(@real@ x)
{
    /* numpy.sign: -1, 0, 1, and NaN for NaN */
    return x > 0 ? 1.0@f@ : (x < 0 ? -1.0@f@ : (x == 0 ? 0.0@f@ : x));
}

static inline double symc_sign(double x)
{
    /* numpy.sign: -1, 0, 1, and NaN for NaN */
    return x > 0 ? 1.0 : (x < 0 ? -1.0 : (x == 0 ? 0.0 : x));
}

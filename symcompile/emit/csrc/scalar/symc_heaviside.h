static inline @real@ symc_heaviside(@real@ x, @real@ h0)
{
    /* numpy.heaviside: 0 below zero, h0 at zero, 1 above, NaN for NaN */
    return x > 0 ? 1.0@f@ : (x < 0 ? 0.0@f@ : (x == 0 ? h0 : x));
}

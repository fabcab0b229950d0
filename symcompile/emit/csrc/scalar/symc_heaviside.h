static inline double symc_heaviside(double x, double h0)
{
    /* numpy.heaviside: 0 below zero, h0 at zero, 1 above, NaN for NaN */
    return x > 0 ? 1.0 : (x < 0 ? 0.0 : (x == 0 ? h0 : x));
}

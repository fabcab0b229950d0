static inline double symc_mod(double a, double b)
{
    /* numpy.mod (npy_remainder): fmod, moved onto the divisor's side; a zero remainder takes b's sign */
    double mod = fmod(a, b);
    if (!b) return mod;
    if (mod) {
        if ((b < 0) != (mod < 0)) mod += b;
    } else {
        mod = copysign(0.0, b);
    }
    return mod;
}

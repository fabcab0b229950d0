static inline @real@ symc_mod(@real@ a, @real@ b)
{
    /* numpy.mod (npy_remainder): fmod, moved onto the divisor's side; a zero remainder takes b's sign */
    @real@ mod = fmod@f@(a, b);
    if (!b) return mod;
    if (mod) {
        if ((b < 0) != (mod < 0)) mod += b;
    } else {
        mod = copysign@f@(0.0@f@, b);
    }
    return mod;
}

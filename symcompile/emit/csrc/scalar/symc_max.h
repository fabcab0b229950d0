static inline @real@ symc_max(@real@ a, @real@ b)
{
    /* NaN-propagating max (numpy.maximum semantics); fmax() would drop a NaN. */
    if (a != a || b != b) return a + b;
    return a > b ? a : b;
}

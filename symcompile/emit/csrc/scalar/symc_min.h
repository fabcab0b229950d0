static inline @real@ symc_min(@real@ a, @real@ b)
{
    if (a != a || b != b) return a + b;
    return a < b ? a : b;
}

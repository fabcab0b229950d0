static inline double symc_min(double a, double b)
{
    if (a != a || b != b) return a + b;
    return a < b ? a : b;
}

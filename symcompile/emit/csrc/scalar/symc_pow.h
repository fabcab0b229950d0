static inline double symc_pow(double x, double y)
{
    /* x**y; integer y in [1, 1024] by binary powering, which beats pow() several-fold */
    if (y >= 1.0 && y <= 1024.0 && y == (double)(int)y) {
        int n = (int)y;
        double result = 1.0, base = x;
        while (n) {
            if (n & 1) result *= base;
            base *= base;
            n >>= 1;
        }
        return result;
    }
    return pow(x, y);
}

static inline @real@ symc_pow(@real@ x, @real@ y)
{
    /* x**y; integer y in [1, 1024] by binary powering, which beats pow() several-fold */
    if (y >= 1.0 && y <= 1024.0 && y == (@real@)(int)y) {
        int n = (int)y;
        @real@ result = 1.0@f@, base = x;
        while (n) {
            if (n & 1) result *= base;
            base *= base;
            n >>= 1;
        }
        return result;
    }
    return pow@f@(x, y);
}

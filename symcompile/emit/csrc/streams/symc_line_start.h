static inline int64_t symc_line_start(int64_t ca, int64_t cb, int64_t at)
{
    /* the first column at or after ca whose element `at` (counted from a cache line's start) begins
       a cache line of doubles, but not beyond cb */
    const int64_t col = ca + (8 - at % 8) % 8;
    return col < cb ? col : cb;
}

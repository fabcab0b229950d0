static inline vd vfloor(vd x)
{
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = floor@f@(x[l]);
    return r;
}

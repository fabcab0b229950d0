static inline vd vceil(vd x)
{
    vd r;
    for (int l = 0; l < SYMC_W; ++l) r[l] = ceil@f@(x[l]);
    return r;
}

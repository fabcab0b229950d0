static inline vd vheaviside(vd x, vd h0)
{
    return vsel(vgt(x, VB(0.0)), VB(1.0), vsel(vlt(x, VB(0.0)), VB(0.0), vsel(veq(x, VB(0.0)), h0, x)));
}

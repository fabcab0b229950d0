static inline vd vsign(vd x)
{
    return vsel(vgt(x, VB(0.0)), VB(1.0), vsel(vlt(x, VB(0.0)), VB(-1.0@f@), vsel(veq(x, VB(0.0)), VB(0.0), x)));
}

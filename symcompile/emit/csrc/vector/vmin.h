static inline vd vmin(vd a, vd b)
{
    vm nan = vne(a, a) | vne(b, b);
    return vsel(nan, a + b, vsel(vlt(a, b), a, b));
}

static inline vd vmax(vd a, vd b)
{
    /* numpy.maximum semantics: a NaN in either operand is the result */
    vm nan = vne(a, a) | vne(b, b);
    return vsel(nan, a + b, vsel(vgt(a, b), a, b));
}

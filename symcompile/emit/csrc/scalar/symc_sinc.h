static inline @real@ symc_sinc(@real@ x)
{
    /* SymPy's sinc(x) as lambdify evaluates it, numpy.sinc(x/pi): y = pi*(x/pi), sin(y)/y, and at y == 0
       numpy's eps in place of y (so 1) */
    const @real@ pi = 3.14159265358979323846@f@;
    @real@ y = pi * (x / pi);
    y = y != 0.0@f@ ? y : 2.220446049250313e-16@f@;
    return sin@f@(y) / y;
}

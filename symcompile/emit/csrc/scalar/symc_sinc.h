static inline double symc_sinc(double x)
{
    /* SymPy's sinc(x) as lambdify evaluates it, numpy.sinc(x/pi): y = pi*(x/pi), sin(y)/y, and at y == 0
       numpy's eps in place of y (so 1) */
    const double pi = 3.14159265358979323846;
    double y = pi * (x / pi);
    y = y != 0.0 ? y : 2.220446049250313e-16;
    return sin(y) / y;
}

static double symc_digamma(double x)
{
    /* psi(x) = d log gamma(x)/dx: reflection below 0.5, recurrence up to x >= 6, then the
       asymptotic series (relative error ~1e-15 away from the poles at 0, -1, -2, ...) */
    if (x != x || x == -INFINITY) return NAN;
    if (x == INFINITY) return x;
    double shift = 0.0;
    if (x <= 0.0 && x == floor(x)) return NAN;  /* a pole */
    if (x < 0.5) {
        const double pi = 3.14159265358979323846;
        return symc_digamma(1.0 - x) - pi / tan(pi * x);
    }
    while (x < 6.0) {
        shift -= 1.0 / x;
        x += 1.0;
    }
    const double r = 1.0 / x, r2 = r * r;
    const double series = r2 * (1.0 / 12 - r2 * (1.0 / 120 - r2 * (1.0 / 252 - r2 * (1.0 / 240
                          - r2 * (1.0 / 132 - r2 * (691.0 / 32760 - r2 / 12.0))))));
    return shift + log(x) - 0.5 * r - series;
}

static inline double symc_sinsign(double p)
{
    /* the sign of sin(p), exactly (symcompile/functions.py): p - k*pi with pi in four parts */
    if (!(fabs(p) < 3.2e6)) return p != p ? p : (double)((sin(p) > 0) - (sin(p) < 0));
    const double k = nearbyint(p * 0.31830988618379067154);
    const double r = (((p - k * 3.14159265346825122834) - k * 1.21542010126079319532e-10)
                      - k * 4.04453249742233291160e-21) - k * 1.69568553207377991399e-31;
    const double s = (double)((r > 0) - (r < 0));
    return ((int64_t)k & 1) ? -s : s;
}

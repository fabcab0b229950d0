static inline vd vabs(vd x)
{
    const vm sign = (vm){0} + @sign@;  /* the sign bit: VB(-0.0) would be +0.0 */
    return (vd)((vm)x & ~sign);  /* cleared, as fabs */
}

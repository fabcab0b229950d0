static inline vd vsinsign(vd p)
{
    /* as symc_sinsign, on whole vectors: adding 1.5*2^52 rounds p/pi to the nearest integer k (below
       2^51), whose parity is then the sum's last bit; far lanes take sin()'s sign */
    const vd t = p * 0.31830988618379067154 + 6755399441055744.0;
    const vd k = t - 6755399441055744.0;
    const vd r = (((p - k * 3.14159265346825122834) - k * 1.21542010126079319532e-10)
                  - k * 4.04453249742233291160e-21) - k * 1.69568553207377991399e-31;
    const vm odd = (vm){0} - ((vm)t & 1);  /* the last bit as a whole-lane mask */
    const vd s = vsel(vgt(r, VB(0.0)), VB(1.0), vsel(vlt(r, VB(0.0)), VB(-1.0), VB(0.0)));
    vd sign = vsel(odd, -s, s);
    const vm far = ~vlt(vabs(p), VB(3.2e6));
    if (vany(far)) {
        const vd sine = vsin(p);
        sign = vsel(far, vsel(vgt(sine, VB(0.0)), VB(1.0), vsel(vlt(sine, VB(0.0)), VB(-1.0), p)), sign);
    }
    return sign;
}

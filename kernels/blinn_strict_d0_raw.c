/* symcompile kernel blinn_strict_d0_raw — generated from the sympy front end, do not edit.
 * front end 7f59386651e65347; regenerate with `python build.py`.
 * model=blinn selftest=strict depth=0 assembly=raw */
#include <math.h>
#include <stdint.h>

static inline double symc_max(double a, double b)
{
    /* NaN-propagating max (numpy.maximum semantics); fmax() would drop a NaN. */
    if (a != a || b != b) return a + b;
    return a > b ? a : b;
}

static inline double symc_min(double a, double b)
{
    if (a != a || b != b) return a + b;
    return a < b ? a : b;
}

static inline double symc_pow(double x, double y)
{
    /* x**y; integer y in [1, 1024] by binary powering, which beats pow() several-fold */
    if (y >= 1.0 && y <= 1024.0 && y == (double)(int)y) {
        int n = (int)y;
        double result = 1.0, base = x;
        while (n) {
            if (n & 1) result *= base;
            base *= base;
            n >>= 1;
        }
        return result;
    }
    return pow(x, y);
}

const char *symc_param_names(void) { return "R e R2 Cb_x Cb_y Cb_z b_on floor_on L0_x L0_y L0_z L0_r L0_g L0_b L0_on L1_x L1_y L1_z L1_r L1_g L1_b L1_on ambient_r ambient_g ambient_b matA_r matA_g matA_b matB_r matB_g matB_b ka kd ks shin krA krB krf alpha eps magnify cx cy"; }
const char *symc_variant(void) { return "blinn_strict_d0_raw"; }

void symc_render(const double *params, int64_t width, int64_t height, int64_t row0, int64_t row1,
                 double *radiance, uint8_t *pcode, uint8_t *rcode, double *tvals)
{
    const double R = params[0];
    const double e = params[1];
    const double R2 = params[2];
    const double Cb_x = params[3];
    const double Cb_y = params[4];
    const double Cb_z = params[5];
    const int b_on = params[6] != 0.0;
    const int floor_on = params[7] != 0.0;
    const double L0_x = params[8];
    const double L0_y = params[9];
    const double L0_z = params[10];
    const double L0_r = params[11];
    const double L0_g = params[12];
    const double L0_b = params[13];
    const int L0_on = params[14] != 0.0;
    const double L1_x = params[15];
    const double L1_y = params[16];
    const double L1_z = params[17];
    const double L1_r = params[18];
    const double L1_g = params[19];
    const double L1_b = params[20];
    const int L1_on = params[21] != 0.0;
    const double ambient_r = params[22];
    const double ambient_g = params[23];
    const double ambient_b = params[24];
    const double matA_r = params[25];
    const double matA_g = params[26];
    const double matA_b = params[27];
    const double matB_r = params[28];
    const double matB_g = params[29];
    const double matB_b = params[30];
    const double ka = params[31];
    const double kd = params[32];
    const double ks = params[33];
    const double shin = params[34];
    const double krA = params[35];
    const double krB = params[36];
    const double krf = params[37];
    const double alpha = params[38];
    const double eps = params[39];
    const double magnify = params[40];
    const double cx = params[41];
    const double cy = params[42];
    const double W = (double)width;
    const double H = (double)height;
    /* per image */
    const double cs0 = R*R;
    const double cs1 = e*e;
    const double cs2 = -cs1;
    const double cs3 = -cs0 - cs2;
    const double view_half = (5.0/4.0)*R*e*magnify/sqrt(cs3);
    const double view_s = 2*view_half/symc_min(H, W);
    const double p_A_b = cs2;
    const double p_A_c = cs3;
    const double p_B_oc_x = -Cb_x;
    const double p_B_oc_y = -Cb_y;
    const double cs5 = -e;
    const double p_B_oc_z = -Cb_z - cs5;
    const double cs6 = -R2*R2;
    const double p_B_c = cs6 + p_B_oc_x*p_B_oc_x + p_B_oc_y*p_B_oc_y + p_B_oc_z*p_B_oc_z;
    const int cs7 = !floor_on;
    for (int64_t row = row0; row < row1; ++row) {
        const double j = (double)row;
        /* per row */
        const double y = cy - view_s*(-1.0/2.0*H + j + 1.0/2.0);
        for (int64_t col = 0; col < width; ++col) {
            const double i = (double)col;
            const int64_t k = (row - row0) * width + col;
            const double x = cx + view_s*(-1.0/2.0*W + i + 1.0/2.0);
            const double cs4 = cs1 + x*x + y*y;
            const double p_A_a = cs4;
            const double p_A_disc = -p_A_a*p_A_c + p_A_b*p_A_b;
            const double p_A_sqrt = sqrt(p_A_disc);
            const double p_A_near = (-p_A_b - p_A_sqrt)/p_A_a;
            const int p_A_ok = p_A_disc >= 0 && p_A_near > 0;
            const double p_B_a = cs4;
            const double p_B_b = -e*p_B_oc_z + p_B_oc_x*x + p_B_oc_y*y;
            const double p_B_disc = -p_B_a*p_B_c + p_B_b*p_B_b;
            const double p_B_sqrt = sqrt(p_B_disc);
            const double p_B_near = (-p_B_b - p_B_sqrt)/p_B_a;
            const int p_B_ok = b_on && p_B_disc >= 0 && p_B_near > 0;
            const int cs8 = !p_B_ok;
            const int p_selA = p_A_ok && (cs7 || p_A_near <= 1) && (cs8 || p_A_near <= p_B_near);
            const int cs9 = !p_A_ok;
            const int p_selB = p_B_ok && (cs7 || p_B_near <= 1) && (cs9 || p_B_near < p_A_near);
            const int p_selF = floor_on && (cs8 || 1 < p_B_near) && (cs9 || 1 < p_A_near);
            const double cs10 = (p_selF ? 1 : 0);
            const double cs11 = (p_selA ? 1 : 0);
            const double cs12 = (p_selB ? 1 : 0);
            const double p_t = cs10 + cs11*p_A_near + cs12*p_B_near;
            const int p_hit = p_selA || p_selB || p_selF;
            const double p_P_x = p_t*x;
            const double p_P_y = p_t*y;
            const double p_P_z = -cs5 - e*p_t;
            const double cs13 = cs11/R;
            const double cs14 = -p_P_x;
            const double cs15 = -Cb_x - cs14;
            const double cs16 = cs12/R2;
            const double p_N_x = cs13*p_P_x + cs15*cs16;
            const double cs17 = -p_P_y;
            const double cs18 = -Cb_y - cs17;
            const double p_N_y = cs13*p_P_y + cs16*cs18;
            const double cs19 = -p_P_z;
            const double cs20 = -Cb_z - cs19;
            const double p_N_z = cs10 + cs13*p_P_z + cs16*cs20;
            const double p_toE_x = cs14;
            const double p_toE_y = cs17;
            const double p_toE_z = cs19 + e;
            const double p_En = sqrt(p_toE_x*p_toE_x + p_toE_y*p_toE_y + p_toE_z*p_toE_z);
            const double cs21 = 1.0/(p_En);
            const double p_v_x = cs21*p_toE_x;
            const double p_v_y = cs21*p_toE_y;
            const double p_v_z = cs21*p_toE_z;
            const double p_chk = cs10*sin(M_PI*p_P_x)*sin(M_PI*p_P_y);
            const int p_pos = p_chk >= 0;
            const double cs22 = cs10*((17.0/20.0)*(p_pos ? 1 : 0) + (3.0/20.0)*(!p_pos ? 1 : 0));
            const double cs23 = cs22*(1 - alpha);
            const double p_rho_r = cs11*matA_r + cs12*matB_r + cs23;
            const double p_rho_g = cs11*matA_g + cs12*matB_g + cs23;
            const double p_rho_b = cs11*matA_b + cs12*matB_b + cs22;
            const int p_testA = p_selB || p_selF;
            const int p_testB = b_on && (p_selA || p_selF);
            const double p_L0_w_x = L0_x + cs14;
            const double p_L0_w_y = L0_y + cs17;
            const double p_L0_w_z = L0_z + cs19;
            const double cs24 = p_L0_w_x*p_L0_w_x + p_L0_w_y*p_L0_w_y + p_L0_w_z*p_L0_w_z;
            const double p_L0_a2 = cs24;
            const double p_L0_A_b2 = p_L0_w_x*p_P_x + p_L0_w_y*p_P_y + p_L0_w_z*p_P_z;
            const double cs25 = -cs0 + p_P_x*p_P_x + p_P_y*p_P_y + p_P_z*p_P_z;
            const double p_L0_A_c2 = cs25;
            const double p_L0_A_disc = p_L0_A_b2*p_L0_A_b2 - p_L0_A_c2*p_L0_a2;
            const int p_L0_A_blocked = p_L0_A_disc >= 0 && p_L0_A_b2 + p_L0_a2 > 0 && p_L0_A_b2 < 0;
            const double p_L0_B_q_x = cs15;
            const double p_L0_B_q_y = cs18;
            const double p_L0_B_q_z = cs20;
            const double p_L0_B_b2 = p_L0_B_q_x*p_L0_w_x + p_L0_B_q_y*p_L0_w_y + p_L0_B_q_z*p_L0_w_z;
            const double p_L0_B_c2 = cs6 + p_L0_B_q_x*p_L0_B_q_x + p_L0_B_q_y*p_L0_B_q_y + p_L0_B_q_z*p_L0_B_q_z;
            const double p_L0_B_disc = p_L0_B_b2*p_L0_B_b2 - p_L0_B_c2*p_L0_a2;
            const int p_L0_B_blocked = p_L0_B_disc >= 0 && p_L0_B_b2 + p_L0_a2 > 0 && p_L0_B_b2 < 0;
            const int p_L0_lit = L0_on && !(p_L0_A_blocked && p_testA) && !(p_L0_B_blocked && p_testB);
            const double p_L1_w_x = L1_x + cs14;
            const double p_L1_w_y = L1_y + cs17;
            const double p_L1_w_z = L1_z + cs19;
            const double cs26 = p_L1_w_x*p_L1_w_x + p_L1_w_y*p_L1_w_y + p_L1_w_z*p_L1_w_z;
            const double p_L1_a2 = cs26;
            const double p_L1_A_b2 = p_L1_w_x*p_P_x + p_L1_w_y*p_P_y + p_L1_w_z*p_P_z;
            const double p_L1_A_c2 = cs25;
            const double p_L1_A_disc = p_L1_A_b2*p_L1_A_b2 - p_L1_A_c2*p_L1_a2;
            const int p_L1_A_blocked = p_L1_A_disc >= 0 && p_L1_A_b2 + p_L1_a2 > 0 && p_L1_A_b2 < 0;
            const double p_L1_B_q_x = cs15;
            const double p_L1_B_q_y = cs18;
            const double p_L1_B_q_z = cs20;
            const double p_L1_B_b2 = p_L1_B_q_x*p_L1_w_x + p_L1_B_q_y*p_L1_w_y + p_L1_B_q_z*p_L1_w_z;
            const double p_L1_B_c2 = cs6 + p_L1_B_q_x*p_L1_B_q_x + p_L1_B_q_y*p_L1_B_q_y + p_L1_B_q_z*p_L1_B_q_z;
            const double p_L1_B_disc = p_L1_B_b2*p_L1_B_b2 - p_L1_B_c2*p_L1_a2;
            const int p_L1_B_blocked = p_L1_B_disc >= 0 && p_L1_B_b2 + p_L1_a2 > 0 && p_L1_B_b2 < 0;
            const int p_L1_lit = L1_on && !(p_L1_A_blocked && p_testA) && !(p_L1_B_blocked && p_testB);
            const double p_L0_wn = sqrt(cs24);
            const double cs27 = 1.0/(p_L0_wn);
            const double p_L0_what_x = cs27*p_L0_w_x;
            const double p_L0_what_y = cs27*p_L0_w_y;
            const double p_L0_what_z = cs27*p_L0_w_z;
            const double p_L0_mu = p_L0_what_x*p_N_x + p_L0_what_y*p_N_y + p_L0_what_z*p_N_z;
            const double p_L0_h_x = p_L0_what_x + p_v_x;
            const double p_L0_h_y = p_L0_what_y + p_v_y;
            const double p_L0_h_z = p_L0_what_z + p_v_z;
            const double p_L0_hn = sqrt(p_L0_h_x*p_L0_h_x + p_L0_h_y*p_L0_h_y + p_L0_h_z*p_L0_h_z);
            const double p_L0_cspec = (p_L0_h_x*p_N_x + p_L0_h_y*p_N_y + p_L0_h_z*p_N_z)/p_L0_hn;
            const double p_L0_spec = (p_L0_lit && p_L0_cspec > 0 ? 1 : 0)*symc_pow(symc_max(0, p_L0_cspec), shin);
            const double p_L0_diff = symc_max(0, p_L0_mu);
            const double p_L1_wn = sqrt(cs26);
            const double cs28 = 1.0/(p_L1_wn);
            const double p_L1_what_x = cs28*p_L1_w_x;
            const double p_L1_what_y = cs28*p_L1_w_y;
            const double p_L1_what_z = cs28*p_L1_w_z;
            const double p_L1_mu = p_L1_what_x*p_N_x + p_L1_what_y*p_N_y + p_L1_what_z*p_N_z;
            const double p_L1_h_x = p_L1_what_x + p_v_x;
            const double p_L1_h_y = p_L1_what_y + p_v_y;
            const double p_L1_h_z = p_L1_what_z + p_v_z;
            const double p_L1_hn = sqrt(p_L1_h_x*p_L1_h_x + p_L1_h_y*p_L1_h_y + p_L1_h_z*p_L1_h_z);
            const double p_L1_cspec = (p_L1_h_x*p_N_x + p_L1_h_y*p_N_y + p_L1_h_z*p_N_z)/p_L1_hn;
            const double p_L1_spec = (p_L1_lit && p_L1_cspec > 0 ? 1 : 0)*symc_pow(symc_max(0, p_L1_cspec), shin);
            const double p_L1_diff = symc_max(0, p_L1_mu);
            const double cs29 = (p_L0_lit ? 1 : 0);
            const double cs30 = ks*p_L0_spec;
            const double cs31 = kd*p_rho_r;
            const double cs32 = (p_L1_lit ? 1 : 0);
            const double cs33 = ks*p_L1_spec;
            const double p_rgb_r = L0_r*cs29*(cs30 + cs31*p_L0_diff) + L1_r*cs32*(cs31*p_L1_diff + cs33) + ambient_r*ka;
            const double cs34 = kd*p_rho_g;
            const double p_rgb_g = L0_g*cs29*(cs30 + cs34*p_L0_diff) + L1_g*cs32*(cs33 + cs34*p_L1_diff) + ambient_g*ka;
            const double cs35 = kd*p_rho_b;
            const double p_rgb_b = L0_b*cs29*(cs30 + cs35*p_L0_diff) + L1_b*cs32*(cs33 + cs35*p_L1_diff) + ambient_b*ka;
            const double cs36 = (p_hit ? 1 : 0);
            const double out_r = cs36*p_rgb_r;
            const double out_g = cs36*p_rgb_g;
            const double out_b = cs36*p_rgb_b;
            const double p_code = 4*(p_L0_lit && p_hit ? 1 : 0) + 8*(p_L1_lit && p_hit ? 1 : 0) + 16*(p_pos && p_selF ? 1 : 0) + (p_selA ? 1 : (p_selB ? 2 : (p_selF ? 3 : 0)));
            radiance[3 * k + 0] = out_r;
            radiance[3 * k + 1] = out_g;
            radiance[3 * k + 2] = out_b;
            pcode[k] = (uint8_t)(p_code);
            rcode[k] = (uint8_t)(0);
            tvals[2 * k] = p_t;
            tvals[2 * k + 1] = 0;
        }
    }
}

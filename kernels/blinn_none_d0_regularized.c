/* symcompile kernel blinn_none_d0_regularized — generated from the sympy front end, do not edit.
 * front end 7f59386651e65347; regenerate with `python build.py`.
 * model=blinn selftest=none depth=0 assembly=regularized */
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
const char *symc_variant(void) { return "blinn_none_d0_regularized"; }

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
    const double cs10 = 1.0/(R);
    const double cs11 = 1.0/(R2);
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
            const double p_A_sqrt = sqrt(symc_max(0, p_A_disc));
            const double p_A_near = (-p_A_b - p_A_sqrt)/p_A_a;
            const int p_A_ok = p_A_disc >= 0 && p_A_near > 0;
            const double p_B_a = cs4;
            const double p_B_b = -e*p_B_oc_z + p_B_oc_x*x + p_B_oc_y*y;
            const double p_B_disc = -p_B_a*p_B_c + p_B_b*p_B_b;
            const double p_B_sqrt = sqrt(symc_max(0, p_B_disc));
            const double p_B_near = (-p_B_b - p_B_sqrt)/p_B_a;
            const int p_B_ok = b_on && p_B_disc >= 0 && p_B_near > 0;
            const int cs8 = !p_B_ok;
            const int p_selA = p_A_ok && (cs7 || p_A_near <= 1) && (cs8 || p_A_near <= p_B_near);
            const int cs9 = !p_A_ok;
            const int p_selB = p_B_ok && (cs7 || p_B_near <= 1) && (cs9 || p_B_near < p_A_near);
            const int p_selF = floor_on && (cs8 || 1 < p_B_near) && (cs9 || 1 < p_A_near);
            const double p_t = (p_selA ? p_A_near : (p_selB ? p_B_near : (p_selF ? 1 : 0)));
            const int p_hit = p_selA || p_selB || p_selF;
            const double p_P_x = p_t*x;
            const double p_P_y = p_t*y;
            const double p_P_z = -cs5 - e*p_t;
            const double cs12 = -p_P_x;
            const double cs13 = -Cb_x - cs12;
            const double p_N_x = (p_selA ? cs10*p_P_x : (p_selB ? cs11*cs13 : 0));
            const double cs14 = -p_P_y;
            const double cs15 = -Cb_y - cs14;
            const double p_N_y = (p_selA ? cs10*p_P_y : (p_selB ? cs11*cs15 : 0));
            const double cs16 = -p_P_z;
            const double cs17 = -Cb_z - cs16;
            const double p_N_z = (p_selA ? cs10*p_P_z : (p_selB ? cs11*cs17 : (p_selF ? 1 : 0)));
            const double p_toE_x = cs12;
            const double p_toE_y = cs14;
            const double p_toE_z = cs16 + e;
            const double p_En = sqrt(p_toE_x*p_toE_x + p_toE_y*p_toE_y + p_toE_z*p_toE_z);
            const double cs18 = 1.0/(p_En);
            const double p_v_x = cs18*p_toE_x;
            const double p_v_y = cs18*p_toE_y;
            const double p_v_z = cs18*p_toE_z;
            const double p_chk = (p_selF ? sin(M_PI*p_P_x)*sin(M_PI*p_P_y) : 0);
            const int p_pos = p_chk >= 0;
            const double cs19 = (p_pos ? 17.0/20.0 : (!p_pos ? 3.0/20.0 : 0));
            const double cs20 = cs19*(1 - alpha);
            const double p_rho_r = (p_selA ? matA_r : (p_selB ? matB_r : (p_selF ? cs20 : 0)));
            const double p_rho_g = (p_selA ? matA_g : (p_selB ? matB_g : (p_selF ? cs20 : 0)));
            const double p_rho_b = (p_selA ? matA_b : (p_selB ? matB_b : (p_selF ? cs19 : 0)));
            const int p_testA = p_selB || p_selF;
            const int p_testB = b_on && (p_selA || p_selF);
            const double p_L0_w_x = L0_x + cs12;
            const double p_L0_w_y = L0_y + cs14;
            const double p_L0_w_z = L0_z + cs16;
            const double cs21 = p_L0_w_x*p_L0_w_x + p_L0_w_y*p_L0_w_y + p_L0_w_z*p_L0_w_z;
            const double p_L0_a2 = cs21;
            const double p_L0_A_b2 = p_L0_w_x*p_P_x + p_L0_w_y*p_P_y + p_L0_w_z*p_P_z;
            const double cs22 = -cs0 + p_P_x*p_P_x + p_P_y*p_P_y + p_P_z*p_P_z;
            const double p_L0_A_c2 = cs22;
            const double p_L0_A_disc = p_L0_A_b2*p_L0_A_b2 - p_L0_A_c2*p_L0_a2;
            const int p_L0_A_blocked = p_L0_A_disc >= 0 && p_L0_A_b2 + p_L0_a2 > 0 && p_L0_A_b2 < 0;
            const double p_L0_B_q_x = cs13;
            const double p_L0_B_q_y = cs15;
            const double p_L0_B_q_z = cs17;
            const double p_L0_B_b2 = p_L0_B_q_x*p_L0_w_x + p_L0_B_q_y*p_L0_w_y + p_L0_B_q_z*p_L0_w_z;
            const double p_L0_B_c2 = cs6 + p_L0_B_q_x*p_L0_B_q_x + p_L0_B_q_y*p_L0_B_q_y + p_L0_B_q_z*p_L0_B_q_z;
            const double p_L0_B_disc = p_L0_B_b2*p_L0_B_b2 - p_L0_B_c2*p_L0_a2;
            const int p_L0_B_blocked = p_L0_B_disc >= 0 && p_L0_B_b2 + p_L0_a2 > 0 && p_L0_B_b2 < 0;
            const int p_L0_lit = L0_on && !(p_L0_A_blocked && p_testA) && !(p_L0_B_blocked && p_testB);
            const double p_L1_w_x = L1_x + cs12;
            const double p_L1_w_y = L1_y + cs14;
            const double p_L1_w_z = L1_z + cs16;
            const double cs23 = p_L1_w_x*p_L1_w_x + p_L1_w_y*p_L1_w_y + p_L1_w_z*p_L1_w_z;
            const double p_L1_a2 = cs23;
            const double p_L1_A_b2 = p_L1_w_x*p_P_x + p_L1_w_y*p_P_y + p_L1_w_z*p_P_z;
            const double p_L1_A_c2 = cs22;
            const double p_L1_A_disc = p_L1_A_b2*p_L1_A_b2 - p_L1_A_c2*p_L1_a2;
            const int p_L1_A_blocked = p_L1_A_disc >= 0 && p_L1_A_b2 + p_L1_a2 > 0 && p_L1_A_b2 < 0;
            const double p_L1_B_q_x = cs13;
            const double p_L1_B_q_y = cs15;
            const double p_L1_B_q_z = cs17;
            const double p_L1_B_b2 = p_L1_B_q_x*p_L1_w_x + p_L1_B_q_y*p_L1_w_y + p_L1_B_q_z*p_L1_w_z;
            const double p_L1_B_c2 = cs6 + p_L1_B_q_x*p_L1_B_q_x + p_L1_B_q_y*p_L1_B_q_y + p_L1_B_q_z*p_L1_B_q_z;
            const double p_L1_B_disc = p_L1_B_b2*p_L1_B_b2 - p_L1_B_c2*p_L1_a2;
            const int p_L1_B_blocked = p_L1_B_disc >= 0 && p_L1_B_b2 + p_L1_a2 > 0 && p_L1_B_b2 < 0;
            const int p_L1_lit = L1_on && !(p_L1_A_blocked && p_testA) && !(p_L1_B_blocked && p_testB);
            const double p_L0_wn = sqrt(cs21);
            const double cs24 = 1.0/(p_L0_wn);
            const double p_L0_what_x = cs24*p_L0_w_x;
            const double p_L0_what_y = cs24*p_L0_w_y;
            const double p_L0_what_z = cs24*p_L0_w_z;
            const double p_L0_mu = p_L0_what_x*p_N_x + p_L0_what_y*p_N_y + p_L0_what_z*p_N_z;
            const double p_L0_h_x = p_L0_what_x + p_v_x;
            const double p_L0_h_y = p_L0_what_y + p_v_y;
            const double p_L0_h_z = p_L0_what_z + p_v_z;
            const double p_L0_hn = sqrt(p_L0_h_x*p_L0_h_x + p_L0_h_y*p_L0_h_y + p_L0_h_z*p_L0_h_z);
            const double p_L0_cspec = (p_L0_h_x*p_N_x + p_L0_h_y*p_N_y + p_L0_h_z*p_N_z)/p_L0_hn;
            const double p_L0_spec = (p_L0_lit && p_L0_cspec > 0 ? symc_pow(symc_max(0, p_L0_cspec), shin) : 0);
            const double p_L0_diff = symc_max(0, p_L0_mu);
            const double p_L1_wn = sqrt(cs23);
            const double cs25 = 1.0/(p_L1_wn);
            const double p_L1_what_x = cs25*p_L1_w_x;
            const double p_L1_what_y = cs25*p_L1_w_y;
            const double p_L1_what_z = cs25*p_L1_w_z;
            const double p_L1_mu = p_L1_what_x*p_N_x + p_L1_what_y*p_N_y + p_L1_what_z*p_N_z;
            const double p_L1_h_x = p_L1_what_x + p_v_x;
            const double p_L1_h_y = p_L1_what_y + p_v_y;
            const double p_L1_h_z = p_L1_what_z + p_v_z;
            const double p_L1_hn = sqrt(p_L1_h_x*p_L1_h_x + p_L1_h_y*p_L1_h_y + p_L1_h_z*p_L1_h_z);
            const double p_L1_cspec = (p_L1_h_x*p_N_x + p_L1_h_y*p_N_y + p_L1_h_z*p_N_z)/p_L1_hn;
            const double p_L1_spec = (p_L1_lit && p_L1_cspec > 0 ? symc_pow(symc_max(0, p_L1_cspec), shin) : 0);
            const double p_L1_diff = symc_max(0, p_L1_mu);
            const double cs26 = ks*p_L0_spec;
            const double cs27 = kd*p_rho_r;
            const double cs28 = ks*p_L1_spec;
            const double p_rgb_r = ambient_r*ka + (p_L0_lit ? L0_r*(cs26 + cs27*p_L0_diff) : 0) + (p_L1_lit ? L1_r*(cs27*p_L1_diff + cs28) : 0);
            const double cs29 = kd*p_rho_g;
            const double p_rgb_g = ambient_g*ka + (p_L0_lit ? L0_g*(cs26 + cs29*p_L0_diff) : 0) + (p_L1_lit ? L1_g*(cs28 + cs29*p_L1_diff) : 0);
            const double cs30 = kd*p_rho_b;
            const double p_rgb_b = ambient_b*ka + (p_L0_lit ? L0_b*(cs26 + cs30*p_L0_diff) : 0) + (p_L1_lit ? L1_b*(cs28 + cs30*p_L1_diff) : 0);
            const double out_r = (p_hit ? p_rgb_r : 0);
            const double out_g = (p_hit ? p_rgb_g : 0);
            const double out_b = (p_hit ? p_rgb_b : 0);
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

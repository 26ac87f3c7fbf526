/* huauv.fluid's water motion at eight points at once, each point a lane of a vector (GCC's
   vector extensions): hydro_wide.h's kernels written on whole lanes, the same operations in
   the same order in every lane and no fused multiply-add, so each point gets the bits it
   gets alone (tests/test_sea.py). Two components are worked out side by side (their chains
   of dependent operations, the reductions and the polynomials, overlap) and added to the
   fifteen sums in turn, the sums held in registers across the components. Included once, by
   hydro_env.c; internal to the plugin. */

#ifndef HUAUV_HYDRO_LANES_H
#define HUAUV_HYDRO_LANES_H

#include "hydro_wide.h"

enum { HYDRO_LANES = 8 };
typedef double hl_vd __attribute__((vector_size(8 * HYDRO_LANES)));
typedef long long hl_vl __attribute__((vector_size(8 * HYDRO_LANES)));

/* m's lanes of a, the others of b */
#define HL_SEL(m, a, b) ((hl_vd)(((hl_vl)(a) & (m)) | ((hl_vl)(b) & ~(m))))

/* hydro_sincos on every lane (a lane beyond HYDRO_PHASE_FAR counts as 0); far: those lanes,
   for libm's after */
HYDRO_INLINE void hl_sincos(const hl_vd* px, hl_vd* s, hl_vd* c, hl_vl* far) {
  const double invpio2 = 6.36619772367581382433e-01, shift = 0x1.8p52;
  const double pio2_1 = 1.57079632673412561417e+00, pio2_2 = 6.07710050630396597660e-11;
  const double pio2_2t = 2.02226624879595063154e-21;
  const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
               S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
               S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
               C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
               C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const hl_vl absmask = (hl_vl){} + 0x7fffffffffffffffLL;
  hl_vd x = *px, ax = (hl_vd)((hl_vl)x & absmask), zero = (hl_vd){};
  hl_vl inside = ax < HYDRO_PHASE_FAR;
  *far = ~inside;
  hl_vd v = HL_SEL(inside, x, zero);
  hl_vd tn = v * invpio2 + shift, fn = tn - shift;
  hl_vd r = ((v - fn * pio2_1) - fn * pio2_2) - fn * pio2_2t;
  hl_vd z = r * r;
  hl_vd sr = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
  hl_vd cr = 1.0 - (0.5 * z - z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
  hl_vl q = (hl_vl)tn & 3;
  hl_vl odd = (q & 1) != 0;
  hl_vd sv = HL_SEL(odd, cr, sr) + 0.0, cv = HL_SEL(odd, sr, cr) + 0.0;
  *s = HL_SEL((q & 2) != 0, -sv, sv);
  *c = HL_SEL(((q + 1) & 2) != 0, -cv, cv);
}

/* hydro_exp on every lane, into y */
HYDRO_INLINE void hl_exp(const hl_vd* px, hl_vd* y) {
  const double invln2 = 1.44269504088896338700e+00, shift = 0x1.8p52;
  const double ln2hi = 6.93147180369123816490e-01, ln2lo = 1.90821492927058770002e-10;
  const double P1 = 1.66666666666666019037e-01, P2 = -2.77777777770155933842e-03,
               P3 = 6.61375632143793436117e-05, P4 = -1.65339022054652515390e-06,
               P5 = 4.13813679705723846039e-08;
  hl_vd x = *px, lo700 = (hl_vd){} - 700.0, hi700 = (hl_vd){} + 700.0;
  hl_vd v = HL_SEL(x < -700.0, lo700, HL_SEL(x > 700.0, hi700, x));
  hl_vd tk = v * invln2 + shift, k = tk - shift;
  hl_vd hi = v - k * ln2hi, lo = k * ln2lo, r = hi - lo;
  hl_vd t = r * r;
  hl_vd c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
  hl_vd e = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
  uint64_t base;
  memcpy(&base, &shift, sizeof(base));
  hl_vl scale = ((hl_vl)tk - (long long)base + 1023) << 52; /* 2^k: k + 1023 > 0 */
  *y = e * (hl_vd)scale;
}

/* component i's sin, cos and orbital speed a omega e^{k z'} at every lane (hydro_phase,
   hydro_sincos with libm's beyond its range, hydro_exp, hydro_motion_share's sp) */
HYDRO_INLINE void hl_component(const hydro_waves* restrict w, int i, const hl_vd* x,
                               const hl_vd* y, const hl_vd* depth, double t, hl_vd* sn,
                               hl_vd* cs, hl_vd* sp) {
  double k = w->k[i];
  hl_vd psi = k * (*x * w->dx[i] + *y * w->dy[i]) - w->omega[i] * t + w->phase[i], kd, decay;
  hl_vl far;
  hl_sincos(&psi, sn, cs, &far);
  int any = 0;
  for (int j = 0; j < HYDRO_LANES; j++) any |= far[j] != 0;
  for (int j = 0; any && j < HYDRO_LANES; j++) {
    if (far[j]) (*sn)[j] = sin(psi[j]), (*cs)[j] = cos(psi[j]);
  }
  kd = k * *depth;
  hl_exp(&kd, &decay);
  *sp = w->amp[i] * w->omega[i] * decay;
}

/* component i's share (hydro_motion_share, lane by lane) added to the sums s[0..15) */
HYDRO_INLINE void hl_add(const hydro_waves* restrict w, int i, int acc, const hl_vd* psn,
                         const hl_vd* pcs, const hl_vd* psp, hl_vd* s) {
  double k = w->k[i], dx = w->dx[i], dy = w->dy[i], om = w->omega[i];
  hl_vd sn = *psn, cs = *pcs, sp = *psp;
  s[0] += sp * cs * dx;
  s[1] += sp * cs * dy;
  s[2] += sp * sn;
  if (!acc) return;
  hl_vd ac = sp * om;
  s[3] += ac * sn * dx;
  s[4] += ac * sn * dy;
  s[5] += -(ac * cs);
  hl_vd f0 = cs * dx, f1 = cs * dy, d0 = -sn * dx, d1 = -sn * dy;
  hl_vd kx = sp * k * dx, ky = sp * k * dy, kz = sp * k;
  s[6] += kx * d0, s[7] += ky * d0, s[8] += kz * f0;
  s[9] += kx * d1, s[10] += ky * d1, s[11] += kz * f1;
  s[12] += kx * cs, s[13] += ky * cs, s[14] += kz * sn;
}

/* the sums of hydro_water_motion's 15 (3 without acc) at HYDRO_LANES points (x, y and depth
   z' each a lane) at t, lane j's row r at out[r * HYDRO_LANES + j], each from
   motion_start's values (the current and its shear) */
HYDRO_INLINE void hl_motion(const hydro_env* restrict e, const double* restrict px,
                            const double* restrict py, const double* restrict pz, double t,
                            int acc, double* restrict out) {
  const hydro_waves* w = &e->wave;
  hl_vd x, y, depth, s[15];
  memcpy(&x, px, sizeof x), memcpy(&y, py, sizeof y), memcpy(&depth, pz, sizeof depth);
  for (int r = 0; r < 3; r++) {
    s[r] = e->current[r] + e->shear[r] * depth;
    s[3 + r] = (hl_vd){};
    for (int c = 0; c < 3; c++) s[6 + 3 * r + c] = (hl_vd){} + (c == 2 ? e->shear[r] : 0.0);
  }
  int i = 0;
  for (; i + 1 < e->nwave; i += 2) {
    hl_vd sn0, cs0, sp0, sn1, cs1, sp1;
    hl_component(w, i, &x, &y, &depth, t, &sn0, &cs0, &sp0);
    hl_component(w, i + 1, &x, &y, &depth, t, &sn1, &cs1, &sp1);
    hl_add(w, i, acc, &sn0, &cs0, &sp0, s);
    hl_add(w, i + 1, acc, &sn1, &cs1, &sp1, s);
  }
  for (; i < e->nwave; i++) {
    hl_vd sn0, cs0, sp0;
    hl_component(w, i, &x, &y, &depth, t, &sn0, &cs0, &sp0);
    hl_add(w, i, acc, &sn0, &cs0, &sp0, s);
  }
  memcpy(out, s, sizeof(hl_vd) * (acc ? 15 : 3));
}

#undef HL_SEL

#endif

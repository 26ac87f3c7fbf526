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
  const hl_vl absmask = (hl_vl){} + 0x7fffffffffffffffLL;
  hl_vd x = *px, ax = (hl_vd)((hl_vl)x & absmask), zero = (hl_vd){};
  hl_vl inside = ax < HYDRO_PHASE_FAR;
  *far = ~inside;
  hl_vd v = HL_SEL(inside, x, zero);
  hl_vd tn = v * HW_INVPIO2 + HW_SHIFT, fn = tn - HW_SHIFT;
  hl_vd r = HW_REDUCE(v, fn);
  hl_vd z = r * r;
  hl_vd sr = HW_SIN(r, z), cr = HW_COS(z);
  hl_vl q = (hl_vl)tn & 3;
  hl_vl odd = (q & 1) != 0;
  hl_vd sv = HL_SEL(odd, cr, sr) + 0.0, cv = HL_SEL(odd, sr, cr) + 0.0;
  *s = HL_SEL((q & 2) != 0, -sv, sv);
  *c = HL_SEL(((q + 1) & 2) != 0, -cv, cv);
}

/* hydro_exp on every lane, into y */
HYDRO_INLINE void hl_exp(const hl_vd* px, hl_vd* y) {
  const double shift = HW_SHIFT;
  hl_vd x = *px, lo700 = (hl_vd){} - 700.0, hi700 = (hl_vd){} + 700.0;
  hl_vd v = HL_SEL(x < -700.0, lo700, HL_SEL(x > 700.0, hi700, x));
  hl_vd tk = v * HW_INVLN2 + HW_SHIFT, k = tk - HW_SHIFT;
  hl_vd hi = v - k * HW_LN2HI, lo = k * HW_LN2LO, r = hi - lo;
  hl_vd t = r * r;
  hl_vd c = HW_EXPPOLY(r, t);
  hl_vd e = HW_EXPKERNEL(hi, lo, r, c);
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

/* the water's motion's 15 sums (3 without acc) at HYDRO_LANES points (x, y and depth z'
   each a lane) at t, lane j's row r at sum[r * HYDRO_LANES + j]: in, their values before
   any component; out, with every component's share */
HYDRO_INLINE void hl_motion(const hydro_env* restrict e, const double* restrict px,
                            const double* restrict py, const double* restrict pz, double t,
                            int acc, double* restrict sum) {
  const hydro_waves* w = &e->wave;
  hl_vd x, y, depth, s[15];
  memcpy(&x, px, sizeof x), memcpy(&y, py, sizeof y), memcpy(&depth, pz, sizeof depth);
  memcpy(s, sum, sizeof(hl_vd) * (acc ? 15 : 3));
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
  memcpy(sum, s, sizeof(hl_vd) * (acc ? 15 : 3));
}

#undef HL_SEL

#endif

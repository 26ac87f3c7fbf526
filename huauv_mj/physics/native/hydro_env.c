/* The water's surface and motion (huauv.fluid).

   Linear (Airy) deep-water waves: component i has amplitude a_i, period T_i, heading theta_i
   and phase phi_i; omega_i = 2 pi / T_i and k_i = omega_i^2 / g (the deep-water dispersion
   relation), and with psi_i = k_i (x cos theta_i + y sin theta_i) - omega_i t + phi_i:

     eta(x, y, t) = surface + sum_i a_i cos psi_i
     u_h = sum_i a_i omega_i e^{k_i z'} cos psi_i (cos theta_i, sin theta_i)
     u_z = sum_i a_i omega_i e^{k_i z'} sin psi_i

   with z' = min(z - surface, 0): the orbital motion decays with depth below the still-water
   level and is held at its surface value above it. The current is uniform plus a linear shear
   with depth, u_c(z) = current + shear min(z - surface, 0); the wind is uniform. */

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "hydro.h"

/* The sea's loops over its components are written so that the compiler runs several at once
   (optimize, below): four wide with AVX2, picked at load time where the processor has it
   (target_clones), two wide otherwise. The same operations in every lane and no fused
   multiply-add, so every clone gives the same bits; the sums over the components are taken
   after, in the components' order, as a plain loop would. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__GLIBC__)
#define HYDRO_WIDE                                                          \
  __attribute__((optimize("O3", "no-trapping-math", "fp-contract=off"), \
                 target_clones("avx2", "default")))
#elif defined(__GNUC__) && !defined(__clang__)
#define HYDRO_WIDE __attribute__((optimize("O3", "no-trapping-math", "fp-contract=off")))
#else
#define HYDRO_WIDE
#endif

/* sin and cos of wave phases, n at a time: a reduction by pi/2 in three parts (fdlibm's
   33-bit pi/2 split, exact products for |n| < 2^20) and fdlibm's kernels on [-pi/4, pi/4],
   the quadrant chosen by arithmetic rather than a branch; within 2.3e-16 of libm's
   (tests/test_sea.py, against libm on 120 000 phases). A phase beyond 1.6e6 rad (or not
   finite) is libm's own. They are the sea's cost: at the bench's surface pose one
   mj_forward evaluates some 1500 (docs/performance.md). */
HYDRO_WIDE static void sincos_many(int n, const double* restrict x, double* restrict s,
                                   double* restrict c) {
  static const double invpio2 = 6.36619772367581382433e-01, shift = 0x1.8p52;
  static const double pio2_1 = 1.57079632673412561417e+00; /* pi/2's first 33 bits */
  static const double pio2_2 = 6.07710050630396597660e-11; /* the next 33 */
  static const double pio2_2t = 2.02226624879595063154e-21; /* the rest */
  static const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                      S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                      S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  static const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                      C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                      C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  for (int i = 0; i < n; i++) {
    double v = fabs(x[i]) < 1.6e6 ? x[i] : 0.0; /* (beyond: libm's, below) */
    double fn = (v * invpio2 + shift) - shift;  /* the nearest whole number */
    double r = ((v - fn * pio2_1) - fn * pio2_2) - fn * pio2_2t;
    double z = r * r;
    double sr = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    double cr = 1.0 - (0.5 * z - z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
    double h = fn * 0.5, hr = (h + shift) - shift; /* fn / 2 rounded: an odd fn ties */
    double odd = fabs(fn - 2.0 * hr);              /* 1 for an odd fn, 0 for an even one */
    double y = fn * 0.25, yr = (y + shift) - shift;
    double m = fn - 4.0 * (yr - (yr > y ? 1.0 : 0.0)); /* fn mod 4: the quadrant */
    double sign_s = m >= 2.0 ? -1.0 : 1.0, sign_c = (m == 1.0 || m == 2.0) ? -1.0 : 1.0;
    s[i] = sign_s * (sr * (1.0 - odd) + cr * odd);
    c[i] = sign_c * (cr * (1.0 - odd) + sr * odd);
  }
  for (int i = 0; i < n; i++) {
    if (!(fabs(x[i]) < 1.6e6)) s[i] = sin(x[i]), c[i] = cos(x[i]);
  }
}

/* e^x of n values, several at once: Tang's reduction by ln 2 (fdlibm's split, x = k ln 2 +
   r) and fdlibm's rational kernel, scaled by 2^k built in the exponent bits; within one unit
   in the last place of libm's (tests/test_sea.py). x is held to [-700, 700]: e^-700 is
   below 1e-304, nothing beside the orbital speeds it scales. */
HYDRO_WIDE static void exp_many(int n, const double* restrict x, double* restrict y) {
  static const double invln2 = 1.44269504088896338700e+00, shift = 0x1.8p52;
  static const double ln2hi = 6.93147180369123816490e-01, ln2lo = 1.90821492927058770002e-10;
  static const double P1 = 1.66666666666666019037e-01, P2 = -2.77777777770155933842e-03,
                      P3 = 6.61375632143793436117e-05, P4 = -1.65339022054652515390e-06,
                      P5 = 4.13813679705723846039e-08;
  for (int i = 0; i < n; i++) {
    double v = x[i] < -700.0 ? -700.0 : (x[i] > 700.0 ? 700.0 : x[i]);
    double tk = v * invln2 + shift, k = tk - shift; /* k: the nearest whole number */
    double hi = v - k * ln2hi, lo = k * ln2lo, r = hi - lo;
    double t = r * r;
    double c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
    double e = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    uint64_t bits, base; /* tk's low bits hold k: 2^k from them (unsigned: defined for any) */
    memcpy(&bits, &tk, sizeof(bits));
    memcpy(&base, &shift, sizeof(base));
    uint64_t scale = (bits - base + 1023u) << 52;
    double two;
    memcpy(&two, &scale, sizeof(two));
    y[i] = e * two;
  }
}

enum { CHUNK = 32 }; /* phases evaluated together */

double hydro_smoothstep(double x) {
  return x <= 0.0 ? 0.0 : (x >= 1.0 ? 1.0 : x * x * (3.0 - 2.0 * x));
}

/* the phases of components [i0, i0 + n) at (x, y, t), several at once */
HYDRO_WIDE static void phases(int n, const hydro_waves* restrict w, int i0, double x, double y,
                              double t, double* restrict psi) {
  const double *k = w->k + i0, *dx = w->dx + i0, *dy = w->dy + i0;
  const double *omega = w->omega + i0, *phase = w->phase + i0;
  for (int i = 0; i < n; i++) psi[i] = k[i] * (x * dx[i] + y * dy[i]) - omega[i] * t + phase[i];
}

/* each component's share of eta and of its gradient, several at once (summed in order after) */
HYDRO_WIDE static void surface_terms(int n, const hydro_waves* restrict w, int i0,
                                     const double* restrict sn, const double* restrict cs,
                                     double* restrict e, double* restrict gx,
                                     double* restrict gy) {
  const double *amp = w->amp + i0, *k = w->k + i0, *dx = w->dx + i0, *dy = w->dy + i0;
  for (int i = 0; i < n; i++) {
    e[i] = amp[i] * cs[i];
    double s = -amp[i] * k[i] * sn[i];
    gx[i] = s * dx[i];
    gy[i] = s * dy[i];
  }
}

double hydro_surface(const hydro_env* e, double x, double y, double t, double grad[2]) {
  double eta = e->surface, g0 = 0.0, g1 = 0.0, psi[CHUNK], sn[CHUNK], cs[CHUNK];
  double ea[CHUNK], gx[CHUNK], gy[CHUNK];
  for (int i0 = 0; i0 < e->nwave; i0 += CHUNK) {
    int n = e->nwave - i0 < CHUNK ? e->nwave - i0 : CHUNK;
    phases(n, &e->wave, i0, x, y, t, psi);
    sincos_many(n, psi, sn, cs);
    surface_terms(n, &e->wave, i0, sn, cs, ea, gx, gy);
    for (int i = 0; i < n; i++) { /* in the components' order */
      eta += ea[i];
      g0 += gx[i];
      g1 += gy[i];
    }
  }
  grad[0] = g0, grad[1] = g1;
  return eta;
}

double hydro_surface_at(const hydro_instance* h, double x, double y, double t, double grad[2]) {
  hydro_memo* m = h->memo;
  if (!h->env.nwave) return hydro_surface(&h->env, x, y, t, grad);
  for (int i = 0; i < m->used; i++) {
    if (m->x[i] == x && m->y[i] == y && m->t[i] == t) {
      grad[0] = m->grad[i][0], grad[1] = m->grad[i][1];
      return m->eta[i];
    }
  }
  int k = m->next;
  m->eta[k] = hydro_surface(&h->env, x, y, t, m->grad[k]);
  m->x[k] = x, m->y[k] = y, m->t[k] = t;
  m->next = (k + 1) % HYDRO_MEMO;
  if (m->used < HYDRO_MEMO) m->used++;
  grad[0] = m->grad[k][0], grad[1] = m->grad[k][1];
  return m->eta[k];
}

/* each component's share of the water's velocity (term[0..3)) and, with acc, of its local
   acceleration (term[3..6)) and velocity gradient (term[6..15), row-major), several at once,
   from its decay e^{k z'} in speed (which becomes its orbital speed a omega e^{k z'}), and
   added to sum[0..3) (or [0..15)), each sum in the components' order, the sums apart in
   registers (so that a component's adds do not wait for the last one's):
   v_i = speed f_i(psi), f = (c dx, c dy, s), along x, y through psi and along z through the
   decay e^{k z'} */
HYDRO_WIDE static void motion_terms(int n, const hydro_waves* restrict w, int i0,
                                    const double* restrict sn, const double* restrict cs,
                                    double* restrict speed, int acc,
                                    double (*restrict term)[CHUNK], double* restrict sum) {
  const double *k = w->k + i0, *dx = w->dx + i0, *dy = w->dy + i0, *omega = w->omega + i0;
  const double* amp = w->amp + i0;
  for (int i = 0; i < n; i++) speed[i] = amp[i] * omega[i] * speed[i]; /* a omega e^{k z'} */
  for (int i = 0; i < n; i++) {
    double c = cs[i], s = sn[i], sp = speed[i];
    term[0][i] = sp * c * dx[i];
    term[1][i] = sp * c * dy[i];
    term[2][i] = sp * s;
  }
  if (!acc) {
    double s0 = sum[0], s1 = sum[1], s2 = sum[2];
    for (int i = 0; i < n; i++) s0 += term[0][i], s1 += term[1][i], s2 += term[2][i];
    sum[0] = s0, sum[1] = s1, sum[2] = s2;
    return;
  }
  for (int i = 0; i < n; i++) {
    double c = cs[i], s = sn[i], sp = speed[i], ac = sp * omega[i];
    term[3][i] = ac * s * dx[i];
    term[4][i] = ac * s * dy[i];
    term[5][i] = -(ac * c);
    double f0 = c * dx[i], f1 = c * dy[i], f2 = s;
    double d0 = -s * dx[i], d1 = -s * dy[i], d2 = c;
    double kx = sp * k[i] * dx[i], ky = sp * k[i] * dy[i], kz = sp * k[i];
    term[6][i] = kx * d0, term[7][i] = ky * d0, term[8][i] = kz * f0;
    term[9][i] = kx * d1, term[10][i] = ky * d1, term[11][i] = kz * f1;
    term[12][i] = kx * d2, term[13][i] = ky * d2, term[14][i] = kz * f2;
  }
  double sums[15];
  for (int r = 0; r < 15; r++) sums[r] = sum[r];
  for (int i = 0; i < n; i++) {
    for (int r = 0; r < 15; r++) sums[r] += term[r][i];
  }
  for (int r = 0; r < 15; r++) sum[r] = sums[r];
}

/* the water's velocity v and its acceleration a = Dv/Dt at p (a may be NULL): the local
   rate dv/dt plus the convection (v . grad) v, the acceleration of the water that passes
   through p (the Euler equation's -grad p / rho - g). Linear waves are linear in a; the
   convection is second order in it: for one deep-water wave it is k a^2 omega^2 e^{2kz'}
   upward, the gradient of the mean pressure -rho |v|^2 / 2, which holds a particle (and a
   neutrally buoyant body) on its orbit where dv/dt alone, taken at its moving position,
   would let it sink at that rate. Above the still level the orbital motion and the current
   are held at their surface values; their gradient along z is taken as just below it, so
   that the convection, and the forces made from it, stay continuous through that level
   (the held field's own gradient would jump there). */
void hydro_water_motion(const hydro_env* e, const double p[3], double t, double v[3],
                        double* a) {
  double depth = fmin(p[2] - e->surface, 0.0);
  double grad[9] = {0.0}; /* dv_i / dx_j, row-major */
  for (int i = 0; i < 3; i++) {
    v[i] = e->current[i] + e->shear[i] * depth;
    grad[3 * i + 2] = e->shear[i];
  }
  if (a) a[0] = a[1] = a[2] = 0.0;
  double psi[CHUNK], sn[CHUNK], cs[CHUNK], speed[CHUNK], decay[CHUNK], term[15][CHUNK];
  double sum[15]; /* v, a and grad, summed here */
  for (int r = 0; r < 3; r++) sum[r] = v[r], sum[3 + r] = 0.0;
  for (int r = 0; r < 9; r++) sum[6 + r] = grad[r];
  const hydro_waves* w = &e->wave;
  for (int i0 = 0; i0 < e->nwave; i0 += CHUNK) {
    int n = e->nwave - i0 < CHUNK ? e->nwave - i0 : CHUNK;
    phases(n, w, i0, p[0], p[1], t, psi);
    sincos_many(n, psi, sn, cs);
    for (int i = 0; i < n; i++) decay[i] = w->k[i0 + i] * depth;
    exp_many(n, decay, speed); /* e^{k z'} */
    motion_terms(n, w, i0, sn, cs, speed, a != NULL, term, sum);
  }
  for (int r = 0; r < 3; r++) v[r] = sum[r];
  if (a) {
    for (int r = 0; r < 3; r++) a[r] = sum[3 + r];
    for (int r = 0; r < 9; r++) grad[r] = sum[6 + r];
    for (int r = 0; r < 3; r++) {
      a[r] += grad[3 * r] * v[0] + grad[3 * r + 1] * v[1] + grad[3 * r + 2] * v[2];
    }
  }
}

/* The exported entry for tests: the sea's sin and cos of n phases (x, s, c distinct). */
void huauv_hydro_sincos(int n, const double* x, double* s, double* c) {
  for (int i = 0; i < n; i += CHUNK) sincos_many(n - i < CHUNK ? n - i : CHUNK, x + i, s + i, c + i);
}

/* The exported entry for tests: the sea's e^x of n values (x, y distinct). */
void huauv_hydro_exp(int n, const double* x, double* y) {
  for (int i = 0; i < n; i += CHUNK) exp_many(n - i < CHUNK ? n - i : CHUNK, x + i, y + i);
}

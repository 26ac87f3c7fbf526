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
#include "hydro_lanes.h"
#include "hydro_wide.h"

/* sin and cos of wave phases, n at a time (hydro_sincos, hydro_wide.h); a phase beyond
   HYDRO_PHASE_FAR (or not finite) is libm's own. They are the sea's cost: at the bench's
   surface pose one mj_forward evaluates some 1500 (docs/performance.md). */
HYDRO_WIDE static void sincos_many(int n, const double* restrict x, double* restrict s,
                                   double* restrict c) {
  for (int i = 0; i < n; i++) hydro_sincos(x[i], s + i, c + i);
  hydro_far_phases(n, x, s, c);
}

/* e^x of n values, several at once (hydro_exp, hydro_wide.h) */
HYDRO_WIDE static void exp_many(int n, const double* restrict x, double* restrict y) {
  for (int i = 0; i < n; i++) y[i] = hydro_exp(x[i]);
}

enum { CHUNK = 32 }; /* phases evaluated together */
enum { FEW = 4 };    /* fewer components than this: one at a time, each the same bits */
enum { LANED = 5 };  /* a larger sea: this many points or more, hydro_lanes.h's lanes */

double hydro_smoothstep(double x) {
  return x <= 0.0 ? 0.0 : (x >= 1.0 ? 1.0 : x * x * (3.0 - 2.0 * x));
}

/* the phases of components [i0, i0 + n) at (x, y, t), several at once */
HYDRO_WIDE static void phases(int n, const hydro_waves* restrict w, int i0, double x, double y,
                              double t, double* restrict psi) {
  const double *k = w->k + i0, *dx = w->dx + i0, *dy = w->dy + i0;
  const double *omega = w->omega + i0, *phase = w->phase + i0;
  for (int i = 0; i < n; i++) psi[i] = hydro_phase(k[i], dx[i], dy[i], omega[i], phase[i], x, y, t);
}

/* each component's share of eta and of its gradient, several at once (summed in order after) */
HYDRO_WIDE static void surface_terms(int n, const hydro_waves* restrict w, int i0,
                                     const double* restrict sn, const double* restrict cs,
                                     double* restrict e, double* restrict gx,
                                     double* restrict gy) {
  const double *amp = w->amp + i0, *k = w->k + i0, *dx = w->dx + i0, *dy = w->dy + i0;
  for (int i = 0; i < n; i++) {
    hydro_surface_share(amp[i], k[i], dx[i], dy[i], sn[i], cs[i], e + i, gx + i, gy + i);
  }
}

double hydro_surface(const hydro_env* e, double x, double y, double t, double grad[2]) {
  double eta = e->surface, g0 = 0.0, g1 = 0.0, psi[CHUNK], sn[CHUNK], cs[CHUNK];
  double ea[CHUNK], gx[CHUNK], gy[CHUNK];
  const hydro_waves* w = &e->wave;
  for (int i = 0; e->nwave < FEW && i < e->nwave; i++) { /* the same, one at a time */
    double s, c, de, dgx, dgy;
    hydro_sincos_any(hydro_phase(w->k[i], w->dx[i], w->dy[i], w->omega[i], w->phase[i], x, y, t),
                     &s, &c);
    hydro_surface_share(w->amp[i], w->k[i], w->dx[i], w->dy[i], s, c, &de, &dgx, &dgy);
    eta += de;
    g0 += dgx;
    g1 += dgy;
  }
  for (int i0 = 0; e->nwave >= FEW && i0 < e->nwave; i0 += CHUNK) {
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

/* the set of (x, y, t) in the memo: their bits mixed (splitmix64's finalizer) */
static int memo_set(double x, double y, double t) {
  uint64_t a, b, c;
  memcpy(&a, &x, sizeof a), memcpy(&b, &y, sizeof b), memcpy(&c, &t, sizeof c);
  uint64_t z = a ^ (b * 0x9E3779B97F4A7C15ull) ^ (c * 0xC2B2AE3D27D4EB4Full);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return (int)((z ^ (z >> 31)) & (HYDRO_MEMO_SETS - 1));
}

double hydro_surface_at(const hydro_instance* h, double x, double y, double t, double grad[2]) {
  hydro_memo* m = h->memo;
  if (!h->env.nwave) return hydro_surface(&h->env, x, y, t, grad);
  hydro_answer* set = m->way[memo_set(x, y, t)];
  hydro_answer* a = set;
  m->clock++;
  for (int w = 0; w < HYDRO_MEMO_WAYS; w++) {
    hydro_answer* b = set + w;
    if (b->used && b->x == x && b->y == y && b->t == t) {
      b->used = m->clock;
      grad[0] = b->grad[0], grad[1] = b->grad[1];
      return b->eta;
    }
    if (b->used < a->used) a = b; /* the one used longest ago, or an empty one */
  }
  a->eta = hydro_surface(&h->env, x, y, t, a->grad);
  a->x = x, a->y = y, a->t = t, a->used = m->clock;
  m->evaluations++;
  grad[0] = a->grad[0], grad[1] = a->grad[1];
  return a->eta;
}

/* each component's share of the water's velocity and, with acc, of its local acceleration
   and velocity gradient (hydro_motion_share), several at once, from its decay e^{k z'}, and
   added to sum[0..3) (or [0..15)), each sum in the components' order, the sums apart in
   registers (so that a component's adds do not wait for the last one's) */
HYDRO_WIDE static void motion_terms(int n, const hydro_waves* restrict w, int i0,
                                    const double* restrict sn, const double* restrict cs,
                                    const double* restrict decay, int acc,
                                    double (*restrict term)[CHUNK], double* restrict sum) {
  const double *k = w->k + i0, *dx = w->dx + i0, *dy = w->dy + i0, *omega = w->omega + i0;
  const double* amp = w->amp + i0;
  for (int i = 0; i < n; i++) {
    hydro_motion_share(amp[i], k[i], omega[i], dx[i], dy[i], sn[i], cs[i], decay[i], acc,
                       &term[0][i], CHUNK);
  }
  if (!acc) {
    double s0 = sum[0], s1 = sum[1], s2 = sum[2];
    for (int i = 0; i < n; i++) s0 += term[0][i], s1 += term[1][i], s2 += term[2][i];
    sum[0] = s0, sum[1] = s1, sum[2] = s2;
    return;
  }
  double sums[15];
  for (int r = 0; r < 15; r++) sums[r] = sum[r];
  for (int i = 0; i < n; i++) {
    for (int r = 0; r < 15; r++) sums[r] += term[r][i];
  }
  for (int r = 0; r < 15; r++) sum[r] = sums[r];
}

/* the sums of the water's motion at a point of depth z' (depth) before any wave: its velocity
   (the current and its shear), no local acceleration, and the shear's velocity gradient
   (row-major); sum[r] is at sum + r * stride */
HYDRO_INLINE void motion_start(const hydro_env* e, double depth, double* sum, int stride) {
  for (int r = 0; r < 3; r++) {
    sum[r * stride] = e->current[r] + e->shear[r] * depth;
    sum[(3 + r) * stride] = 0.0;
  }
  for (int r = 0; r < 9; r++) sum[(6 + r) * stride] = r % 3 == 2 ? e->shear[r / 3] : 0.0;
}

/* v and, where a is not NULL, a from the sums: the local rate plus the convection (v . grad) v */
HYDRO_INLINE void motion_end(const double* sum, int stride, double* v, double* a) {
  for (int r = 0; r < 3; r++) v[r] = sum[r * stride];
  if (!a) return;
  double grad[9];
  for (int r = 0; r < 3; r++) a[r] = sum[(3 + r) * stride];
  for (int r = 0; r < 9; r++) grad[r] = sum[(6 + r) * stride];
  for (int r = 0; r < 3; r++) {
    a[r] += grad[3 * r] * v[0] + grad[3 * r + 1] * v[1] + grad[3 * r + 2] * v[2];
  }
}

/* the water's motion at n <= HYDRO_POINTS points p (a: NULL, or their accelerations): each
   component in turn over the points, several points at once (n rounded up to eight, the last
   lanes repeating the first point and thrown away, so that no loop has a tail), for a sea of
   fewer than FEW components. Each point sees the same operations in the same order as it
   would alone, so the same bits. */
HYDRO_WIDE static void motion_points(const hydro_env* restrict e, int n,
                                     const double (*restrict p)[3], double t,
                                     double (*restrict v)[3], double (*restrict a)[3]) {
  const hydro_waves* w = &e->wave;
  int acc = a != NULL, lanes = (n + 7) & ~7;
  double x[HYDRO_POINTS], y[HYDRO_POINTS], depth[HYDRO_POINTS], psi[HYDRO_POINTS];
  double sn[HYDRO_POINTS], cs[HYDRO_POINTS], decay[HYDRO_POINTS];
  double sum[15][HYDRO_POINTS], term[15][HYDRO_POINTS];
  for (int j = 0; j < lanes; j++) {
    const double* q = p[j < n ? j : 0];
    x[j] = q[0], y[j] = q[1];
    depth[j] = hv_fmin(q[2] - e->surface, 0.0);
  }
  for (int j = 0; j < lanes; j++) motion_start(e, depth[j], &sum[0][j], HYDRO_POINTS);
  for (int i = 0; i < e->nwave; i++) {
    for (int j = 0; j < lanes; j++) {
      psi[j] = hydro_phase(w->k[i], w->dx[i], w->dy[i], w->omega[i], w->phase[i], x[j], y[j], t);
      hydro_sincos(psi[j], sn + j, cs + j);
    }
    hydro_far_phases(lanes, psi, sn, cs);
    for (int j = 0; j < lanes; j++) decay[j] = hydro_exp(w->k[i] * depth[j]); /* e^{k z'} */
    for (int j = 0; j < lanes; j++) {
      hydro_motion_share(w->amp[i], w->k[i], w->omega[i], w->dx[i], w->dy[i], sn[j], cs[j],
                         decay[j], acc, &term[0][j], HYDRO_POINTS);
    }
    for (int r = 0; r < (acc ? 15 : 3); r++) {
      for (int j = 0; j < lanes; j++) sum[r][j] += term[r][j];
    }
  }
  for (int j = 0; j < n; j++) motion_end(&sum[0][j], HYDRO_POINTS, v[j], acc ? a[j] : NULL);
}

/* the water's motion at n <= 8 points p of a sea of FEW components or more (a: NULL, or
   their accelerations), each point a lane of hydro_lanes.h's kernel (the last lanes
   repeating the first point and thrown away): the same bits as each point alone */
HYDRO_WIDE static void motion_lanes(const hydro_env* restrict e, int n,
                                    const double (*restrict p)[3], double t,
                                    double (*restrict v)[3], double (*restrict a)[3]) {
  double x[HYDRO_LANES], y[HYDRO_LANES], z[HYDRO_LANES], sum[15 * HYDRO_LANES];
  for (int j = 0; j < HYDRO_LANES; j++) {
    const double* q = p[j < n ? j : 0];
    x[j] = q[0], y[j] = q[1], z[j] = hv_fmin(q[2] - e->surface, 0.0);
    motion_start(e, z[j], sum + j, HYDRO_LANES);
  }
  hl_motion(e, x, y, z, t, a != NULL, sum);
  for (int j = 0; j < n; j++) motion_end(sum + j, HYDRO_LANES, v[j], a ? a[j] : NULL);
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
  if (e->nwave < FEW) { /* the few components' path, one point */
    hydro_water_motions(e, 1, (const double(*)[3])p, t, (double(*)[3])v, (double(*)[3])a);
    return;
  }
  double depth = hv_fmin(p[2] - e->surface, 0.0);
  double psi[CHUNK], sn[CHUNK], cs[CHUNK], speed[CHUNK], decay[CHUNK], term[15][CHUNK];
  double sum[15]; /* v, a and grad, summed here */
  motion_start(e, depth, sum, 1);
  const hydro_waves* w = &e->wave;
  for (int i0 = 0; i0 < e->nwave; i0 += CHUNK) {
    int n = e->nwave - i0 < CHUNK ? e->nwave - i0 : CHUNK;
    phases(n, w, i0, p[0], p[1], t, psi);
    sincos_many(n, psi, sn, cs);
    for (int i = 0; i < n; i++) decay[i] = w->k[i0 + i] * depth;
    exp_many(n, decay, speed); /* e^{k z'} */
    motion_terms(n, w, i0, sn, cs, speed, a != NULL, term, sum);
  }
  motion_end(sum, 1, v, a);
}

void hydro_water_motions(const hydro_env* e, int n, const double (*p)[3], double t,
                         double (*v)[3], double (*a)[3]) {
  if (!e->nwave) { /* still water: the current and its shear alone, point by point */
    for (int j = 0; j < n; j++) {
      double sum[15];
      motion_start(e, hv_fmin(p[j][2] - e->surface, 0.0), sum, 1);
      motion_end(sum, 1, v[j], a ? a[j] : NULL);
    }
    return;
  }
  if (e->nwave >= FEW) { /* up to eight points at a time, each a lane (their 15 sums each
                            step eight wide, where one point's are one add at a time), the
                            last few each over its components several at once */
    int j0 = 0;
    for (; n - j0 >= LANED; j0 += HYDRO_LANES) {
      int m = n - j0 < HYDRO_LANES ? n - j0 : HYDRO_LANES;
      motion_lanes(e, m, p + j0, t, v + j0, a ? a + j0 : NULL);
    }
    for (int j = j0; j < n; j++) hydro_water_motion(e, p[j], t, v[j], a ? a[j] : NULL);
    return;
  }
  for (int j0 = 0; j0 < n; j0 += HYDRO_POINTS) {
    int m = n - j0 < HYDRO_POINTS ? n - j0 : HYDRO_POINTS;
    motion_points(e, m, p + j0, t, v + j0, a ? a + j0 : NULL);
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

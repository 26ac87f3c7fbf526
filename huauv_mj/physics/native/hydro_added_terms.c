/* huauv.fluid's added-mass force, the parts of it that the lone bodies' closed form and the
   tree's solve share (hydro_added.c has the equations): the step's midpoint, the
   Coriolis-centripetal term C_A and the known part X beta + K+ nu + C_A(mid) + K- mid. */

#include "hydro.h"

/* half a step for Euler-type integrators; RK4 evaluates its own substeps, and a predictor
   there would make it first order */
double hydro_midpoint_step(const mjModel* m) {
  return m->opt.integrator == mjINT_RK4 ? 0.0 : 0.5 * m->opt.timestep;
}

/* the Coriolis-centripetal forces of added mass ma at body velocity nu = [v, w] (inertial
   frame, relative to the water), p = ma nu: [w x p_v; w x p_w + v x p_v] */
static void coriolis(const double* ma, const double* nu, double* c) {
  double p[6], c3[3];
  for (int i = 0; i < 6; i++) {
    p[i] = 0.0;
    for (int j = 0; j < 6; j++) p[i] += ma[6 * i + j] * nu[j];
  }
  hv_cross(c, nu + 3, p);
  hv_cross(c + 3, nu + 3, p + 3);
  hv_cross(c3, nu, p);
  for (int a = 0; a < 3; a++) c[3 + a] += c3[a];
}

/* the added-mass force's known part b = X acc0 + K+ nu + C(mid) + K- mid: fixed holds the
   first two (the same in both passes) */
void hydro_added_fixed(const double* x, const double* acc0, const double* kp, const double* nu,
                       int rates, double* fixed) {
  for (int i = 0; i < 6; i++) {
    double s = 0.0;
    for (int j = 0; j < 6; j++) s += x[6 * i + j] * acc0[j] + (rates ? kp[6 * i + j] * nu[j] : 0.0);
    fixed[i] = s;
  }
}

void hydro_added_known(const double* fixed, const double* ma, const double* kn,
                       const double* mid, int rates, double* b) {
  coriolis(ma, mid, b);
  for (int i = 0; i < 6; i++) {
    b[i] += fixed[i];
    if (!rates) continue;
    for (int j = 0; j < 6; j++) b[i] += kn[6 * i + j] * mid[j];
  }
}

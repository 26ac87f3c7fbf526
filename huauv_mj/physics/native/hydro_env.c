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

#include "hydro.h"

double hydro_smoothstep(double x) {
  return x <= 0.0 ? 0.0 : (x >= 1.0 ? 1.0 : x * x * (3.0 - 2.0 * x));
}

double hydro_surface(const hydro_env* e, double x, double y, double t, double grad[2]) {
  double eta = e->surface;
  grad[0] = grad[1] = 0.0;
  for (int i = 0; i < e->nwave; i++) {
    const hydro_wave* w = e->wave + i;
    double psi = w->k * (x * w->dx + y * w->dy) - w->omega * t + w->phase;
    eta += w->amp * cos(psi);
    double s = -w->amp * w->k * sin(psi);
    grad[0] += s * w->dx;
    grad[1] += s * w->dy;
  }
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
  for (int i = 0; i < e->nwave; i++) {
    const hydro_wave* w = e->wave + i;
    double psi = w->k * (p[0] * w->dx + p[1] * w->dy) - w->omega * t + w->phase;
    double speed = w->amp * w->omega * exp(w->k * depth), c = cos(psi), s = sin(psi);
    v[0] += speed * c * w->dx;
    v[1] += speed * c * w->dy;
    v[2] += speed * s;
    if (a) {
      double acc = speed * w->omega;
      a[0] += acc * s * w->dx;
      a[1] += acc * s * w->dy;
      a[2] -= acc * c;
      /* v_i = speed f_i(psi), f = (c dx, c dy, s): along x, y through psi, along z through
         the decay e^{k z'} */
      double f[3] = {c * w->dx, c * w->dy, s}, df[3] = {-s * w->dx, -s * w->dy, c};
      double kx = speed * w->k * w->dx, ky = speed * w->k * w->dy, kz = speed * w->k;
      for (int r = 0; r < 3; r++) {
        grad[3 * r] += kx * df[r];
        grad[3 * r + 1] += ky * df[r];
        grad[3 * r + 2] += kz * f[r];
      }
    }
  }
  if (a) {
    for (int r = 0; r < 3; r++) {
      a[r] += grad[3 * r] * v[0] + grad[3 * r + 1] * v[1] + grad[3 * r + 2] * v[2];
    }
  }
}

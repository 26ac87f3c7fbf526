/* huauv.fluid's drag geom by geom (geometric immersion, no explicit drag attribute).

   Each selected geom k, its submerged fraction f_k from this step's clip, feels in each
   medium the quadratic drag of its own shape along its own axes, at the point and with the
   flow where that medium wets it:

   * water, at the centroid c_k of its submerged part, on the velocity relative to the water
     there (current, shear, the waves' orbital velocity at that depth): per geom axis j,
     F_j = -1/2 rho_w f_k C_d A_k,j |v_rel| v_rel,j, with A_k,j the geom's projected area
     along its axis j;
   * air, at the centroid of its dry part, on the velocity relative to the wind, with
     rho_a (1 - f_k) (explicit: air drag is never stiff for a rigid body, k dt / m < 2 for any
     area-to-mass ratio below 300 m^2/kg at 10 m/s and 1 ms);
   * its own rotation: tau_j = -1/2 rho D_k,j |omega| omega_j about its axes, D_k the strip
     estimate C_d E_j (E_p^4 + E_q^4) on its own half extents E, shared by the media as f_k.

   The forces are summed onto the body at the CoM with their moments, so a body's turning is
   damped by its geoms' translation as much as by their spin, and a part in the air is
   damped by the air only. The sum is integrated implicitly, as the per-axis drag's exact
   decay is: with D = sum_k J_k' K_k J_k the water drag's 6 x 6 damping at the CoM (J_k the map
   from the body's twist to the point's velocity, K_k the geom's coefficients) and M_b the
   body's spatial inertia with its blended added mass, the applied wrench is
   W = M_b (M_b + dt D)^-1 W_0, W_0 the wrench above: one implicit-Euler step of the drag
   with its speed frozen, which never reverses a velocity however light the body. For one
   geom along its axes this is the per-axis form -k v / (1 + k dt / m). */

#include <math.h>
#include <string.h>

#include "hydro.h"

/* D += the damping of a point at r from the CoM with coefficient matrix p (symmetric,
   3 x 3): J' p J with J = [I, -[r]x], the blocks [p, -p [r]x; [r]x p, -[r]x p [r]x], with
   [r]x p = -(p [r]x)' for a symmetric p */
static void add_point(double* dmat, const double p[9], const double r[3]) {
  double pr[9], c[9]; /* pr = p [r]x, c = [r]x pr */
  for (int i = 0; i < 3; i++) {
    const double* q = p + 3 * i;
    pr[3 * i] = q[1] * r[2] - q[2] * r[1];
    pr[3 * i + 1] = q[2] * r[0] - q[0] * r[2];
    pr[3 * i + 2] = q[0] * r[1] - q[1] * r[0];
  }
  for (int j = 0; j < 3; j++) {
    c[j] = r[1] * pr[6 + j] - r[2] * pr[3 + j];
    c[3 + j] = r[2] * pr[j] - r[0] * pr[6 + j];
    c[6 + j] = r[0] * pr[3 + j] - r[1] * pr[j];
  }
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      dmat[6 * i + j] += p[3 * i + j];
      dmat[6 * i + 3 + j] -= pr[3 * i + j];
      dmat[6 * (3 + i) + j] -= pr[3 * j + i];
      dmat[6 * (3 + i) + 3 + j] -= c[3 * i + j];
    }
  }
}

/* rot diag(k) rot' into p */
static void axes_diag(double p[9], const double* rot, const double k[3]) {
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      p[3 * i + j] = rot[3 * i] * k[0] * rot[3 * j] + rot[3 * i + 1] * k[1] * rot[3 * j + 1] +
                     rot[3 * i + 2] * k[2] * rot[3 * j + 2];
    }
  }
}

void hydro_geom_drag(const mjModel* m, const mjData* d, const hydro_instance* h,
                     const hydro_body* b, const double vel[6], double force[3],
                     double torque[3]) {
  const hydro_env* env = &h->env;
  int lin = (h->terms & HYDRO_LINEAR_DRAG) != 0, ang = (h->terms & HYDRO_ANGULAR_DRAG) != 0;
  if (!lin && !ang) return;
  const mjtNum* com = hydro_com(d, h, b);
  double dmat[36], w0[6] = {0.0}, dt = m->opt.timestep;
  memset(dmat, 0, sizeof(dmat));
  double spin = hv_norm(vel);
  const mjtNum* ri = hydro_imat(d, h, b);
  int wet = 0;
  for (int k = 0; k < b->ngeom; k++) {
    int idx = b->geomadr + k, g = h->geoms[idx];
    const double* gs = h->gshape + GEOM_WIDTH * idx;
    const double* gn = h->gnow + GNOW_WIDTH * idx;
    const double* full = h->full + 4 * idx;
    const mjtNum* gp = d->geom_xpos + 3 * g;
    const mjtNum* gr = d->geom_xmat + 9 * g;
    double f = gn[GNOW_FRACTION], whole[3];
    hv_mul(whole, gr, full + 1);
    for (int i = 0; i < 3; i++) whole[i] += gp[i];
    for (int md = 0; md < 2; md++) {
      double rho = md == 0 ? env->rho_water * f : env->rho_air * (1.0 - f), p[3], r[3];
      if (rho <= 0.0) continue;
      for (int i = 0; i < 3; i++) {
        p[i] = md == 0 ? gn[GNOW_CENTROID + i]
                       : (f <= 0.0 ? whole[i] : (whole[i] - f * gn[GNOW_CENTROID + i]) / (1.0 - f));
        r[i] = p[i] - com[i];
      }
      if (lin) {
        double u[3], wr[3], rel[3], loc[3], kk[3], fl[3], fw[3], tq[3], pm[9];
        /* the water at this wet geom's centroid: hydro_forces.c's flows took it this
           step (a geom-by-geom drag is geometric immersion's, hydro_create.c) */
        const double* uw = md == 0 ? gn + GNOW_FLOW : env->wind;
        u[0] = uw[0], u[1] = uw[1], u[2] = uw[2];
        hv_cross(wr, vel, r);
        for (int i = 0; i < 3; i++) rel[i] = vel[3 + i] + wr[i] - u[i];
        double speed = hv_norm(rel);
        if (speed > 0.0) {
          hv_mult(loc, gr, rel);
          for (int j = 0; j < 3; j++) {
            kk[j] = 0.5 * rho * gs[GEOM_DRAG + j] * speed;
            fl[j] = -kk[j] * loc[j];
          }
          hv_mul(fw, gr, fl);
          hv_cross(tq, r, fw);
          for (int i = 0; i < 3; i++) w0[i] += fw[i], w0[3 + i] += tq[i];
          if (md == 0) { /* the air's drag is explicit: never stiff for a rigid body */
            double rl[3];
            hv_mult(rl, ri, r);
            axes_diag(pm, gs + GEOM_AXES, kk); /* D in the inertial frame */
            add_point(dmat, pm, rl);
            wet = 1;
          }
        }
      }
      if (ang && spin > 0.0) {
        double wl[3], kk[3], tl[3], tw[3], pm[9];
        hv_mult(wl, gr, vel);
        for (int j = 0; j < 3; j++) {
          kk[j] = 0.5 * rho * gs[GEOM_ADRAG + j] * spin;
          tl[j] = -kk[j] * wl[j];
        }
        hv_mul(tw, gr, tl);
        for (int i = 0; i < 3; i++) w0[3 + i] += tw[i];
        if (md == 0) {
          axes_diag(pm, gs + GEOM_AXES, kk);
          for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) dmat[6 * (3 + i) + 3 + j] += pm[3 * i + j];
          }
          wet = 1;
        }
      }
    }
  }
  if (!wet) {
    for (int i = 0; i < 3; i++) force[i] += w0[i], torque[i] += w0[3 + i];
    return;
  }
  /* M_b: the body's mass and inertia with its blended added mass, inertial frame at the CoM,
   where the implicit step is solved */
  double mb[36], sys[36], x[6], wl[6];
  if (h->terms & HYDRO_ADDED_MASS) memcpy(mb, h->amix + AMIX_WIDTH * (b - h->body), sizeof(mb));
  else memset(mb, 0, sizeof(mb));
  for (int i = 0; i < 3; i++) {
    mb[7 * i] += b->mass;
    mb[7 * (3 + i)] += b->inertia[i];
  }
  for (int i = 0; i < 36; i++) sys[i] = mb[i] + dt * dmat[i];
  for (int i = 0; i < 6; i++) {
    if (sys[7 * i] == 0.0) sys[7 * i] = 1.0; /* an axis without inertia: no drag on it */
  }
  hv_mult(x, ri, w0);
  hv_mult(x + 3, ri, w0 + 3);
  if (mju_cholFactor(sys, 6, 0.0) < 6) return;
  mju_cholSolve(x, sys, x, 6);
  for (int i = 0; i < 6; i++) {
    double s = 0.0;
    for (int j = 0; j < 6; j++) s += mb[6 * i + j] * x[j];
    wl[i] = s;
  }
  double fw[3], tw[3];
  hv_mul(fw, ri, wl);
  hv_mul(tw, ri, wl + 3);
  for (int i = 0; i < 3; i++) force[i] += fw[i], torque[i] += tw[i];
}

/* huauv.fluid's added mass, solved in the actuator stage with the step's own acceleration.

   Body j has a 6 x 6 added-mass matrix M_A in its inertial frame, twist nu = [v, omega] at
   its CoM relative to the water: geom by geom (geometric immersion, the default), the sum of
   its geoms' Lamb matrices moved to the CoM with their coupling terms, each blended by that
   geom's own immersion, M_A = sum_k phi(f_k) M_k with phi(f) = f + (1 - f) rho_a / rho_w; or
   the body's per-axis added_mass and added_inertia, diagonal, blended by its fraction. It
   feels F = -M_A (nudot - a_fluid) - C_A(nu) nu - 1/2 (dM_A/dt) nu, with C_A the
   Coriolis-centripetal term of added mass, p = M_A nu: force -omega x p_v, torque
   -omega x p_omega - v x p_v (Kirchhoff's equations; Fossen, Handbook of Marine Craft
   Hydrodynamics, 2011, eq. 6.43).

   Its energy. The fluid's kinetic energy is T_A = 1/2 nu' M_A nu. With M_A changing as the
   body crosses the surface, -M_A nudot - C_A nu alone changes the energy of body and fluid by
   1/2 nu' (dM_A/dt) nu: it creates energy on every entry (a body bobbing at the surface
   climbs higher each cycle). The force -1/2 (dM_A/dt) nu cancels that term exactly, so that
   with drag off the body's energy plus T_A plus the potentials is conserved: the
   Kirchhoff-Lagrange force of an immersion-dependent added mass (the Lagrangian
   L = T + T_A - V with T_A depending on the position through the immersion), and half of
   von Karman's water-entry (slamming) force d/dt(M_A nu) (Korotkin, Added Masses of Ship
   Structures, 2009, ch. 1; von Karman, NACA TN 321, 1929). dM_A/dt is
   sum_k (1 - rho_a / rho_w) M_k df_k/dt, with df_k/dt each geom's submerged fraction one step
   on (the body moved rigidly at its velocity) less its fraction now (hydro_forces.c), a
   difference centred on the step's midpoint.

   The solve. nudot = A qacc + beta is this step's acceleration: a force from the last step's
   acceleration is unstable once M_A exceeds the body's mass (MuJoCo's own fluid model leaves
   that term out for this reason), so F is solved for together with qacc, from
   M qacc = f + sum_j A_j' F_j with f every other force (the smooth ones, and the last step's
   constraint force, as this step's is solved after):
     (M + sum_j A_j' X_j A_j) qacc = f - sum_j A_j' (X_j beta_j + c_j),
     F_j = -(X_j (A_j qacc + beta_j) + c_j),  X = M_A + dt/2 K+,
     c = C_A(nu_mid) nu_mid + K+ nu + K- nu_mid,
   K+ and K- the parts of 1/2 dM_A/dt from geoms entering and leaving. That is the body with
   its added mass in the mass matrix (M + A' M_A A), as stable as a heavier body; the
   growing added mass's term is implicit (entering, it damps, stiff for a light flat body),
   C_A and the shrinking part are at the step's midpoint velocity nu_mid from one predictor
   pass, so the energy they trade is conserved to second order. For a lone free body the
   solve is one 6 x 6 system. This step's contact and other constraint forces, solved
   afterwards, do not see the added mass; the flow it is relative to is the water's at the
   CoM (Kirchhoff's equations are for a uniform flow). */

#include <string.h>

#include "hydro.h"

/* every force but the added mass's, in joint space (bias: qfrc_bias): the smooth ones, and
   the constraint force of the last step (MuJoCo solves this step's after the added mass; a
   limb resting on its joint limit or a foot on the ground then does not accelerate the added
   mass, which would push the rest of the body) */
static void smooth_force(const mjModel* m, mjData* d, const mjtNum* bias, double* f) {
  int nv = m->nv;
  for (int i = 0; i < nv; i++) {
    f[i] = d->qfrc_passive[i] + d->qfrc_applied[i] - bias[i] + d->qfrc_constraint[i];
  }
  for (int a = 0; a < m->nactuator; a++) {
    for (int o = m->actuator_outadr[a]; o < m->actuator_outadr[a] + m->actuator_outnum[a]; o++) {
      double force = d->actuator_force[o];
      if (m->actuator_forcelimited[a]) {
        const mjtNum* range = m->actuator_forcerange + 2 * a;
        force = force < range[0] ? range[0] : (force > range[1] ? range[1] : force);
      }
      int adr = d->moment_rowadr[o];
      for (int k = 0; k < d->moment_rownnz[o]; k++) {
        f[d->moment_colind[adr + k]] += d->actuator_moment[adr + k] * force;
      }
    }
  }
  for (int b = 1; b < m->nbody; b++) {
    const mjtNum* x = d->xfrc_applied + 6 * b;
    if (x[0] || x[1] || x[2] || x[3] || x[4] || x[5]) {
      mj_applyFT(m, d, x, x + 3, d->xipos + 3 * b, b, f);
    }
  }
}

void hydro_added_matrix(hydro_instance* h, const hydro_body* b, double frac, double rate,
                        double* mix) {
  double ra = h->env.rho_air / h->env.rho_water;
  double *ma = mix + AMIX_MATRIX, *kpos = mix + AMIX_KPOS, *kneg = mix + AMIX_KNEG;
  int rates = 0;
  if (!b->geomadded) { /* the body's own per-axis coefficients, blended by its fraction */
    double phi = frac + (1.0 - frac) * ra, hr = 0.5 * (1.0 - ra) * rate;
    memset(mix, 0, AMIX_RATES * sizeof(double));
    for (int j = 0; j < 6; j++) {
      ma[7 * j] = phi * b->added[j];
      (hr > 0.0 ? kpos : kneg)[7 * j] = hr * b->added[j];
    }
    mix[AMIX_RATES] = hr != 0.0;
    return;
  }
  /* every geom as wet and as fast as when the row was blended: it stands, the same bits (a
     body wholly under water or in air blends nothing step after step) */
  int same = b->ngeom > 0;
  for (int g = 0; same && g < b->ngeom; g++) {
    const double* gn = h->gnow + GNOW_WIDTH * (b->geomadr + g);
    same = !memcmp(gn + GNOW_FRACTION, gn + GNOW_MIXED, 2 * sizeof(double)); /* and GNOW_RATE */
  }
  if (same) return;
  h->blends++;
  memset(kpos, 0, 36 * sizeof(double));
  memset(kneg, 0, 36 * sizeof(double));
  /* each geom's, blended by its own fraction: phi_k = ra + (1 - ra) f_k, so the air's share
     is ra times the sum, and only the wet geoms add */
  for (int j = 0; j < 36; j++) ma[j] = ra * b->amat[j];
  for (int g = 0; g < b->ngeom; g++) {
    double* gn = h->gnow + GNOW_WIDTH * (b->geomadr + g);
    gn[GNOW_MIXED] = gn[GNOW_FRACTION], gn[GNOW_MIXED + 1] = gn[GNOW_RATE];
    double f = gn[GNOW_FRACTION], hr = 0.5 * (1.0 - ra) * gn[GNOW_RATE];
    if (f == 0.0 && hr == 0.0) continue;
    const double* mg = h->gshape + GEOM_WIDTH * (b->geomadr + g) + GEOM_ADDED;
    double w = (1.0 - ra) * f;
    if (w != 0.0) {
      for (int j = 0; j < 36; j++) ma[j] += w * mg[j];
    }
    double* k = hr > 0.0 ? kpos : kneg;
    if (hr != 0.0) {
      for (int j = 0; j < 36; j++) k[j] += hr * mg[j];
      rates = 1;
    }
  }
  mix[AMIX_RATES] = rates;
}

/* A lone free body (no children, no armature) has M = diag(m, m, m, I) in its inertial
   frame, so G = M^-1 and the solve is one 6 x 6 system: F = -M (M + X)^-1 b, with
   X = M_A + dt/2 K+ and b its known part (nudot0 the acceleration without the added mass). */
static void added_mass_lone(const mjModel* m, mjData* d, hydro_instance* h, const double* f,
                            mjtNum* target) {
  for (int i = 0; i < h->nbody; i++) {
    const hydro_body* b = h->body + i;
    if (!hydro_body_added(b)) continue;
    int id = b->id;
    const mjtNum* com = d->xipos + 3 * id;
    const mjtNum* org = d->xpos + 3 * id;
    const mjtNum* ri = d->ximat + 9 * id;
    const mjtNum* rb = d->xmat + 9 * id;
    const double* fj = f + b->dof; /* the joint's generalized force: F (world), tau (body) */
    double r[3] = {com[0] - org[0], com[1] - org[1], com[2] - org[2]};
    double w[3], alpha[3], t1[3], t2[3], t3[3], acom[3], vel[6], uw[3], aw[3], ti[3];
    /* without added mass: m a_com = F + m w x (w x r) - ... i.e. a_com = F/m + w x (w x r),
       and I alpha = R_b tau - r x F about the CoM (the bias terms are already in f) */
    hv_mul(w, rb, d->qvel + b->dof + 3);
    hv_mul(t1, rb, fj + 3);
    hv_cross(t2, r, fj);
    for (int a = 0; a < 3; a++) t1[a] -= t2[a];
    hv_mult(ti, ri, t1);
    for (int a = 0; a < 3; a++) {
      double inertia = m->body_inertia[3 * id + a];
      ti[a] = inertia > 0.0 ? ti[a] / inertia : 0.0;
    }
    hv_mul(alpha, ri, ti);
    hv_cross(t2, w, r);
    hv_cross(t3, w, t2);
    for (int a = 0; a < 3; a++) acom[a] = fj[a] / m->body_mass[id] + t3[a];
    hydro_velocity(m, d, h, b, vel);
    for (int a = 0; a < 3; a++) uw[a] = h->flow[6 * i + a], aw[a] = h->flow[6 * i + 3 + a];
    double wl[3], vl[3], ul[3], al[3], c1[3], c2[3];
    hv_mult(wl, ri, vel);
    hv_mult(vl, ri, vel + 3);
    hv_mult(ul, ri, uw);
    for (int a = 0; a < 3; a++) acom[a] -= aw[a];
    hv_mult(al, ri, acom);
    hv_cross(c1, wl, vl);
    hv_cross(c2, wl, ul);
    double nu[6], nudot[6];
    for (int a = 0; a < 3; a++) {
      nu[a] = vl[a] - ul[a];
      nu[3 + a] = wl[a];
      nudot[a] = al[a] - c1[a] + c2[a];
    }
    hv_mult(nudot + 3, ri, alpha);
    /* C_A and the shrinking added mass's -1/2 dM_A/dt nu at the step's midpoint velocity
       (one predictor pass): the Coriolis and Munk terms trade energy between the axes, and
       evaluated at the step's start they would gain energy at first order in the timestep
       (2.5 % in 5 s for a tumbling 6:2:1 ellipsoid, against 0.1 % with this midpoint); the
       growing added mass's part implicitly (entering, it acts as a damper, stiff for a light
       flat body) */
    double mass[6], x[36], sys[36], bk[6], fl[6], mid[6];
    const double* ma = h->amix + AMIX_WIDTH * i;
    const double *kp = ma + AMIX_KPOS, *kn = ma + AMIX_KNEG;
    int rates = ma[AMIX_RATES] != 0.0;
    for (int a = 0; a < 3; a++) {
      mass[a] = m->body_mass[id];
      mass[3 + a] = m->body_inertia[3 * id + a];
    }
    double dt2 = hydro_midpoint_step(m);
    for (int a = 0; a < 36; a++) x[a] = sys[a] = ma[a] + (rates ? dt2 * kp[a] : 0.0);
    for (int a = 0; a < 6; a++) {
      mid[a] = nu[a];
      sys[7 * a] += mass[a];
      if (sys[7 * a] == 0.0) sys[7 * a] = 1.0; /* an axis without inertia or added mass */
    }
    /* its factor: the last one's where the system has the same bits (a body wholly under
       water or in air, step after step) */
    double* last = h->lone + LONE_WIDTH * i;
    double* fac = last + LONE_FACTOR;
    if (memcmp(sys, last + LONE_SYSTEM, 36 * sizeof(double))) {
      memcpy(last + LONE_SYSTEM, sys, 36 * sizeof(double));
      memcpy(fac, sys, 36 * sizeof(double));
      last[LONE_FULL] = mju_cholFactor(fac, 6, 0.0) == 6;
      h->factors++;
    }
    if (last[LONE_FULL] == 0.0) continue;
    double fixed[6];
    hydro_added_fixed(x, nudot, kp, nu, rates, fixed);
    for (int pass = 0; pass < 2; pass++) {
      hydro_added_known(fixed, ma, kn, mid, rates, bk);
      mju_cholSolve(fl, fac, bk, 6);
      for (int a = 0; a < 6; a++) fl[a] = -mass[a] * fl[a];
      if (pass) break;
      for (int a = 0; a < 6; a++) {
        mid[a] = nu[a] + dt2 * (nudot[a] + (mass[a] > 0.0 ? fl[a] / mass[a] : 0.0));
      }
    }
    double fw[3], tw[3];
    hv_mul(fw, ri, fl);
    hv_mul(tw, ri, fl + 3);
    hydro_apply(m, d, b, fw, tw, com, target);
  }
}

/* the added-mass forces of every body of h, into target: the lone bodies' closed form, or the
   tree's solve (hydro_added_tree.c) */
void hydro_added_mass(const mjModel* m, mjData* d, hydro_instance* h, int early,
                      mjtNum* target) {
  double* f = hydro_added_scratch(m, h);
  double* bias = f + 2 * m->nv;
  if (early) { /* in the passive stage MuJoCo has not computed qfrc_bias yet */
    mj_rne(m, d, 0, bias);
    smooth_force(m, d, bias, f);
  } else {
    smooth_force(m, d, d->qfrc_bias, f);
  }
  if (h->all_lone) {
    added_mass_lone(m, d, h, f, target);
  } else {
    hydro_added_tree(m, d, h, f, target);
  }
}

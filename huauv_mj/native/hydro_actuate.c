/* huauv.fluid's actuator stage: rotor media and added mass.

   MuJoCo calls it in mj_fwdActuation, after actuator_force has been computed from ctrl (and
   so after mjcb_control) and before qfrc_actuator = moment' force; what it adds to
   qfrc_passive is summed in mj_fwdAcceleration. So a command written by a controller inside
   the step is delivered in that step, with no correction needed.

   * medium: each rotor delivers its effectiveness (hydro_forces.c) times its actuator force.
   * added mass: body j, with its diagonal added mass M_j blended by immersion
     (M_j = (f + (1 - f) rho_a / rho_w) M_water), feels F_j = -M_j (nudot_j - a_fluid) -
     C_A(nu_j) nu_j in its inertial frame, nu_j its velocity relative to the water and C_A
     the Coriolis-centripetal matrix of added mass: force -omega x (M_v v), torque
     -omega x (M_w omega) - v x (M_v v) (Fossen, Handbook of Marine Craft Hydrodynamics, 2011,
     eq. 6.43). nudot_j = A_j qacc + beta_j is this step's acceleration: writing the force
     from the last step's acceleration is unstable once M_j exceeds the body's mass, so the
     force is solved for together with qacc, from M qacc = f + sum_j A_j' F_j with f every
     other smooth force:
       (I + S G S) y = -S G r,  F = r + S y,  G = A M^-1 A',  S = M_A^(1/2),
       r = -M_A (A M^-1 f + beta) - C.
     That is exactly the body with its added mass in the mass matrix (M + A' M_A A), as
     stable as a heavier body. Contact and other constraint forces, solved afterwards, do
     not see the added mass; the rate of change of added mass with immersion is not
     modelled. */

#include <math.h>
#include <string.h>

#include "hydro.h"

/* each rotor delivers its effectiveness (from the passive stage) times its force */
static void rotors(mjData* d, hydro_instance* h, mjtNum* state) {
  for (int r = 0; r < h->nrotor; r++) {
    mjtNum* row = state + h->nbody * OUT_BODY_WIDTH + r * OUT_ROTOR_WIDTH;
    double f = row[OUT_EFFECTIVENESS] * d->actuator_force[h->rotor[r].out];
    d->actuator_force[h->rotor[r].out] = f;
    row[OUT_THRUST] = f;
  }
}

/* every smooth force but the added mass's, in joint space */
static void smooth_force(const mjModel* m, mjData* d, double* f) {
  int nv = m->nv;
  for (int i = 0; i < nv; i++) f[i] = d->qfrc_passive[i] + d->qfrc_applied[i] - d->qfrc_bias[i];
  for (int a = 0; a < m->nu; a++) {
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

/* A lone free body (no children, no armature) has M = A' diag(m, m, m, I) A in its CoM
   axes, so G is diagonal and the solve is closed-form per axis:
   F_i = -(M_A,i nudot0_i + C_i) / (1 + M_A,i / M_i), nudot0 the acceleration without it. */
static void added_mass_lone(const mjModel* m, mjData* d, hydro_instance* h,
                            const mjtNum* state, const double* f) {
  for (int i = 0; i < h->nbody; i++) {
    const hydro_body* b = h->body + i;
    int any = 0;
    for (int j = 0; j < 6; j++) any |= b->added[j] > 0.0;
    if (!any) continue;
    int id = b->id;
    const mjtNum* com = d->xipos + 3 * id;
    const mjtNum* org = d->xpos + 3 * id;
    const mjtNum* ri = d->ximat + 9 * id;
    const mjtNum* rb = d->xmat + 9 * id;
    const double* fj = f + b->dof; /* the joint's generalized force: F (world), tau (body) */
    double frac = state[i * OUT_BODY_WIDTH + OUT_FRACTION];
    double phi = frac + (1.0 - frac) * h->env.rho_air / h->env.rho_water;
    double r[3] = {com[0] - org[0], com[1] - org[1], com[2] - org[2]};
    double w[3], alpha[3], t1[3], t2[3], t3[3], acom[3], vel[6], uw[3], aw[3], ti[3];
    /* without added mass: m a_com = F + m w x (w x r) - ... i.e. a_com = F/m + w x (w x r),
       and I alpha = R_b tau - r x F about the CoM (the bias terms are already in f) */
    hv_mul(w, rb, d->qvel + b->dof + 3);
    hv_mul(t1, rb, fj + 3);
    hv_cross(t2, r, fj);
    for (int a = 0; a < 3; a++) t1[a] -= t2[a];
    hv_mult(ti, ri, t1);
    for (int a = 0; a < 3; a++) ti[a] /= m->body_inertia[3 * id + a];
    hv_mul(alpha, ri, ti);
    hv_cross(t2, w, r);
    hv_cross(t3, w, t2);
    for (int a = 0; a < 3; a++) acom[a] = fj[a] / m->body_mass[id] + t3[a];
    hydro_velocity(m, d, b, vel);
    for (int a = 0; a < 3; a++) uw[a] = h->flow[6 * i + a], aw[a] = h->flow[6 * i + 3 + a];
    double wl[3], vl[3], ul[3], al[3], fl[3], tl[3], mv[3], mw[3], c1[3], c2[3], c3[3];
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
    for (int a = 0; a < 3; a++) {
      mv[a] = phi * b->added[a] * nu[a];
      mw[a] = phi * b->added[3 + a] * wl[a];
    }
    hv_cross(c1, wl, mv);
    hv_cross(c2, wl, mw);
    hv_cross(c3, nu, mv);
    for (int a = 0; a < 3; a++) {
      double ma = phi * b->added[a], ja = phi * b->added[3 + a];
      fl[a] = -(ma * nudot[a] + c1[a]) / (1.0 + ma / m->body_mass[id]);
      tl[a] = -(ja * nudot[3 + a] + c2[a] + c3[a]) / (1.0 + ja / m->body_inertia[3 * id + a]);
    }
    double fw[3], tw[3];
    hv_mul(fw, ri, fl);
    hv_mul(tw, ri, tl);
    hydro_apply(m, d, b, fw, tw, com, d->qfrc_passive);
  }
}

static void added_mass(const mjModel* m, mjData* d, hydro_instance* h, const mjtNum* state) {
  int nv = m->nv, n6 = 6 * h->nadded;
  double* A = h->work;     /* n6 x nv: nudot = A qacc + beta */
  double* Y = A + n6 * nv; /* n6 x nv: M^-1 A' */
  double* G = Y + n6 * nv; /* n6 x n6 */
  double* Q = G + n6 * n6;
  double* f = Q + n6 * n6;
  double* a0 = f + nv;
  double* beta = a0 + nv;
  double* r = beta + n6;
  double* s = r + n6;
  double* y = s + n6;
  double* jp = y + n6; /* 3 x nv scratch, then the jacobian derivative */
  double* jr = jp + 3 * nv;
  smooth_force(m, d, f);
  if (h->all_lone) {
    added_mass_lone(m, d, h, state, f);
    return;
  }
  mj_solveM(m, d, a0, f, 1);
  int k = 0;
  for (int i = 0; i < h->nbody; i++) {
    const hydro_body* b = h->body + i;
    int any = 0;
    for (int j = 0; j < 6; j++) any |= b->added[j] > 0.0;
    if (!any) continue;
    const mjtNum* row = state + i * OUT_BODY_WIDTH;
    const mjtNum* com = d->xipos + 3 * b->id;
    const mjtNum* rot = d->ximat + 9 * b->id;
    double frac = row[OUT_FRACTION], phi = frac + (1.0 - frac) * h->env.rho_air / h->env.rho_water;
    double* Ak = A + 6 * k * nv;
    mj_jac(m, d, jp, jr, com, b->id);
    for (int c = 0; c < nv; c++) { /* rows: R' jacp, R' jacr */
      for (int a = 0; a < 3; a++) {
        Ak[a * nv + c] = rot[a] * jp[c] + rot[3 + a] * jp[nv + c] + rot[6 + a] * jp[2 * nv + c];
        Ak[(3 + a) * nv + c] =
            rot[a] * jr[c] + rot[3 + a] * jr[nv + c] + rot[6 + a] * jr[2 * nv + c];
      }
    }
    double vel[6], uw[3], ul[3], aw[3], al[3], wl[3], vl[3], dp[3] = {0, 0, 0}, dr[3] = {0, 0, 0};
    double vw[6];
    hydro_velocity(m, d, b, vw); /* [omega, v] at the CoM, world, then inertial frame */
    hv_mult(vel, rot, vw);
    hv_mult(vel + 3, rot, vw + 3);
    mj_jacDot(m, d, jp, jr, com, b->id);
    for (int a = 0; a < 3; a++) {
      for (int c = 0; c < nv; c++) {
        dp[a] += jp[a * nv + c] * d->qvel[c];
        dr[a] += jr[a * nv + c] * d->qvel[c];
      }
    }
    for (int a = 0; a < 3; a++) uw[a] = h->flow[6 * i + a], aw[a] = h->flow[6 * i + 3 + a];
    hv_mult(ul, rot, uw);
    hv_mult(al, rot, aw);
    double bl[3], br[3], cross[3];
    hv_mult(bl, rot, dp);
    hv_mult(br, rot, dr);
    for (int a = 0; a < 3; a++) {
      wl[a] = vel[a];
      vl[a] = vel[3 + a] - ul[a]; /* relative to the water */
    }
    hv_cross(cross, wl, vel + 3); /* d/dt (R' v) = R' a - omega x (R' v) */
    double mv[3], mw[3], c1[3], c2[3], c3[3];
    for (int a = 0; a < 3; a++) {
      beta[6 * k + a] = bl[a] - cross[a] - al[a];
      beta[6 * k + 3 + a] = br[a];
      mv[a] = phi * b->added[a] * vl[a];
      mw[a] = phi * b->added[3 + a] * wl[a];
      s[6 * k + a] = sqrt(phi * b->added[a]);
      s[6 * k + 3 + a] = sqrt(phi * b->added[3 + a]);
    }
    /* the fluid's own frame-rotation term: d/dt (R' u) = R' du/dt - omega x (R' u) */
    hv_cross(c1, wl, ul);
    for (int a = 0; a < 3; a++) beta[6 * k + a] += c1[a];
    hv_cross(c1, wl, mv);
    hv_cross(c2, wl, mw);
    hv_cross(c3, vl, mv);
    for (int a = 0; a < 3; a++) { /* r = -M_A (A a0 + beta) - C */
      double acc_l = beta[6 * k + a], acc_r = beta[6 * k + 3 + a];
      for (int c = 0; c < nv; c++) {
        acc_l += Ak[a * nv + c] * a0[c];
        acc_r += Ak[(3 + a) * nv + c] * a0[c];
      }
      r[6 * k + a] = -phi * b->added[a] * acc_l - c1[a];
      r[6 * k + 3 + a] = -phi * b->added[3 + a] * acc_r - c2[a] - c3[a];
    }
    k++;
  }
  mj_solveM(m, d, Y, A, n6);
  for (int a = 0; a < n6; a++) {
    for (int c = 0; c < n6; c++) {
      double g = 0.0;
      for (int v = 0; v < nv; v++) g += A[a * nv + v] * Y[c * nv + v];
      G[a * n6 + c] = g;
    }
  }
  for (int a = 0; a < n6; a++) { /* Q = I + S G S, y0 = -S G r */
    double gr = 0.0;
    for (int c = 0; c < n6; c++) {
      Q[a * n6 + c] = s[a] * G[a * n6 + c] * s[c] + (a == c);
      gr += G[a * n6 + c] * r[c];
    }
    beta[a] = -s[a] * gr;
  }
  mju_cholFactor(Q, n6, 0.0);
  mju_cholSolve(y, Q, beta, n6);
  k = 0;
  for (int i = 0; i < h->nbody && k < h->nadded; i++) {
    const hydro_body* b = h->body + i;
    int any = 0;
    for (int j = 0; j < 6; j++) any |= b->added[j] > 0.0;
    if (!any) continue;
    const mjtNum* rot = d->ximat + 9 * b->id;
    double fl[3], tl[3], fw[3], tw[3];
    for (int a = 0; a < 3; a++) {
      fl[a] = r[6 * k + a] + s[6 * k + a] * y[6 * k + a];
      tl[a] = r[6 * k + 3 + a] + s[6 * k + 3 + a] * y[6 * k + 3 + a];
    }
    hv_mul(fw, rot, fl);
    hv_mul(tw, rot, tl);
    hydro_apply(m, d, b, fw, tw, d->xipos + 3 * b->id, d->qfrc_passive);
    k++;
  }
}

void hydro_actuate(const mjModel* m, mjData* d, hydro_instance* h, mjtNum* state) {
  if (h->paper) {
    hydro_paper_actuate(m, d, h, state);
    return;
  }
  rotors(d, h, state);
  if (h->nadded) added_mass(m, d, h, state);
}

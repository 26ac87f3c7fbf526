/* huauv.fluid's added mass, solved in the actuator stage with the step's own acceleration.

   Body j, with its diagonal added mass M_j blended by immersion
   (M_j = (f + (1 - f) rho_a / rho_w) M_water), feels F_j = -M_j (nudot_j - a_fluid) -
   C_A(nu_j) nu_j in its inertial frame, nu_j its velocity relative to the water and C_A the
   Coriolis-centripetal matrix of added mass: force -omega x (M_v v), torque
   -omega x (M_w omega) - v x (M_v v) (Fossen, Handbook of Marine Craft Hydrodynamics, 2011,
   eq. 6.43). nudot_j = A_j qacc + beta_j is this step's acceleration: a force from the last
   step's acceleration is unstable once M_j exceeds the body's mass (MuJoCo's own fluid model
   leaves that term out for this reason), so the force is solved for together with qacc,
   from M qacc = f + sum_j A_j' F_j with f every other smooth force:
     (I + S G S) y = -S G r,  F = r + S y,  G = A M^-1 A',  S = M_A^(1/2),
     r = -M_A (A M^-1 f + beta) - C.
   That is exactly the body with its added mass in the mass matrix (M + A' M_A A), as stable
   as a heavier body. For a lone free body G is diagonal and this is closed-form per axis.
   C_A is evaluated at the step's midpoint velocity (one predictor pass), so that the energy
   it trades between the axes is conserved to second order. Contact and other constraint
   forces, solved afterwards, do not see the added mass.

   Added mass that changes with immersion. The fluid's kinetic energy is
   T_A = 1/2 nu' M_A nu; with M_A = phi(f) M_water changing at the rate dM_A/dt as the body
   crosses the surface, the force -M_A nudot alone changes the energy of body and fluid by
   1/2 nu' (dM_A/dt) nu: it creates energy on every entry (a body bobbing at the surface
   climbs higher each cycle). The force -1/2 (dM_A/dt) nu cancels that term exactly, so that
   with drag off the body's energy plus T_A plus the potentials is conserved; it is the
   Kirchhoff-Lagrange force of an immersion-dependent added mass for motion across the
   surface, and half of von Karman's water-entry (slamming) force d/dt(M_A nu) (Korotkin,
   Added Masses of Ship Structures, 2009, ch. 1; von Karman, NACA TN 321, 1929). dM_A/dt is
   (1 - rho_a / rho_w) M_water df/dt, with df/dt the submerged fraction one step on (the body
   moved rigidly at its velocity) less its fraction now (hydro_forces.c), a difference centred
   on the step's midpoint, where the term takes its velocity as C_A does. The lone-body solve
   treats it implicitly while M_A grows; the coupled solve explicitly. */

#include <math.h>
#include <string.h>

#include "hydro.h"

/* half a step for Euler-type integrators; RK4 evaluates its own substeps, and a predictor
   there would make it first order */
static double midpoint_step(const mjModel* m) {
  return m->opt.integrator == mjINT_RK4 ? 0.0 : 0.5 * m->opt.timestep;
}

/* 1/2 dphi/dt, phi = f + (1 - f) rho_a / rho_w the added mass's immersion factor: body i's
   -1/2 dM_A/dt is -hr M_water */
static double half_rate(const hydro_instance* h, const mjtNum* state, int i) {
  double rate = state[i * OUT_BODY_WIDTH + OUT_FRACTION_RATE];
  return 0.5 * (1.0 - h->env.rho_air / h->env.rho_water) * rate;
}

/* every smooth force but the added mass's, in joint space (bias: qfrc_bias) */
static void smooth_force(const mjModel* m, mjData* d, const mjtNum* bias, double* f) {
  int nv = m->nv;
  for (int i = 0; i < nv; i++) f[i] = d->qfrc_passive[i] + d->qfrc_applied[i] - bias[i];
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

/* A lone free body (no children, no armature) has M = A' diag(m, m, m, I) A in its CoM
   axes, so G is diagonal and the solve is closed-form per axis:
   F_i = -(M_A,i nudot0_i + C_i) / (1 + M_A,i / M_i), nudot0 the acceleration without it. */
static void added_mass_lone(const mjModel* m, mjData* d, hydro_instance* h,
                            const mjtNum* state, const double* f, mjtNum* target) {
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
    double hr = half_rate(h, state, i);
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
    /* C_A at the step's midpoint velocity (one predictor pass): the Coriolis and Munk terms
       trade energy between the axes, and evaluated at the step's start they would gain
       energy at first order in the timestep (2.5 % in 5 s for a tumbling 6:2:1 ellipsoid,
       against 0.1 % with this midpoint) */
    double mass[6], add[6], mid[6];
    for (int a = 0; a < 3; a++) {
      mass[a] = m->body_mass[id];
      mass[3 + a] = m->body_inertia[3 * id + a];
    }
    for (int a = 0; a < 6; a++) {
      add[a] = phi * b->added[a];
      mid[a] = nu[a];
    }
    double dt2 = midpoint_step(m);
    for (int pass = 0; pass < 2; pass++) {
      double* wm = mid + 3;
      for (int a = 0; a < 3; a++) {
        mv[a] = add[a] * mid[a];
        mw[a] = add[3 + a] * wm[a];
      }
      hv_cross(c1, wm, mv);
      hv_cross(c2, wm, mw);
      hv_cross(c3, mid, mv);
      for (int a = 0; a < 3; a++) {
        /* -1/2 dM_A/dt nu at the midpoint: implicit while the added mass grows (entering, it
           acts as a damper, stiff for a light flat body), explicit while it shrinks */
        double kv = hr * b->added[a], kw = hr * b->added[3 + a];
        double iv = kv > 0.0 ? kv * dt2 : 0.0, iw = kw > 0.0 ? kw * dt2 : 0.0;
        double dv = kv > 0.0 ? kv * (nu[a] + dt2 * nudot[a]) : kv * mid[a];
        double dw = kw > 0.0 ? kw * (nu[3 + a] + dt2 * nudot[3 + a]) : kw * wm[a];
        fl[a] = -(add[a] * nudot[a] + c1[a] + dv) / (1.0 + (add[a] + iv) / mass[a]);
        tl[a] = mass[3 + a] > 0.0 ? -(add[3 + a] * nudot[3 + a] + c2[a] + c3[a] + dw) /
                                        (1.0 + (add[3 + a] + iw) / mass[3 + a])
                                  : 0.0;
      }
      if (pass) break;
      for (int a = 0; a < 3; a++) {
        mid[a] = nu[a] + dt2 * (nudot[a] + fl[a] / mass[a]);
        mid[3 + a] = nu[3 + a] + dt2 * (nudot[3 + a] + (mass[3 + a] > 0.0 ? tl[a] / mass[3 + a] : 0.0));
      }
    }
    double fw[3], tw[3];
    hv_mul(fw, ri, fl);
    hv_mul(tw, ri, tl);
    hydro_apply(m, d, b, fw, tw, com, target);
  }
}

/* the Coriolis-centripetal forces of added mass at body velocity nu = [v, w] (inertial
   frame, relative to the water): [w x (M_v v); w x (M_w w) + v x (M_v v)] */
static void coriolis(const double* add, const double* nu, double* c) {
  double mv[3], mw[3], c3[3];
  for (int a = 0; a < 3; a++) {
    mv[a] = add[a] * nu[a];
    mw[a] = add[3 + a] * nu[3 + a];
  }
  hv_cross(c, nu + 3, mv);
  hv_cross(c + 3, nu + 3, mw);
  hv_cross(c3, nu, mv);
  for (int a = 0; a < 3; a++) c[3 + a] += c3[a];
}

/* F = r + S y with (I + S G S) y = -S G r and r = -M_A acc0 - C (Q holds the factor) */
static void solve(int n6, const double* G, const double* Q, const double* s, const double* add,
                  const double* acc0, const double* c, double* r, double* rhs, double* y,
                  double* force) {
  for (int a = 0; a < n6; a++) r[a] = -add[a] * acc0[a] - c[a];
  for (int a = 0; a < n6; a++) {
    double gr = 0.0;
    for (int b = 0; b < n6; b++) gr += G[a * n6 + b] * r[b];
    rhs[a] = -s[a] * gr;
  }
  mju_cholSolve(y, Q, rhs, n6);
  for (int a = 0; a < n6; a++) force[a] = r[a] + s[a] * y[a];
}

/* the general case: bodies coupled through the mass matrix (articulated, or with armature) */
void hydro_added_mass(const mjModel* m, mjData* d, hydro_instance* h, const mjtNum* state,
                      int early, mjtNum* target) {
  int nv = m->nv, n6 = 6 * h->nadded;
  double* A = h->work;     /* n6 x nv: nudot = A qacc + beta */
  double* Y = A + n6 * nv; /* n6 x nv: M^-1 A' */
  double* G = Y + n6 * nv; /* n6 x n6: A M^-1 A' */
  double* Q = G + n6 * n6; /* n6 x n6: I + S G S, then its Cholesky factor */
  double* f = Q + n6 * n6;
  double* a0 = f + nv;
  double* acc0 = a0 + nv; /* n6 each from here */
  double* nu = acc0 + n6;
  double* add = nu + n6;
  double* s = add + n6;
  double* c = s + n6;
  double* r = c + n6;
  double* rhs = r + n6;
  double* y = rhs + n6;
  double* force = y + n6;
  double* slam = force + n6; /* n6: 1/2 dM_A/dt per axis, the immersion's rate */
  double* jp = slam + n6; /* 3 x nv, then the jacobian derivative */
  double* jr = jp + 3 * nv;
  double* bias = jr + 3 * nv;
  if (early) { /* in the passive stage MuJoCo has not computed qfrc_bias yet */
    mj_rne(m, d, 0, bias);
    smooth_force(m, d, bias, f);
  } else {
    smooth_force(m, d, d->qfrc_bias, f);
  }
  if (h->all_lone) {
    added_mass_lone(m, d, h, state, f, target);
    return;
  }
  mj_solveM(m, d, a0, f, 1);
  int k = 0;
  for (int i = 0; i < h->nbody; i++) {
    const hydro_body* b = h->body + i;
    int any = 0;
    for (int j = 0; j < 6; j++) any |= b->added[j] > 0.0;
    if (!any) continue;
    const mjtNum* com = d->xipos + 3 * b->id;
    const mjtNum* rot = d->ximat + 9 * b->id;
    double frac = state[i * OUT_BODY_WIDTH + OUT_FRACTION];
    double phi = frac + (1.0 - frac) * h->env.rho_air / h->env.rho_water;
    double* Ak = A + 6 * k * nv;
    mj_jac(m, d, jp, jr, com, b->id);
    for (int col = 0; col < nv; col++) { /* rows: R' jacp, R' jacr */
      for (int a = 0; a < 3; a++) {
        Ak[a * nv + col] =
            rot[a] * jp[col] + rot[3 + a] * jp[nv + col] + rot[6 + a] * jp[2 * nv + col];
        Ak[(3 + a) * nv + col] =
            rot[a] * jr[col] + rot[3 + a] * jr[nv + col] + rot[6 + a] * jr[2 * nv + col];
      }
    }
    double vw[6], vel[6], ul[3], al[3], dp[3] = {0, 0, 0}, dr[3] = {0, 0, 0};
    hydro_velocity(m, d, b, vw); /* [omega, v] at the CoM, world, then inertial frame */
    hv_mult(vel, rot, vw);
    hv_mult(vel + 3, rot, vw + 3);
    mj_jacDot(m, d, jp, jr, com, b->id);
    for (int a = 0; a < 3; a++) {
      for (int col = 0; col < nv; col++) {
        dp[a] += jp[a * nv + col] * d->qvel[col];
        dr[a] += jr[a * nv + col] * d->qvel[col];
      }
    }
    hv_mult(ul, rot, h->flow + 6 * i);
    hv_mult(al, rot, h->flow + 6 * i + 3);
    double bl[3], br[3], x1[3], x2[3];
    hv_mult(bl, rot, dp);
    hv_mult(br, rot, dr);
    hv_cross(x1, vel, vel + 3); /* d/dt (R' v) = R' a - omega x (R' v) */
    hv_cross(x2, vel, ul);      /* and the water's: d/dt (R' u) = R' du/dt - omega x (R' u) */
    double* ak = acc0 + 6 * k;
    for (int a = 0; a < 3; a++) {
      ak[a] = bl[a] - x1[a] - al[a] + x2[a];
      ak[3 + a] = br[a];
      nu[6 * k + a] = vel[3 + a] - ul[a];
      nu[6 * k + 3 + a] = vel[a];
    }
    for (int a = 0; a < 6; a++) {
      for (int col = 0; col < nv; col++) ak[a] += Ak[a * nv + col] * a0[col];
      add[6 * k + a] = phi * b->added[a];
      slam[6 * k + a] = half_rate(h, state, i) * b->added[a];
      s[6 * k + a] = sqrt(add[6 * k + a]);
    }
    k++;
  }
  mj_solveM(m, d, Y, A, n6);
  for (int a = 0; a < n6; a++) {
    for (int b = 0; b < n6; b++) {
      double g = 0.0;
      for (int v = 0; v < nv; v++) g += A[a * nv + v] * Y[b * nv + v];
      G[a * n6 + b] = g;
    }
  }
  for (int a = 0; a < n6; a++) {
    for (int b = 0; b < n6; b++) Q[a * n6 + b] = s[a] * G[a * n6 + b] * s[b] + (a == b);
  }
  mju_cholFactor(Q, n6, 0.0);
  /* as for a lone body: C_A at the midpoint velocity, from one predictor pass */
  for (int kk = 0; kk < h->nadded; kk++) coriolis(add + 6 * kk, nu + 6 * kk, c + 6 * kk);
  for (int a = 0; a < n6; a++) c[a] += slam[a] * nu[a];
  solve(n6, G, Q, s, add, acc0, c, r, rhs, y, force);
  double dt2 = midpoint_step(m);
  for (int a = 0; a < n6; a++) {
    double gf = 0.0;
    for (int b = 0; b < n6; b++) gf += G[a * n6 + b] * force[b];
    rhs[a] = nu[a] + dt2 * (acc0[a] + gf); /* the midpoint velocity */
  }
  for (int kk = 0; kk < h->nadded; kk++) coriolis(add + 6 * kk, rhs + 6 * kk, c + 6 * kk);
  for (int a = 0; a < n6; a++) c[a] += slam[a] * rhs[a];
  solve(n6, G, Q, s, add, acc0, c, r, rhs, y, force);
  k = 0;
  for (int i = 0; i < h->nbody && k < h->nadded; i++) {
    const hydro_body* b = h->body + i;
    int any = 0;
    for (int j = 0; j < 6; j++) any |= b->added[j] > 0.0;
    if (!any) continue;
    const mjtNum* rot = d->ximat + 9 * b->id;
    double fw[3], tw[3];
    hv_mul(fw, rot, force + 6 * k);
    hv_mul(tw, rot, force + 6 * k + 3);
    hydro_apply(m, d, b, fw, tw, d->xipos + 3 * b->id, target);
    k++;
  }
}

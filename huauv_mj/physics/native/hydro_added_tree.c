/* huauv.fluid's added mass for bodies coupled through the mass matrix (articulated, or with
   armature): hydro_added.c's solve, along MuJoCo's tree.

   MuJoCo's cdof are the dofs' motion axes s = [omega; v] (v: the velocity of the point at
   the tree's subtree CoM c, world axes), and a body's motion is the sum of its chain's: its
   twist at the CoM in its inertial frame, nu = [v; omega], is A q = T (sum_chain cdof_j q_j)
   with T the map below (r = com - c), its acceleration A qacc + beta with
   beta = T (sum_chain cdof_dot_j qvel_j) (the classical acceleration's omega x v is the
   frame's own, d/dt R'v = R'a - omega x R'v: the two cancel). So
   A_k' X_k A_k = C_k' (T_k' X_k T_k) C_k, C_k the chain's cdof: the added mass is a 6 x 6
   inertia of body k in the tree's frame, H = M + sum_k A_k' X_k A_k has the mass matrix's
   own sparsity (a dof and its ancestors), and it is built, factored and solved along the
   tree as MuJoCo builds M (composite inertias, mj_crb) and factors it (L'DL, its legacy
   mj_factorI): H is held in a dense nv x nv array, but only a dof's entries at itself and
   its ancestors are built, factored and read. */

#include <string.h>

#include "hydro.h"

/* an added-mass body's row of the general case's scratch: T, X, beta, nu, mid, c, F, X beta +
   K+ nu; and each MuJoCo body's: its subtree's added inertia Y (c-frame), whether that is
   nonzero, and a motion or a force passed down or up the tree */
enum { ROW_T = 0, ROW_X = 36, ROW_BETA = 72, ROW_NU = 78, ROW_MID = 84, ROW_C = 90,
       ROW_F = 96, ROW_FIXED = 102, ADDED_ROW = 108 };
enum { TREE_Y = 0, TREE_ANY = 36, TREE_S = 37, ADDED_TREE = 43 };

/* T: s = [omega; v] at c (world) to nu = [v; omega] at the CoM (inertial frame, rot its
   axes): [R' (-[r]x), R'; R', 0] */
static void twist_map(const mjtNum* rot, const double r[3], double* T) {
  for (int i = 0; i < 3; i++) {
    double a = rot[i], b = rot[3 + i], c = rot[6 + i]; /* row i of R' */
    T[6 * i] = c * r[1] - b * r[2];
    T[6 * i + 1] = a * r[2] - c * r[0];
    T[6 * i + 2] = b * r[0] - a * r[1];
    for (int j = 0; j < 3; j++) {
      T[6 * i + 3 + j] = T[6 * (3 + i) + j] = rot[3 * j + i];
      T[6 * (3 + i) + 3 + j] = 0.0;
    }
  }
}

static void mul6(const double* T, const double* x, double* y) { /* y = T x */
  for (int i = 0; i < 6; i++) {
    double s = 0.0;
    for (int j = 0; j < 6; j++) s += T[6 * i + j] * x[j];
    y[i] = s;
  }
}

static void mul6t(const double* T, const double* x, double* y) { /* y = T' x */
  for (int i = 0; i < 6; i++) {
    double s = 0.0;
    for (int j = 0; j < 6; j++) s += T[6 * j + i] * x[j];
    y[i] = s;
  }
}

/* y += T' x T, a body's 6 x 6 x as an inertia in its tree's frame (T's lower right block
   is zero, and the products skip it) */
static void tree_inertia(const double* T, const double* x, double* y) {
  double z[36]; /* x T */
  for (int a = 0; a < 6; a++) {
    for (int l = 0; l < 3; l++) {
      double s = 0.0;
      for (int j = 0; j < 6; j++) s += x[6 * a + j] * T[6 * j + l];
      z[6 * a + l] = s;
    }
    for (int l = 3; l < 6; l++) {
      double s = 0.0;
      for (int j = 0; j < 3; j++) s += x[6 * a + j] * T[6 * j + l];
      z[6 * a + l] = s;
    }
  }
  for (int a = 0; a < 6; a++) {
    int n = a < 3 ? 6 : 3;
    for (int l = 0; l < 6; l++) {
      double s = 0.0;
      for (int j = 0; j < n; j++) s += T[6 * j + a] * z[6 * j + l];
      y[6 * a + l] += s;
    }
  }
}

/* s[b] = s[parent] + sum over b's dofs of axis_j q_j, every body from the world's zero down */
static void down(const mjModel* m, const mjtNum* axis, const double* q, double* s) {
  for (int i = 0; i < 6; i++) s[i] = 0.0;
  for (int b = 1; b < m->nbody; b++) {
    double* sb = s + 6 * b;
    const double* sp = s + 6 * m->body_parentid[b];
    for (int i = 0; i < 6; i++) sb[i] = sp[i];
    for (int j = m->body_dofadr[b]; j < m->body_dofadr[b] + m->body_dofnum[b]; j++) {
      for (int i = 0; i < 6; i++) sb[i] += axis[6 * j + i] * q[j];
    }
  }
}

/* w[b] += w[child] for every child, from the leaves up: each body's subtree's sum (width 6 or
   36); any[b] (or NULL): whether any of it is nonzero */
static void up(const mjModel* m, int width, double* w, double* any) {
  for (int b = m->nbody - 1; b > 0; b--) {
    int p = m->body_parentid[b];
    if (p <= 0 || (any && any[b] == 0.0)) continue;
    for (int i = 0; i < width; i++) w[width * p + i] += w[width * b + i];
    if (any) any[p] = 1.0;
  }
}

/* q = sum_k A_k' g_k, g_k each added-mass body's 6-vector at its row's field (its frame):
   C_k' (T_k' g_k), each body's wrench summed up the tree (sv: 6 each MuJoCo body) */
static void onto_dofs(const mjModel* m, const mjData* d, const hydro_instance* h,
                      const double* row, int field, double* sv, double* q) {
  memset(sv, 0, sizeof(double) * 6 * m->nbody);
  for (int i = 0, k = 0; i < h->nbody; i++) {
    const hydro_body* b = h->body + i;
    if (!hydro_body_added(b)) continue;
    const double* rk = row + ADDED_ROW * k++;
    double w[6];
    mul6t(rk + ROW_T, rk + field, w);
    for (int a = 0; a < 6; a++) sv[6 * b->id + a] += w[a];
  }
  up(m, 6, sv, NULL);
  for (int j = 0; j < m->nv; j++) {
    const mjtNum* cj = d->cdof + 6 * j;
    const double* w = sv + 6 * m->dof_bodyid[j];
    double s = 0.0;
    for (int a = 0; a < 6; a++) s += cj[a] * w[a];
    q[j] = s;
  }
}

/* H = L' D L in place along the dof tree (L unit lower, in H's lower triangle; D on the
   diagonal; MuJoCo's legacy mj_factorI): 0 where a pivot is not positive */
static int tree_factor(const mjModel* m, double* H, int nv) {
  const int* parent = m->dof_parentid;
  for (int k = nv - 1; k >= 0; k--) {
    double dk = H[k * nv + k];
    if (!(dk > 0.0)) return 0;
    for (int i = parent[k]; i >= 0; i = parent[i]) {
      double a = H[k * nv + i] / dk;
      for (int j = i; j >= 0; j = parent[j]) H[i * nv + j] -= a * H[k * nv + j];
      H[k * nv + i] = a;
    }
  }
  return 1;
}

/* x = H^-1 x from tree_factor's L and D (MuJoCo's legacy mj_solveLD) */
static void tree_solve(const mjModel* m, const double* H, int nv, double* x) {
  const int* parent = m->dof_parentid;
  for (int k = nv - 1; k >= 0; k--) {
    for (int i = parent[k]; i >= 0; i = parent[i]) x[i] -= H[k * nv + i] * x[k];
  }
  for (int k = 0; k < nv; k++) x[k] /= H[k * nv + k];
  for (int k = 0; k < nv; k++) {
    for (int i = parent[k]; i >= 0; i = parent[i]) x[k] -= H[k * nv + i] * x[i];
  }
}

size_t hydro_added_work(const mjModel* m, int nadded) {
  return (size_t)nadded * ADDED_ROW + (size_t)m->nbody * ADDED_TREE + (size_t)m->nv * m->nv +
         3 * (size_t)m->nv;
}

/* the scratch's last 3 nv: the other forces f, the tree's qacc, and the bias (early) */
double* hydro_added_scratch(const mjModel* m, hydro_instance* h) {
  return h->work + (size_t)h->nadded * ADDED_ROW + (size_t)m->nbody * ADDED_TREE +
         (size_t)m->nv * m->nv;
}

/* the general case: bodies coupled through the mass matrix (articulated, or with armature),
   solved in joint space, with the added mass in the mass matrix:
     (M + sum_k A_k' X_k A_k) qacc = f - sum_k A_k' (X_k beta_k + c_k),
     F_k = -(X_k (A_k qacc + beta_k) + c_k),
   X_k = M_A,k + dt/2 K+_k, c_k = C_A(nu_mid) nu_mid + K+ nu + K- nu_mid (hydro_added.c),
   with one factorization along the tree for both passes. f: every other force (hydro_added.c's
   smooth force). */
void hydro_added_tree(const mjModel* m, mjData* d, hydro_instance* h, const double* f,
                      mjtNum* target) {
  int nv = m->nv;
  double* row = h->work; /* ADDED_ROW each added-mass body */
  double* tree = row + (size_t)h->nadded * ADDED_ROW; /* by field, each MuJoCo body */
  double* Y = tree + TREE_Y * m->nbody;
  double* any = tree + TREE_ANY * m->nbody;
  double* sv = tree + TREE_S * m->nbody;
  double* H = tree + ADDED_TREE * m->nbody; /* nv x nv: M + sum A' X A, then its factor */
  double* qacc = H + (size_t)nv * nv + nv;
  double dt2 = hydro_midpoint_step(m);
  memset(tree, 0, sizeof(double) * ADDED_TREE * m->nbody);
  down(m, d->cdof_dot, d->qvel, sv); /* each body's acceleration at qacc = 0 */
  for (int i = 0, k = 0; i < h->nbody; i++) {
    const hydro_body* b = h->body + i;
    if (!hydro_body_added(b)) continue;
    double* rk = row + ADDED_ROW * k++;
    double *T = rk + ROW_T, *x = rk + ROW_X, *beta = rk + ROW_BETA, *nu = rk + ROW_NU;
    const mjtNum* com = hydro_com(d, h, b);
    const mjtNum* rot = hydro_imat(d, h, b);
    const mjtNum* c = d->subtree_com + 3 * m->body_rootid[b->id];
    double r[3] = {com[0] - c[0], com[1] - c[1], com[2] - c[2]};
    twist_map(rot, r, T);
    double vw[6], vel[6], ul[3], al[3], x2[3];
    hydro_velocity(m, d, h, b, vw); /* [omega, v] at the CoM, world, then inertial frame */
    hv_mult(vel, rot, vw);
    hv_mult(vel + 3, rot, vw + 3);
    hv_mult(ul, rot, h->flow + 6 * i);
    hv_mult(al, rot, h->flow + 6 * i + 3);
    hv_cross(x2, vel, ul); /* the water's: d/dt (R' u) = R' du/dt - omega x (R' u) */
    mul6(T, sv + 6 * b->id, beta);
    for (int a = 0; a < 3; a++) {
      beta[a] += x2[a] - al[a];
      nu[a] = vel[3 + a] - ul[a];
      nu[3 + a] = vel[a];
    }
    const double* mix = h->amix + AMIX_WIDTH * i;
    for (int a = 0; a < 36; a++) x[a] = mix[a] + dt2 * mix[AMIX_KPOS + a];
    tree_inertia(T, x, Y + 36 * b->id);
    any[b->id] = 1.0;
    hydro_added_fixed(x, beta, mix + AMIX_KPOS, nu, 1, rk + ROW_FIXED); /* X beta + K+ nu */
    memcpy(rk + ROW_MID, nu, 6 * sizeof(double)); /* the midpoint's: nu to start with */
  }
  up(m, 36, Y, any);
  mj_fullM(m, d, H);
  for (int r = 0; r < nv; r++) { /* H_rc += cdof_r' Y cdof_c, c = r and its ancestors */
    int b = m->dof_bodyid[r];
    if (any[b] == 0.0) continue;
    const double* yb = Y + 36 * b;
    const mjtNum* cr = d->cdof + 6 * r;
    double g[6];
    mul6t(yb, cr, g);
    for (int c = r; c >= 0; c = m->dof_parentid[c]) {
      const mjtNum* cc = d->cdof + 6 * c;
      double s = 0.0;
      for (int a = 0; a < 6; a++) s += g[a] * cc[a];
      H[r * nv + c] += s;
    }
  }
  if (!tree_factor(m, H, nv)) return;
  for (int pass = 0; pass < 2; pass++) {
    memset(sv, 0, sizeof(double) * 6 * m->nbody);
    for (int i = 0, k = 0; i < h->nbody; i++) {
      const hydro_body* b = h->body + i;
      if (!hydro_body_added(b)) continue;
      double* rk = row + ADDED_ROW * k++;
      const double* mix = h->amix + AMIX_WIDTH * i;
      /* X beta + c */
      hydro_added_known(rk + ROW_FIXED, mix, mix + AMIX_KNEG, rk + ROW_MID, 1, rk + ROW_C);
    }
    onto_dofs(m, d, h, row, ROW_C, sv, qacc);
    for (int j = 0; j < nv; j++) qacc[j] = f[j] - qacc[j];
    tree_solve(m, H, nv, qacc);
    down(m, d->cdof, qacc, sv);
    for (int i = 0, k = 0; i < h->nbody; i++) { /* F = -(X (A qacc) + X beta + c) */
      const hydro_body* b = h->body + i;
      if (!hydro_body_added(b)) continue;
      double* rk = row + ADDED_ROW * k++;
      const double *x = rk + ROW_X, *beta = rk + ROW_BETA, *nu = rk + ROW_NU, *ck = rk + ROW_C;
      double *mid = rk + ROW_MID, *force = rk + ROW_F, aq[6];
      mul6(rk + ROW_T, sv + 6 * b->id, aq);
      for (int a = 0; a < 6; a++) {
        double s = ck[a];
        for (int l = 0; l < 6; l++) s += x[6 * a + l] * aq[l];
        force[a] = -s;
        if (!pass) mid[a] = nu[a] + dt2 * (aq[a] + beta[a]); /* the midpoint */
      }
    }
  }
  onto_dofs(m, d, h, row, ROW_F, sv, qacc);
  for (int j = 0; j < nv; j++) target[j] += qacc[j];
}

/* huauv.fluid's passive stage: buoyancy, drag by medium and the matched disturbance, added
   to qfrc_passive (the plugin's README.md, beside this file, has every equation; the rotors'
   gyroscopic torque is the actuator stage's, hydro_actuate.c).

   Frames: a body's "inertial frame" is MuJoCo's, centred on its CoM (xipos) along its
   principal axes (ximat), or, for a body with welded descendants with mass, that of the
   rigid whole they make (hydro_com, hydro_imat); drag coefficients and added mass are given
   per inertial axis.

   * immersion. blend (eq. 5 of Khatri et al. 2023): s = clip((w - (z - eta)) / 2w, 0, 1) at
     the CoM, rho = rho_a + s (rho_w - rho_a); the buoyancy -rho V g acts at the configured
     centre of buoyancy. geometric: each geom is cut by the water plane tangent to the
     surface above its centre; the water's share -rho_w V_sub g acts at the submerged
     centroid and the air's -rho_a (V - V_sub) g at the dry part's.
   * drag: per inertial axis j, with f the submerged fraction (s in blend mode) and v_w, v_a the
     velocities relative to the water (current, shear, wave orbits) and to the wind,
     k_w = rho_w f D_w,j |v_w| / 2, k_a = rho_a (1 - f) D_a,j |v_a| / 2 and
     F_j = -(k_w v_w,j + k_a v_a,j) / (1 + (k_w + k_a) dt / m_j): the exact decay over one
     step with the drag frozen, which never reverses a velocity (m_j includes added mass).
     The angular drag is the same with D_zeta, omega and the moments of inertia.
   * disturbance: Lambda(t) = b + a sin(f t) on all six channels, as m Lambda along world x,
     y, z and I_j Lambda about the inertial axes (the paper's matched uncertainty). */

#include <math.h>
#include <string.h>

#include "hydro.h"

/* the rotation E = exp(s [omega]) over s seconds at angular velocity omega (Rodrigues):
   E = I + sin(th) K + (1 - cos(th)) K^2, K = [k]x, k = omega / |omega|, th = |omega| s */
static void rotation(const double omega[3], double s, double e[9]) {
  double w = hv_norm(omega), th = w * s, k[3] = {0.0, 0.0, 0.0};
  if (w > 0.0) k[0] = omega[0] / w, k[1] = omega[1] / w, k[2] = omega[2] / w;
  double sn = sin(th), cs = 1.0 - cos(th);
  /* K^2 = k k' - I */
  e[0] = 1.0 + cs * (k[0] * k[0] - 1.0), e[4] = 1.0 + cs * (k[1] * k[1] - 1.0);
  e[8] = 1.0 + cs * (k[2] * k[2] - 1.0);
  e[1] = -sn * k[2] + cs * k[0] * k[1], e[3] = sn * k[2] + cs * k[0] * k[1];
  e[2] = sn * k[1] + cs * k[0] * k[2], e[6] = -sn * k[1] + cs * k[0] * k[2];
  e[5] = -sn * k[0] + cs * k[1] * k[2], e[7] = sn * k[0] + cs * k[1] * k[2];
}

/* a pose p, R moved rigidly for s seconds at the velocity vel = [omega, v] of the point c,
   e = rotation(omega, s) about c, which itself moves by s v: p' = c + s v + E (p - c),
   R' = E R (R may be NULL) */
static void moved(const double* p, const double* rot, const double c[3], const double vel[6],
                  const double e[9], double s, double po[3], double ro[9]) {
  double rel[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]}, er[3];
  hv_mul(er, e, rel);
  for (int i = 0; i < 3; i++) po[i] = c[i] + s * vel[3 + i] + er[i];
  if (!rot) return;
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      ro[3 * i + j] = e[3 * i] * rot[j] + e[3 * i + 1] * rot[3 + j] + e[3 * i + 2] * rot[6 + j];
    }
  }
}

static double immerse(const mjModel* m, const mjData* d, const hydro_instance* h,
                      const hydro_body* b, double eta_c, double cb[3], const double* vel,
                      double s, double* area, double* rec);

static int b_added(const hydro_instance* h, const hydro_body* b) {
  return (h->terms & HYDRO_ADDED_MASS) && hydro_body_added(b);
}

/* df/dt, the submerged fraction's rate along the body's motion (the added mass's rate of
   change) over this step: f with the body moved rigidly one step on at its velocity and the
   surface one step later (blend: the CoM's band), less f now; a difference centred on the
   step's midpoint, where the added mass takes its velocity */
static double fraction_rate(const mjModel* m, const mjData* d, hydro_instance* h,
                            const hydro_body* b, const double vel[6], double frac, double dt) {
  double cb[3], grad[2], c[3], next;
  const mjtNum* com = hydro_com(d, h, b);
  if (h->mode == HYDRO_GEOMETRIC && (frac <= 0.0 || frac >= 1.0)) {
    /* wholly in one medium: it stays there for the step if its geoms' bounding spheres stay
       clear of every height the surface can take */
    double lo = INFINITY, hi = -INFINITY, rad = 0.0;
    for (int k = 0; k < b->ngeom; k++) {
      int g = h->geoms[b->geomadr + k];
      const mjtNum* gp = d->geom_xpos + 3 * g;
      double rb = m->geom_rbound[g], dx = gp[0] - com[0], dy = gp[1] - com[1], dz = gp[2] - com[2];
      rad = hv_fmax(rad, sqrt(dx * dx + dy * dy + dz * dz) + rb);
      lo = hv_fmin(lo, gp[2] - rb);
      hi = hv_fmax(hi, gp[2] + rb);
    }
    double w = sqrt(vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]);
    double move = dt * (fabs(vel[5]) + w * rad) + 1e-9;
    double top = h->env.surface + h->env.reach, bottom = h->env.surface - h->env.reach;
    if (lo - move > top || hi + move < bottom) {
      for (int k = 0; b->geomadded && k < b->ngeom; k++) {
        h->gnow[GNOW_WIDTH * (b->geomadr + k) + GNOW_RATE] = 0.0;
      }
      return 0.0;
    }
  }
  for (int i = 0; i < 3; i++) c[i] = com[i] + dt * vel[3 + i]; /* the CoM one step on */
  double eta = hydro_surface_at(h, c[0], c[1], d->time + dt, grad);
  if (h->mode == HYDRO_BLEND) {
    double x = (h->blend_width - (c[2] - eta)) / (2.0 * h->blend_width);
    next = x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
  } else {
    double* rec = b->geomadded ? h->gnow + GNOW_WIDTH * b->geomadr : NULL;
    double v = immerse(m, d, h, b, eta, cb, vel, dt, NULL, rec);
    next = b->volume > 0.0 ? hv_fmin(v / b->volume, 1.0) : 0.0;
    for (int k = 0; rec && k < b->ngeom; k++) { /* each geom's own rate */
      double* gk = rec + GNOW_WIDTH * k;
      gk[GNOW_RATE] = (gk[GNOW_RATE] - gk[GNOW_FRACTION]) / dt;
    }
  }
  return (next - frac) / dt;
}

/* submerged volume and its centroid (world) of body b's geoms, with the body where it will
   be s seconds on at its velocity vel ([omega, v] at the CoM; s = 0: where it is). rec (or
   NULL), the body's rows of gnow: s = 0 records each geom's fraction and submerged centroid,
   s > 0 its fraction then in the GNOW_RATE slot. area (or NULL) gets the waterplane area
   [m^2]: each cut geom's submerged volume with the surface 10 um higher, less its own, over
   10 um */
static double immerse(const mjModel* m, const mjData* d, const hydro_instance* h,
                      const hydro_body* b, double eta_c, double cb[3], const double* vel,
                      double s, double* area, double* rec) {
  const hydro_env* e = &h->env;
  const mjtNum* com = hydro_com(d, h, b);
  double vol = 0.0, mom[3] = {0.0, 0.0, 0.0}, t = d->time + s, pm[3], rm[9], c0[3];
  double erot[9];
  const double lift = 1e-5;
  if (area) *area = 0.0;
  for (int i = 0; i < 3; i++) c0[i] = com[i] + (s != 0.0 ? s * vel[3 + i] : 0.0);
  if (s != 0.0) rotation(vel, s, erot);
  for (int k = 0; k < b->ngeom; k++) {
    int g = h->geoms[b->geomadr + k];
    const mjtNum* gp = d->geom_xpos + 3 * g;
    const mjtNum* gr = d->geom_xmat + 9 * g;
    if (s != 0.0) {
      moved(gp, gr, com, vel, erot, s, pm, rm);
      gp = pm, gr = rm;
    }
    const double* full = h->full + 4 * (b->geomadr + k);
    double rb = m->geom_rbound[g], v, cl[3], cw[3];
    /* under the geom the surface is within slope * (its distance + rb) of eta at the CoM */
    double up[3] = {gr[6], gr[7], gr[8]}, dx = gp[0] - c0[0], dy = gp[1] - c0[1];
    double near = e->slope * (sqrt(dx * dx + dy * dy) + rb);
    double* out = rec ? rec + GNOW_WIDTH * k : NULL;
    if (out) out[s != 0.0 ? GNOW_RATE : GNOW_FRACTION] = 0.0;
    if (out && s == 0.0) hv_mul(out + GNOW_CENTROID, gr, full + 1);
    if (out && s == 0.0) {
      for (int i = 0; i < 3; i++) out[GNOW_CENTROID + i] += gp[i];
    }
    /* wholly above the water, or below it: by its bounding sphere where that settles it
       (it holds the geom's extent ez along any direction, with room for ez's rounding), else
       by ez, hydro_geom_extent's (the same answer wherever the sphere gives one) */
    double top = eta_c + near + 1e-12, bottom = eta_c - near - 1e-12, rs = rb * (1.0 + 1e-9);
    int above = gp[2] - rs > top, below = gp[2] + rs < bottom;
    if (!above && !below) {
      double ez = hydro_geom_extent(m, g, up);
      above = gp[2] - ez > top;
      below = !above && gp[2] + ez < bottom;
    }
    if (above) continue;
    if (below) {
      v = full[0];
      for (int i = 0; i < 3; i++) cl[i] = full[1 + i];
    } else {
      double grad[2], eta = hydro_surface_at(h, gp[0], gp[1], t, grad);
      double n[3] = {-grad[0], -grad[1], 1.0}, nl[3];
      mju_normalize3(n);
      double delta = n[2] * (eta - gp[2]);
      if (delta <= -rb) continue;
      hv_mult(nl, gr, n);
      double ext = delta >= rb ? rb : hydro_geom_extent(m, g, nl); /* the support along n */
      if (delta <= -ext) continue;
      if (delta >= ext) {
        v = full[0];
        for (int i = 0; i < 3; i++) cl[i] = full[1 + i];
      } else {
        int type = m->geom_type[g];
        if (area && (type == mjGEOM_BOX || type == mjGEOM_MESH)) { /* its cut's area, x n_z */
          double cap;
          v = hydro_clip_geom_cap(m, h->hull, g, nl, delta, cl, &cap);
          *area += cap * n[2];
        } else {
          v = hydro_clip_geom(m, h->hull, g, nl, delta, cl);
        }
        if (area && type != mjGEOM_BOX && type != mjGEOM_MESH) {
          double c2[3];
          *area += (hydro_clip_geom(m, h->hull, g, nl, delta + n[2] * lift, c2) - v) / lift;
        }
      }
    }
    hv_mul(cw, gr, cl);
    vol += v;
    for (int i = 0; i < 3; i++) mom[i] += v * (gp[i] + cw[i]);
    if (out) {
      out[s != 0.0 ? GNOW_RATE : GNOW_FRACTION] = full[0] > 0.0 ? hv_fmin(v / full[0], 1.0) : 0.0;
      if (s == 0.0 && v > 0.0) {
        for (int i = 0; i < 3; i++) out[GNOW_CENTROID + i] = gp[i] + cw[i];
      }
    }
  }
  for (int i = 0; i < 3; i++) cb[i] = vol > 0.0 ? mom[i] / vol : 0.0;
  return vol;
}

/* the water's motion that this step's terms read, in one pass (hydro_water_motions): with
   geoms, the velocity at each wet geom's submerged centroid and, with inertia, its
   acceleration (for the waves' inertia force and the geoms' drag, hydro_drag.c); with
   moving, the velocity at the CoM into uw[0..3) and, with added mass, its acceleration into
   uw[3..6) (the drag's and the added mass's); without, uw is zero */
static void flows(const hydro_instance* h, const hydro_body* b, double t, int geoms,
                  int inertia, const mjtNum* com, int moving, double* uw) {
  double p[HYDRO_POINTS][3], v[HYDRO_POINTS][3], a[HYDRO_POINTS][3];
  int at[HYDRO_POINTS], n = 0, acc = (geoms && inertia) || (moving && h->nadded);
  if (!moving) uw[0] = uw[1] = uw[2] = uw[3] = uw[4] = uw[5] = 0.0;
  for (int k = -1; k < b->ngeom; k++) { /* k = -1: the CoM */
    const double* gn = k < 0 ? NULL : h->gnow + GNOW_WIDTH * (b->geomadr + k);
    if (k < 0 ? moving : geoms && gn[GNOW_FRACTION] > 0.0) {
      for (int i = 0; i < 3; i++) p[n][i] = k < 0 ? com[i] : gn[GNOW_CENTROID + i];
      at[n++] = k;
    }
    if (n == HYDRO_POINTS || (n && k == b->ngeom - 1)) {
      hydro_water_motions(&h->env, n, (const double(*)[3])p, t, v, acc ? a : NULL);
      for (int j = 0; j < n; j++) {
        int add = at[j] < 0 ? h->nadded : inertia;
        double* out = at[j] < 0 ? uw : h->gnow + GNOW_WIDTH * (b->geomadr + at[j]) + GNOW_FLOW;
        double* out_acc = at[j] < 0 ? uw + 3 : out + (GNOW_FLOW_ACC - GNOW_FLOW);
        for (int i = 0; i < 3; i++) out[i] = v[j][i];
        for (int i = 0; add && i < 3; i++) out_acc[i] = a[j][i];
      }
      n = 0;
    }
  }
}

/* the waves' inertia force (Froude-Krylov; Morison et al., J. Petroleum Technology 2(5),
   1950; Faltinsen, Sea Loads on Ships and Offshore Structures, 1990, ch. 2-3): each geom's
   submerged part, of volume V_k and centroid c_k, feels rho_w C V_k du/dt(c_k), du/dt the
   water's local acceleration there (C: wave_inertia, 1 for the linear wave's pressure). It is
   the dynamic pressure's gradient, -grad p_d = rho Du/Dt, over the submerged volume, taken at
   its centroid, and the buoyancy is the hydrostatic gradient's over the same volume, whose
   extent follows the local surface: their sum is the linear wave's pressure force on the
   wetted part, so nothing is counted twice (a vertical column of section A from depth T to
   eta: rho g A (T + eta) from the buoyancy, -rho g A eta (1 - e^{-kT}) from this force
   integrated over the column, together rho g A (T + a e^{-kT} cos psi), the linear pressure
   on its bottom). The centroid's value is that integral to leading order in k L, L the
   geom's size along the gradient: 0.7 % short at k L = 0.4, 4 % at 1, 15 % at 2 (a geom
   long against the wave should be split). With the added mass's -M_A (nudot - Du/Dt) a submerged sphere
   feels rho V (1 + C_a) Du/Dt. V_k and c_k follow the geom continuously through the
   surface, and so does the force. It is part of the pressure force: on with the buoyancy
   term. */
static void wave_inertia(const hydro_instance* h, const hydro_body* b, const mjtNum* com,
                         double force[3], double torque[3]) {
  for (int k = 0; k < b->ngeom; k++) {
    const double* gn = h->gnow + GNOW_WIDTH * (b->geomadr + k);
    double frac = gn[GNOW_FRACTION];
    if (frac <= 0.0) continue;
    double w = h->env.rho_water * h->wave_inertia * frac * h->full[4 * (b->geomadr + k)];
    const double* a = gn + GNOW_FLOW_ACC; /* flows' */
    double f[3], r[3], tq[3];
    for (int i = 0; i < 3; i++) {
      f[i] = w * a[i];
      r[i] = gn[GNOW_CENTROID + i] - com[i];
      force[i] += f[i];
    }
    hv_cross(tq, r, f);
    for (int i = 0; i < 3; i++) torque[i] += tq[i];
  }
}

/* heave radiation damping of a body that pierces the surface: the waves it makes carry its
   heave energy away. B = rho w^3 A^2 exp(-2 k T) / (2 g) at its heave natural frequency
   w^2 = rho g A / (m + a33), k = w^2 / g, A its waterplane area (dV_sub/d eta, the volume's
   change with the surface raised by 1e-5 m), T = V_sub / A its mean draft: the Haskind
   relation B33 = k |X3|^2 / (4 rho g c_g) in deep water (Newman, Marine Hydrodynamics, 1977,
   sec. 6.18) with the long-wave exciting force X3 = rho g A exp(-k T). The force
   -B (v_z - w_z), v_z the body's vertical velocity at its centre of buoyancy and w_z the
   water's there, acts at that centre, in the exact-decay form. */
static void radiation(const mjModel* m, const mjData* d, const hydro_instance* h,
                      const hydro_body* b, int row, const double vel[6], double area,
                      double vsub, const double cb[3], const double* g, double force[3],
                      double torque[3]) {
  const double rho = h->env.rho_water;
  double gz = -g[2], u[3], r[3], wr[3];
  if (gz <= 0.0 || vsub <= 0.0 || area <= 0.0) return;
  const mjtNum* ri = hydro_imat(d, h, b);
  const mjtNum* com = hydro_com(d, h, b);
  double a33 = 0.0, mass = b->mass;
  if (h->terms & HYDRO_ADDED_MASS) { /* world z in the inertial frame: ri's third row */
    const double* ma = h->amix + AMIX_WIDTH * row;
    for (int i = 0; i < 3; i++) {
      for (int j = 0; j < 3; j++) a33 += ri[6 + i] * ma[6 * i + j] * ri[6 + j];
    }
  }
  double w2 = rho * gz * area / (mass + a33), w = sqrt(w2), k = w2 / gz;
  double damp = rho * w2 * w * area * area * exp(-2.0 * k * vsub / area) / (2.0 * gz);
  for (int i = 0; i < 3; i++) r[i] = cb[i] - com[i];
  hv_cross(wr, vel, r);
  hydro_water_motion(&h->env, cb, d->time, u, NULL);
  double rel = vel[5] + wr[2] - u[2];
  double f[3] = {0.0, 0.0, -damp * rel / (1.0 + damp * m->opt.timestep / (mass + a33))}, tq[3];
  hv_cross(tq, r, f);
  for (int i = 0; i < 3; i++) force[i] += f[i], torque[i] += tq[i];
}

void hydro_passive(const mjModel* m, mjData* d, hydro_instance* h, mjtNum* state) {
  const hydro_env* env = &h->env;
  /* read live (a model edited after its data was made), and off with the gravity flag */
  static const mjtNum nog[3] = {0.0, 0.0, 0.0};
  const mjtNum* g = m->opt.disableflags & mjDSBL_GRAVITY ? nog : m->opt.gravity;
  double t = d->time, dt = m->opt.timestep;
  for (int i = 0; i < h->nbody; i++) {
    const hydro_body* b = h->body + i;
    int id = b->id;
    const mjtNum* com = hydro_com(d, h, b);
    const mjtNum* rot = hydro_imat(d, h, b);
    double grad[2], eta = hydro_surface_at(h, com[0], com[1], t, grad);
    double force[3] = {0.0, 0.0, 0.0}, torque[3] = {0.0, 0.0, 0.0}, arm[3], fb[3], tq[3];
    double frac, rho, vsub, cb[3], area = 0.0;
    if (h->mode == HYDRO_BLEND) {
      double s = (h->blend_width - (com[2] - eta)) / (2.0 * h->blend_width);
      s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
      rho = env->rho_air + s * (env->rho_water - env->rho_air);
      frac = s;
      vsub = s * b->volume;
      hv_mul(arm, rot, b->cob);
      for (int j = 0; j < 3; j++) cb[j] = com[j] + arm[j];
      if (h->terms & HYDRO_BUOYANCY) {
        double w = rho * b->volume;
        for (int j = 0; j < 3; j++) force[j] -= w * g[j];
        for (int j = 0; j < 3; j++) fb[j] = -w * g[j];
        hv_cross(tq, arm, fb);
        for (int q_ = 0; q_ < 3; q_++) torque[q_] += tq[q_];
      }
      flows(h, b, t, 0, 0, com, h->nadded || frac > 0.0, h->flow + 6 * i);
    } else {
      double* wp = (h->terms & HYDRO_RADIATION) ? &area : NULL;
      vsub = immerse(m, d, h, b, eta, cb, NULL, 0.0, wp, h->gnow + GNOW_WIDTH * b->geomadr);
      frac = b->volume > 0.0 ? hv_fmin(vsub / b->volume, 1.0) : 0.0;
      rho = env->rho_air + frac * (env->rho_water - env->rho_air);
      int inertia =
          (h->terms & HYDRO_BUOYANCY) && h->wave_inertia > 0.0 && env->nwave > 0 && vsub > 0.0;
      int geoms = inertia || (b->geomdrag && (h->terms & HYDRO_LINEAR_DRAG));
      flows(h, b, t, geoms, inertia, com, h->nadded || frac > 0.0, h->flow + 6 * i);
      if (inertia) wave_inertia(h, b, com, force, torque);
      if (h->terms & HYDRO_BUOYANCY) {
        double cv[3], dry[3], vdry = b->volume - vsub;
        hv_mul(cv, rot, b->cvol);
        for (int j = 0; j < 3; j++) {
          fb[j] = -env->rho_water * vsub * g[j];
          arm[j] = cb[j] - com[j];
        }
        if (vsub > 0.0) {
          hv_cross(tq, arm, fb);
          for (int q_ = 0; q_ < 3; q_++) torque[q_] += tq[q_];
          for (int q_ = 0; q_ < 3; q_++) force[q_] += fb[q_];
        }
        if (vdry > 1e-12 * b->volume) {
          for (int j = 0; j < 3; j++) {
            dry[j] = (b->volume * cv[j] - vsub * arm[j]) / vdry;
            fb[j] = -env->rho_air * vdry * g[j];
          }
          hv_cross(tq, dry, fb);
          for (int q_ = 0; q_ < 3; q_++) torque[q_] += tq[q_];
          for (int q_ = 0; q_ < 3; q_++) force[q_] += fb[q_];
        }
      }
    }
    double vel[6], rel[2][3], loc[2][3], wl[3];
    hydro_velocity(m, d, h, b, vel); /* [omega, v] at the CoM, world */
    /* the added mass of this step and its rate, for the drag's mass and the actuator stage */
    int added = b_added(h, b);
    double rate = added ? fraction_rate(m, d, h, b, vel, frac, dt) : 0.0;
    if (added) {
      hydro_added_matrix(h, b, frac, rate, h->amix + AMIX_WIDTH * i);
    }
    const double* uw = h->flow + 6 * i; /* flows' (kept for the actuator stage of this step) */
    double blendm = frac + (1.0 - frac) * env->rho_air / env->rho_water;
    int am = (h->terms & HYDRO_ADDED_MASS) != 0;
    const double rhos[2] = {env->rho_water * frac, env->rho_air * (1.0 - frac)};
    if (b->geomdrag) hydro_geom_drag(m, d, h, b, vel, force, torque);
    if ((h->terms & HYDRO_RADIATION) && h->mode == HYDRO_GEOMETRIC && frac > 0.0 && frac < 1.0) {
      radiation(m, d, h, b, i, vel, area, vsub, cb, g, force, torque);
    }
    if ((h->terms & HYDRO_LINEAR_DRAG) && !b->geomdrag) {
      double speed[2], fl[3], fw[3];
      for (int j = 0; j < 3; j++) {
        rel[0][j] = vel[3 + j] - uw[j];
        rel[1][j] = vel[3 + j] - env->wind[j];
      }
      for (int md = 0; md < 2; md++) { /* a medium the body is not in costs nothing */
        if (rhos[md] == 0.0) {
          speed[md] = loc[md][0] = loc[md][1] = loc[md][2] = 0.0;
          continue;
        }
        speed[md] = hv_norm(rel[md]);
        hv_mult(loc[md], rot, rel[md]);
      }
      for (int j = 0; j < 3; j++) {
        double kw = 0.5 * rhos[0] * b->drag[0][j] * speed[0];
        double ka = 0.5 * rhos[1] * b->drag[1][j] * speed[1];
        double mass = b->mass + (am ? blendm * b->added[j] : 0.0);
        fl[j] = -(kw * loc[0][j] + ka * loc[1][j]) / (1.0 + (kw + ka) * dt / mass);
      }
      hv_mul(fw, rot, fl);
      for (int q_ = 0; q_ < 3; q_++) force[q_] += fw[q_];
    }
    if ((h->terms & HYDRO_ANGULAR_DRAG) && !b->geomdrag) {
      double tl[3], tw[3], spin = hv_norm(vel);
      hv_mult(wl, rot, vel);
      for (int j = 0; j < 3; j++) {
        double c = 0.5 * (rhos[0] * b->adrag[0][j] + rhos[1] * b->adrag[1][j]) * spin;
        double inertia = b->inertia[j] + (am ? blendm * b->added[3 + j] : 0.0);
        tl[j] = inertia > 0.0 ? -c * wl[j] / (1.0 + c * dt / inertia) : 0.0;
      }
      hv_mul(tw, rot, tl);
      for (int q_ = 0; q_ < 3; q_++) torque[q_] += tw[q_];
    }
    double lam = 0.0;
    if (h->terms & HYDRO_DISTURBANCE) lam = h->dist[3] * (h->dist[0] + h->dist[1] * sin(h->dist[2] * t + h->dist[4]));
    if (lam != 0.0) {
      double tl[3], tw[3];
      for (int j = 0; j < 3; j++) {
        force[j] += b->mass * lam;
        tl[j] = b->inertia[j] * lam;
      }
      hv_mul(tw, rot, tl);
      for (int q_ = 0; q_ < 3; q_++) torque[q_] += tw[q_];
    }
    hydro_apply(m, d, b, force, torque, com, d->qfrc_passive);
    mjtNum* row = state + i * OUT_BODY_WIDTH;
    row[OUT_FRACTION_RATE] = rate;
    row[OUT_BODY] = id;
    row[OUT_DENSITY] = rho;
    row[OUT_FRACTION] = frac;
    row[OUT_VOLUME] = vsub;
    for (int j = 0; j < 3; j++) row[OUT_CB + j] = cb[j];
    row[OUT_DISTURBANCE] = lam;
    row[OUT_SURFACE] = eta - com[2];
  }
  hydro_rotor_media(d, h, state);
}


/* huauv.fluid's rotors at the water surface: the medium each rotor's disc is in, and the
   surface effects of the "rotor_effects" attribute (README: "Rotors at the surface").

   A rotor r delivers eff = a g_air k_air + (1 - a) g_water (1 - L_v v) of its actuator force:
   a the part of its disc in air, g its gains per medium, k_air the near-water ratio of the
   air part, v its ventilation state. With no effect on, k_air = 1, v = 0 and
   a = smoothstep((z - eta + w) / 2w), w the rotor blend's half-width: the medium blend alone.

   * lost_area: a is the part of the disc above the local surface's tangent plane, a circle
     cut by a chord: a = 1 - (acos(u) - u sqrt(1 - u^2)) / pi, u = h / e, h the disc centre's
     height along the surface normal, e = sqrt((R s)^2 + w^2) its vertical half-extent R s
     (s the sine of the angle between the disc's axis and the surface normal), widened in
     quadrature by w so that a level disc still crosses over a finite height;
   * near_water: the air part's thrust ratio at x = h / (R c) (the distance along the wake to
     the surface over R; c the cosine of that angle, the wake leaving against the thrust):
     k_air = 1 + G (k_CB(max(x, x_s)) - 1) - L smoothstep((x_s - x) / (x_s - x_p)), with
     Cheeseman and Bennett's rigid-ground ratio k_CB(x) = 1 / (1 - 1/(16 x^2)) (ARC R&M 3021,
     1955) scaled by G <= 1 for a water surface (the dimpling regime, a "weak ground effect"),
     held from the splashing height x_s down, and a loss L reached at the penetration height
     x_p (Bai et al., Drones 8(9):469, 2024; their review, Drones 9(3):195, 2025);
   * ventilation: below the surface (depth -h), a propeller draws air down and loses L_v of
     its water thrust. v becomes 1 when the depth falls below x_on R and 0 when it exceeds
     x_off R > x_on R, and keeps its value between: the hysteresis of Kozlowska et al.
     (JMSE 8(1):28, 2020) and Califano and Steen (Ocean Eng. 38, 2011). v lives in
     plugin_state (OUT_VENTILATED), so mj_copyData, mj_setState and mujoco.batch carry it. */

#include <math.h>

#include "hydro.h"

/* the part of a disc of vertical half-extent e > 0 whose centre is h above a plane */
double hydro_disc_air(double h, double e) {
  double u = h / e;
  if (u >= 1.0) return 1.0;
  if (u <= -1.0) return 0.0;
  return 1.0 - (acos(u) - u * sqrt(1.0 - u * u)) / M_PI;
}

/* the air part's thrust ratio at x = h / (R c); nw: gain G, x_s, x_p, loss L */
double hydro_near_water(double x, const double nw[4]) {
  double xs = x > nw[1] ? x : nw[1];
  double cb = 1.0 / (1.0 - 1.0 / (16.0 * xs * xs));
  return 1.0 + nw[0] * (cb - 1.0) - nw[3] * hydro_smoothstep((nw[1] - x) / (nw[1] - nw[2]));
}

/* whether a disc in waves is deeper than every effect reaches: its centre more than its
   widest vertical half-extent sqrt(R^2 + w^2) (all of it in water) and the ventilation's
   stop depth below any surface the sea can have there, the surface found at its body's CoM
   eta_c and none steeper than the sea's slope bound s = sum a_i k_i: then
   h <= (z - eta_c + s d_xy) / sqrt(1 + s^2), d_xy the disc's horizontal distance from the
   CoM. Its effectiveness is then the water gain's, without the sea at the disc; up: its
   height above the surface at the CoM (the blend's beyond its reach). */
/* the surface at the CoM of the disc's body (its output row, this step's), and the disc's
   horizontal distance from that CoM into *dxy; the rotor must have a row */
static double com_surface(const mjData* d, const hydro_instance* h, const hydro_rotor* ro,
                          const mjtNum* state, double* dxy) {
  const mjtNum* p = d->site_xpos + 3 * ro->site;
  const mjtNum* com = hydro_com(d, h, h->body + ro->row);
  *dxy = sqrt((p[0] - com[0]) * (p[0] - com[0]) + (p[1] - com[1]) * (p[1] - com[1]));
  return state[ro->row * OUT_BODY_WIDTH + OUT_SURFACE] + com[2];
}

static int deep(const mjData* d, const hydro_instance* h, const hydro_rotor* ro,
                const mjtNum* state, double* up) {
  if (ro->row < 0 || !h->env.nwave) return 0;
  const mjtNum* p = d->site_xpos + 3 * ro->site;
  double dxy, eta = com_surface(d, h, ro, state, &dxy), s = h->env.slope;
  double r = ro->radius, w = h->rotor_blend;
  double reach = hv_fmax(sqrt(r * r + w * w), h->ventilation[1] * r) + 1e-9;
  *up = p[2] - eta;
  return (p[2] - eta + s * dxy) / sqrt(1.0 + s * s) < -reach;
}

/* the effects on: the disc against the local surface's tangent plane at its centre */
static double surface_effects(const mjData* d, const hydro_instance* h, const hydro_rotor* ro,
                              const mjtNum* state, mjtNum* row) {
  double up;
  if (deep(d, h, ro, state, &up)) {
    row[OUT_HEIGHT] = up;
    row[OUT_AIR] = 0.0;
    row[OUT_VENTILATED] = 0.0;
    return ro->gain[0];
  }
  const mjtNum* p = d->site_xpos + 3 * ro->site;
  const mjtNum* x = d->site_xmat + 9 * ro->site;
  double w = h->rotor_blend, g[2];
  double eta = hydro_surface_at(h, p[0], p[1], d->time, g);
  double sn = sqrt(1.0 + g[0] * g[0] + g[1] * g[1]);
  double hn = (p[2] - eta) / sn; /* along the surface normal (-g0, -g1, 1) / sn */
  double c = (x[8] - g[0] * x[2] - g[1] * x[5]) / sn; /* the disc axis against that normal */
  double air;
  if (h->rotor_effects & ROTOR_LOST_AREA) {
    double e = ro->radius * sqrt(hv_fmax(0.0, 1.0 - c * c));
    air = hydro_disc_air(hn, sqrt(e * e + w * w));
  } else {
    air = hydro_smoothstep((p[2] - eta + w) / (2.0 * w));
  }
  double kair = 1.0;
  if (h->rotor_effects & ROTOR_NEAR_WATER) {
    double cw = hydro_rotor_input(d, ro) < 0.0 ? -c : c; /* the wake leaves against the thrust */
    if (cw > 0.0) kair = hydro_near_water(hv_fmax(hn, 0.0) / (ro->radius * cw), h->near_water);
  }
  double vent = 0.0;
  if (h->rotor_effects & ROTOR_VENTILATION) {
    double depth = -hn / ro->radius;
    vent = depth < h->ventilation[0] ? 1.0 : (depth > h->ventilation[1] ? 0.0 : row[OUT_VENTILATED]);
  }
  row[OUT_HEIGHT] = hn;
  row[OUT_AIR] = air;
  row[OUT_VENTILATED] = vent;
  return air * ro->gain[1] * kair + (1.0 - air) * ro->gain[0] * (1.0 - h->ventilation[2] * vent);
}

/* the medium blend alone: a rotor whose disc is z above the local surface is a fraction
   a = smoothstep((z + w) / 2w) in air and delivers a g_air + (1 - a) g_water of its force */
static double blend(const mjData* d, const hydro_instance* h, const hydro_rotor* ro,
                    const mjtNum* state, mjtNum* row) {
  double w = h->rotor_blend;
  const mjtNum* p = d->site_xpos + 3 * ro->site;
  double up = p[2] - h->env.surface, margin = h->env.reach + w, air;
  if (ro->row >= 0 && h->env.nwave) { /* the surface found at the body's CoM, and no */
    double dxy, eta = com_surface(d, h, ro, state, &dxy); /* slope steeper than this */
    up = p[2] - eta;
    margin = w + h->env.slope * dxy + 1e-9;
  }
  if (up > margin) {
    air = 1.0;
  } else if (up < -margin) {
    air = 0.0;
  } else {
    double grad[2], eta = hydro_surface_at(h, p[0], p[1], d->time, grad);
    up = p[2] - eta;
    air = hydro_smoothstep((up + w) / (2.0 * w));
  }
  row[OUT_HEIGHT] = up; /* beyond the blend's reach in waves: above the surface at the CoM */
  row[OUT_AIR] = air;
  row[OUT_VENTILATED] = 0.0;
  return air * ro->gain[1] + (1.0 - air) * ro->gain[0];
}

void hydro_rotor_media(const mjData* d, const hydro_instance* h, mjtNum* state) {
  for (int r = 0; r < h->nrotor; r++) {
    const hydro_rotor* ro = h->rotor + r;
    mjtNum* row = state + h->nbody * OUT_BODY_WIDTH + r * OUT_ROTOR_WIDTH;
    double eff = 1.0;
    if (!(h->terms & HYDRO_MEDIUM)) {
      row[OUT_HEIGHT] = d->site_xpos[3 * ro->site + 2] - h->env.surface;
      row[OUT_AIR] = 1.0;
      row[OUT_VENTILATED] = 0.0;
    } else if (h->rotor_effects) {
      eff = surface_effects(d, h, ro, state, row);
    } else {
      eff = blend(d, h, ro, state, row);
    }
    row[OUT_ACTUATOR] = ro->actuator;
    row[OUT_EFFECTIVENESS] = eff;
  }
}

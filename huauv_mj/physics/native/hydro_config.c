/* Parsing and checking a huauv.fluid instance's attribute values (the README lists each).

   Runs when an mjData is made, and so when the model is compiled. A bad value issues the
   warning "huauv.fluid: body '<name>', attribute '<key>': <why>" and init fails, so the
   compile fails with that message (MuJoCo appends the last warning to its error) and MuJoCo
   frees the mjData it was making; what the plugin took is freed by hydro_create. No global
   state: the tokenizer is reentrant, several threads may make mjData at once. */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hydro_config.h"

const char* const hydro_attributes[] = {
    "immersion", "geoms", "terms", "rho_water", "rho_air", "surface", "current",
    "current_shear", "wind", "waves", "volume", "cob", "blend_width", "drag_coefficient",
    "drag_water", "drag_air", "angular_drag_water", "angular_drag_air", "added_mass",
    "added_inertia", "disturbance", "rotors", "rotor_air", "rotor_water", "rotor_blend",
    "rotor_inertia", "rotor_thrust_coef", "open_meshes", "rotor_effects", "rotor_radius",
    "near_water", "ventilation", "wave_inertia"};
const int hydro_nattribute = sizeof(hydro_attributes) / sizeof(hydro_attributes[0]);

static const char* const term_names[] = {"buoyancy",   "linear_drag", "angular_drag",
                                         "added_mass", "gyroscopic",  "medium",
                                         "disturbance", "radiation"};

void hydro_fail(hydro_ctx* c, const char* key, const char* fmt, ...) {
  char why[400];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(why, sizeof(why), fmt, ap);
  va_end(ap);
  mju_warning("%s: %s, attribute '%s': %s", HYDRO_NAME, c->who, key, why);
  longjmp(c->fail, 1);
}

const char* hydro_raw(hydro_ctx* c, const char* key) {
  const char* v = mj_getPluginConfig(c->m, c->instance, key);
  return v && v[0] ? v : NULL;
}

const char* hydro_token(hydro_ctx* c, const char* key, const char* s, char* tok, size_t size) {
  while (*s == ' ' || *s == '\t' || *s == ',' || *s == '\n') s++;
  if (!*s) return NULL;
  size_t len = strcspn(s, " \t,\n");
  if (len >= size) hydro_fail(c, key, "'%.*s' is too long a name", (int)len, s);
  memcpy(tok, s, len);
  tok[len] = 0;
  return s + len;
}

int hydro_numbers(hydro_ctx* c, const char* key, double* out, int max, int* n) {
  const char* s = hydro_raw(c, key);
  *n = 0;
  if (!s) return 0;
  const char* p = s;
  while (1) {
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == ',') p++;
    if (!*p) break;
    char* end;
    double x = strtod(p, &end);
    if (end == p) hydro_fail(c, key, "'%s' is not a list of numbers", s);
    if (!isfinite(x)) hydro_fail(c, key, "%s is not a finite number", s);
    if (*n == max) hydro_fail(c, key, "'%s' has more than %d values", s, max);
    out[(*n)++] = x;
    p = end;
  }
  return 1;
}

int hydro_vec(hydro_ctx* c, const char* key, double* out, int n, const double* dflt, double lo,
              int strict) {
  double tmp[64];
  int got;
  if (!hydro_numbers(c, key, tmp, 64, &got)) {
    if (dflt) memcpy(out, dflt, n * sizeof(double));
    return 0;
  }
  if (got != n && got != 1) hydro_fail(c, key, "expected %d numbers, got %d", n, got);
  for (int i = 0; i < n; i++) {
    out[i] = tmp[got == 1 ? 0 : i];
    if (strict ? !(out[i] > lo) : !(out[i] >= lo))
      hydro_fail(c, key, "must be %s %g, got %g", strict ? ">" : ">=", lo, out[i]);
  }
  return 1;
}

double hydro_scalar(hydro_ctx* c, const char* key, double dflt, double lo, int strict) {
  double x = dflt;
  hydro_vec(c, key, &x, 1, &dflt, lo, strict);
  return x;
}

int hydro_parse_terms(hydro_ctx* c) {
  const char* s = hydro_raw(c, "terms");
  if (!s) return HYDRO_ALL_TERMS;
  char tok[64];
  int terms = 0, first = 1;
  for (const char* p = hydro_token(c, "terms", s, tok, sizeof(tok)); p;
       p = hydro_token(c, "terms", p, tok, sizeof(tok)), first = 0) {
    int neg = tok[0] == '-', bit = -1;
    const char* name = tok + neg;
    if (!strcmp(name, "all")) bit = HYDRO_ALL_TERMS;
    if (!strcmp(name, "none")) bit = 0;
    for (int i = 0; i < (int)(sizeof(term_names) / sizeof(term_names[0])) && bit < 0; i++) {
      if (!strcmp(name, term_names[i])) bit = 1 << i;
    }
    if (bit < 0) {
      hydro_fail(c, "terms", "unknown term '%s' (known: all none buoyancy linear_drag angular_drag "
                       "added_mass gyroscopic medium disturbance radiation, each may be negated "
                       "with -)",
           name);
    }
    if (neg && first) terms = HYDRO_ALL_TERMS;
    terms = neg ? (terms & ~bit) : (terms | bit);
  }
  return terms;
}

int hydro_row_body(const mjModel* m, int b) { return m->body_weldid[b]; }

int hydro_row_uses(const mjModel* m, int w, int instance) {
  if (w <= 0 || m->body_weldid[w] != w) return 0;
  for (int c = w; c < m->nbody; c++) {
    if (m->body_weldid[c] == w && m->body_plugin[c] == instance) return 1;
  }
  return 0;
}

int hydro_member(const mjModel* m, int b, int instance) {
  if (m->body_plugin[b] >= 0) return m->body_weldid[b] > 0 && m->body_plugin[b] == instance;
  return hydro_row_uses(m, m->body_weldid[b], instance); /* a welded body of no instance */
}

/* one row per moving body that is, or has a welded descendant that is, in the instance */
int hydro_count_bodies(const mjModel* m, int instance) {
  int n = 0;
  for (int w = 1; w < m->nbody; w++) n += hydro_row_uses(m, w, instance);
  return n;
}

void hydro_body_in(const mjModel* m, int c, int w, double pos[3], double quat[4]) {
  pos[0] = pos[1] = pos[2] = 0.0;
  quat[0] = 1.0, quat[1] = quat[2] = quat[3] = 0.0;
  for (int b = c; b != w && b > 0; b = m->body_parentid[b]) {
    double p[3], q[4];
    mju_rotVecQuat(p, pos, m->body_quat + 4 * b);
    mju_add3(pos, p, m->body_pos + 3 * b);
    mju_mulQuat(q, m->body_quat + 4 * b, quat);
    mju_copy4(quat, q);
  }
}

void hydro_geom_in(const mjModel* m, int g, int w, double pos[3], double quat[4]) {
  int b = m->geom_bodyid[g];
  if (b == w) {
    mju_copy3(pos, m->geom_pos + 3 * g);
    mju_copy4(quat, m->geom_quat + 4 * g);
    return;
  }
  double bp[3], bq[4], p[3];
  hydro_body_in(m, b, w, bp, bq);
  mju_rotVecQuat(p, m->geom_pos + 3 * g, bq);
  mju_add3(pos, p, bp);
  mju_mulQuat(quat, bq, m->geom_quat + 4 * g);
}


int hydro_count_rotors(const mjModel* m, int instance) {
  const char* s = mj_getPluginConfig(m, instance, "rotors");
  int n = 0, in = 0;
  for (; s && *s; s++) {
    int sep = *s == ' ' || *s == '\t' || *s == ',' || *s == '\n';
    n += !sep && !in;
    in = !sep;
  }
  return n;
}

void hydro_free(hydro_instance* h) {
  if (!h) return;
  free(h->body);
  free(h->rotor);
  free(h->geoms);
  for (int g = 0; h->hull && g < h->nhull; g++) {
    free(h->hull[g].own);
    hydro_bvh_free(h->hull[g].bvh);
  }
  free(h->hull);
  free(h->full);
  free(h->gshape);
  free(h->gnow);
  free(h->amix);
  free(h->frame);
  free(h->memo);
  free(h->flow);
  free(h->paper_u);
  free(h->contrib);
  free(h->work);
  free(h->lone);
  free(h);
}

void hydro_parse_env(hydro_ctx* c, hydro_env* e) {
  static const double zero[3] = {0.0, 0.0, 0.0};
  e->rho_water = hydro_scalar(c, "rho_water", 1000.0, 0.0, 1);
  e->rho_air = hydro_scalar(c, "rho_air", 1.225, 0.0, 0);
  if (e->rho_air >= e->rho_water) {
    hydro_fail(c, "rho_air", "must be below rho_water (%g), got %g", e->rho_water, e->rho_air);
  }
  e->surface = hydro_scalar(c, "surface", 0.0, -INFINITY, 0);
  hydro_vec(c, "current", e->current, 3, zero, -INFINITY, 0);
  hydro_vec(c, "current_shear", e->shear, 3, zero, -INFINITY, 0);
  hydro_vec(c, "wind", e->wind, 3, zero, -INFINITY, 0);
  for (int i = 0; i < 3; i++) e->gravity[i] = c->m->opt.gravity[i];
  double g = mju_norm3(e->gravity), w[4 * HYDRO_MAX_WAVES];
  int n;
  hydro_numbers(c, "waves", w, 4 * HYDRO_MAX_WAVES, &n);
  if (n % 4) hydro_fail(c, "waves", "expected groups of 4 (amplitude period heading phase), got %d", n);
  if (n && g <= 0.0) hydro_fail(c, "waves", "waves need gravity (the dispersion relation)");
  e->nwave = n / 4;
  e->reach = e->slope = 0.0;
  for (int i = 0; i < e->nwave; i++) {
    double a = w[4 * i], period = w[4 * i + 1];
    e->reach += a;
    if (a < 0.0) hydro_fail(c, "waves", "amplitude must be >= 0, got %g", a);
    if (period <= 0.0) hydro_fail(c, "waves", "period must be > 0, got %g", period);
    hydro_waves* wv = &e->wave;
    wv->amp[i] = a;
    wv->omega[i] = 2.0 * M_PI / period;
    wv->k[i] = wv->omega[i] * wv->omega[i] / g;
    if (a * wv->k[i] > 0.44) {
      hydro_fail(c, "waves", "component %d is steeper than a wave stays (a k = %g > 0.44)", i + 1,
                 a * wv->k[i]);
    }
    e->slope += a * wv->k[i];
    wv->dx[i] = cos(w[4 * i + 2]);
    wv->dy[i] = sin(w[4 * i + 2]);
    wv->phase[i] = w[4 * i + 3];
  }
}

void hydro_parse_rotors(hydro_ctx* c, hydro_instance* h) {
  const mjModel* m = c->m;
  const char* s = hydro_raw(c, "rotors");
  double air[64], water[64], inertia[64], coef[64];
  int n = h->nrotor;
  if (n > 64) hydro_fail(c, "rotors", "at most 64 rotors, got %d", n);
  if (!n) {
    static const char* const per_rotor[] = {"rotor_air",     "rotor_water",   "rotor_inertia",
                                            "rotor_thrust_coef", "rotor_effects", "rotor_radius",
                                            "near_water",    "ventilation"};
    for (int i = 0; i < 8; i++) {
      if (hydro_raw(c, per_rotor[i])) hydro_fail(c, per_rotor[i], "set, but no rotors are");
    }
    return;
  }
  double one[64], zero[64];
  for (int i = 0; i < n; i++) one[i] = 1.0, zero[i] = 0.0;
  hydro_vec(c, "rotor_air", air, n, one, 0.0, 0);
  hydro_vec(c, "rotor_water", water, n, one, 0.0, 0);
  hydro_vec(c, "rotor_inertia", inertia, n, zero, 0.0, 0);
  hydro_vec(c, "rotor_thrust_coef", coef, n, one, 0.0, 1);
  char tok[256];
  int i = 0;
  for (const char* p = hydro_token(c, "rotors", s, tok, sizeof(tok)); p;
       p = hydro_token(c, "rotors", p, tok, sizeof(tok)), i++) {
    int id = mj_name2id(m, mjOBJ_ACTUATOR, tok);
    if (id < 0) hydro_fail(c, "rotors", "no actuator named '%s'", tok);
    if (m->actuator_trntype[id] != mjTRN_SITE || m->actuator_trnid[2 * id + 1] >= 0) {
      hydro_fail(c, "rotors", "actuator '%s' must act on a site (its rotor disc), without a "
                              "refsite", tok);
    }
    if (m->actuator_ctrlnum[id] != 1 || m->actuator_outnum[id] != 1) {
      hydro_fail(c, "rotors", "actuator '%s' must take one control and give one force", tok);
    }
    for (int j = 0; j < i; j++) {
      if (h->rotor[j].actuator == id) hydro_fail(c, "rotors", "'%s' is listed twice", tok);
    }
    hydro_rotor* r = h->rotor + i;
    r->actuator = id;
    r->site = m->actuator_trnid[2 * id];
    r->out = m->actuator_outadr[id];
    r->ctrl = m->actuator_ctrladr[id];
    int dyn = m->actuator_dyntype[id] != mjDYN_NONE && m->actuator_actadr[id] >= 0;
    r->act = dyn ? m->actuator_actadr[id] + m->actuator_actnum[id] - 1 : -1;
    int limited = m->actuator_ctrllimited[id];
    r->lo = limited ? m->actuator_ctrlrange[2 * r->ctrl] : -INFINITY;
    r->hi = limited ? m->actuator_ctrlrange[2 * r->ctrl + 1] : INFINITY;
    r->gain[0] = water[i];
    r->gain[1] = air[i];
    double yaw = m->actuator_gear[6 * r->out + 5];
    r->gyro = -copysign(inertia[i] / sqrt(coef[i]), yaw); /* spins opposite its reaction */
  }
}

const char* hydro_body_name(const mjModel* m, int b, char* buf, size_t size) {
  const char* name = mj_id2name(m, mjOBJ_BODY, b);
  if (name && name[0]) return name;
  snprintf(buf, size, "#%d", b);
  return buf;
}

/* rotor_effects, rotor_radius (default: each rotor site's size), near_water, ventilation */
void hydro_parse_rotor_effects(hydro_ctx* c, hydro_instance* h) {
  static const char* const names[] = {"near_water", "lost_area", "ventilation"};
  const char* s = hydro_raw(c, "rotor_effects");
  char tok[64];
  h->rotor_effects = 0;
  for (const char* p = s ? hydro_token(c, "rotor_effects", s, tok, sizeof(tok)) : NULL; p;
       p = hydro_token(c, "rotor_effects", p, tok, sizeof(tok))) {
    int bit = !strcmp(tok, "all") ? ROTOR_ALL_EFFECTS : (!strcmp(tok, "none") ? 0 : -1);
    for (int i = 0; i < 3 && bit < 0; i++) {
      if (!strcmp(tok, names[i])) bit = 1 << i;
    }
    if (bit < 0) {
      hydro_fail(c, "rotor_effects",
                 "unknown effect '%s' (known: all none near_water lost_area ventilation)", tok);
    }
    h->rotor_effects |= bit;
  }
  int n = h->nrotor;
  double radius[64], sites[64];
  for (int i = 0; i < n; i++) sites[i] = c->m->site_size[3 * h->rotor[i].site];
  if (hydro_vec(c, "rotor_radius", radius, n, sites, 0.0, 1) && !h->rotor_effects) {
    hydro_fail(c, "rotor_radius", "set, but rotor_effects is none");
  }
  for (int i = 0; i < n; i++) {
    hydro_rotor* r = h->rotor + i;
    r->radius = radius[i];
    const mjtNum* gear = c->m->actuator_gear + 6 * r->out;
    if (h->rotor_effects && (gear[0] != 0.0 || gear[1] != 0.0 || !(gear[2] > 0.0) ||
                             !(c->m->actuator_gainprm[mjNGAIN * r->actuator] > 0.0))) {
      hydro_fail(c, "rotor_effects",
                 "rotor '%s' must push along its site's +z (gear 0 0 g with g > 0, a positive "
                 "gain) for its surface effects", mj_id2name(c->m, mjOBJ_ACTUATOR, r->actuator));
    }
  }
  /* chosen, not fitted (README: "Rotors at the surface") */
  double nw[4] = {0.5, 1.0, 0.5, 0.2}, vent[3] = {0.75, 1.5, 0.5};
  int got;
  if (hydro_numbers(c, "near_water", nw, 4, &got)) {
    if (!(h->rotor_effects & ROTOR_NEAR_WATER)) {
      hydro_fail(c, "near_water", "set, but rotor_effects does not include near_water");
    }
    if (got != 4) hydro_fail(c, "near_water", "expected 4 numbers (gain splash penetrate loss)");
  }
  if (!(nw[0] >= 0.0 && nw[0] <= 1.0)) {
    hydro_fail(c, "near_water", "the gain must be in [0, 1] (of the rigid ground's), got %g", nw[0]);
  }
  if (!(nw[1] > 0.25)) {
    hydro_fail(c, "near_water", "the splashing height must exceed R/4 (0.25), got %g", nw[1]);
  }
  if (!(nw[2] >= 0.0 && nw[2] < nw[1])) {
    hydro_fail(c, "near_water", "the penetration height must be in [0, %g), got %g", nw[1], nw[2]);
  }
  if (!(nw[3] >= 0.0 && nw[3] <= 1.0)) {
    hydro_fail(c, "near_water", "the loss must be in [0, 1], got %g", nw[3]);
  }
  if (hydro_numbers(c, "ventilation", vent, 3, &got)) {
    if (!(h->rotor_effects & ROTOR_VENTILATION)) {
      hydro_fail(c, "ventilation", "set, but rotor_effects does not include ventilation");
    }
    if (got != 3) hydro_fail(c, "ventilation", "expected 3 numbers (start stop loss)");
  }
  if (!(vent[0] >= 0.0 && vent[1] > vent[0])) {
    hydro_fail(c, "ventilation", "needs 0 <= start < stop (depths over R), got %g and %g",
               vent[0], vent[1]);
  }
  if (!(vent[2] >= 0.0 && vent[2] <= 1.0)) {
    hydro_fail(c, "ventilation", "the loss must be in [0, 1], got %g", vent[2]);
  }
  memcpy(h->near_water, nw, sizeof(nw));
  memcpy(h->ventilation, vent, sizeof(vent));
}

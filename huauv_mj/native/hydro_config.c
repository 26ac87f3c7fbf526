/* Parsing and checking a huauv.fluid instance's attributes (see the README for each one).

   Runs when an mjData is made, and so when the model is compiled: a bad value fails the
   compile with "huauv.fluid: body '<name>', attribute '<key>': <why>". Everything is parsed
   and checked before anything is allocated; an error frees what was taken. */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hydro.h"

const char* const hydro_attributes[] = {
    "immersion", "geoms", "terms", "rho_water", "rho_air", "surface", "current",
    "current_shear", "wind", "waves", "volume", "cob", "blend_width", "drag_coefficient",
    "drag_water", "drag_air", "angular_drag_water", "angular_drag_air", "added_mass",
    "added_inertia", "disturbance", "rotors", "rotor_air", "rotor_water", "rotor_blend",
    "rotor_inertia", "rotor_thrust_coef"};
const int hydro_nattribute = sizeof(hydro_attributes) / sizeof(hydro_attributes[0]);

static const char* const term_names[] = {"buoyancy",   "linear_drag", "angular_drag",
                                         "added_mass", "gyroscopic",  "medium",
                                         "disturbance"};

typedef struct {
  const mjModel* m;
  int instance;
  char who[160];
  hydro_instance* h; /* freed on error */
} ctx;

static void fail(ctx* c, const char* key, const char* fmt, ...) {
  char why[400];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(why, sizeof(why), fmt, ap);
  va_end(ap);
  hydro_free(c->h);
  c->h = NULL;
  mju_error("%s: %s, attribute '%s': %s", HYDRO_NAME, c->who, key, why);
}

static const char* raw(ctx* c, const char* key) {
  const char* v = mj_getPluginConfig(c->m, c->instance, key);
  return v && v[0] ? v : NULL;
}

/* up to max numbers from key (count in *n); 0 when the key is absent */
static int numbers(ctx* c, const char* key, double* out, int max, int* n) {
  const char* s = raw(c, key);
  *n = 0;
  if (!s) return 0;
  const char* p = s;
  while (1) {
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == ',') p++;
    if (!*p) break;
    char* end;
    double x = strtod(p, &end);
    if (end == p) fail(c, key, "'%s' is not a list of numbers", s);
    if (!isfinite(x)) fail(c, key, "%s is not a finite number", s);
    if (*n == max) fail(c, key, "'%s' has more than %d values", s, max);
    out[(*n)++] = x;
    p = end;
  }
  return 1;
}

/* exactly n numbers (or one, repeated) >= lo; the default where absent; 1 when given */
static int vec(ctx* c, const char* key, double* out, int n, const double* dflt, double lo,
               int strict) {
  double tmp[64];
  int got;
  if (!numbers(c, key, tmp, 64, &got)) {
    if (dflt) memcpy(out, dflt, n * sizeof(double));
    return 0;
  }
  if (got != n && got != 1) fail(c, key, "expected %d numbers, got %d", n, got);
  for (int i = 0; i < n; i++) {
    out[i] = tmp[got == 1 ? 0 : i];
    if (strict ? !(out[i] > lo) : !(out[i] >= lo))
      fail(c, key, "must be %s %g, got %g", strict ? ">" : ">=", lo, out[i]);
  }
  return 1;
}

static double scalar(ctx* c, const char* key, double dflt, double lo, int strict) {
  double x = dflt;
  vec(c, key, &x, 1, &dflt, lo, strict);
  return x;
}

static int parse_terms(ctx* c) {
  const char* s = raw(c, "terms");
  if (!s) return HYDRO_ALL_TERMS;
  char buf[400];
  snprintf(buf, sizeof(buf), "%s", s);
  int terms = 0, first = 1;
  for (char* tok = strtok(buf, " \t,"); tok; tok = strtok(NULL, " \t,"), first = 0) {
    int neg = tok[0] == '-', bit = -1;
    const char* name = tok + neg;
    if (!strcmp(name, "all")) bit = HYDRO_ALL_TERMS;
    if (!strcmp(name, "none")) bit = 0;
    for (int i = 0; i < 7 && bit < 0; i++) {
      if (!strcmp(name, term_names[i])) bit = 1 << i;
    }
    if (bit < 0) {
      fail(c, "terms", "unknown term '%s' (known: all none buoyancy linear_drag angular_drag "
                       "added_mass gyroscopic medium disturbance, each may be negated with -)",
           name);
    }
    if (neg && first) terms = HYDRO_ALL_TERMS;
    terms = neg ? (terms & ~bit) : (terms | bit);
  }
  return terms;
}

int hydro_count_bodies(const mjModel* m, int instance) {
  int n = 0;
  for (int b = 0; b < m->nbody; b++) n += m->body_plugin[b] == instance;
  return n;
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
  free(h->full);
  free(h->flow);
  free(h->paper_u);
  free(h->work);
  free(h);
}

static int selected(const mjModel* m, int g, const char* mode, const char* names) {
  if (!hydro_immersible(m->geom_type[g])) return 0;
  if (!names) return !strcmp(mode, "all") || m->geom_contype[g] || m->geom_conaffinity[g];
  const char* name = mj_id2name(m, mjOBJ_GEOM, g);
  if (!name) return 0;
  size_t len = strlen(name);
  for (const char* p = strstr(names, name); p; p = strstr(p + 1, name)) {
    int start = p == names || strchr(" \t,", p[-1]);
    if (start && (p[len] == 0 || strchr(" \t,", p[len]))) return 1;
  }
  return 0;
}

static void parse_env(ctx* c, hydro_env* e) {
  static const double zero[3] = {0.0, 0.0, 0.0};
  e->rho_water = scalar(c, "rho_water", 1000.0, 0.0, 1);
  e->rho_air = scalar(c, "rho_air", 1.225, 0.0, 0);
  if (e->rho_air >= e->rho_water) {
    fail(c, "rho_air", "must be below rho_water (%g), got %g", e->rho_water, e->rho_air);
  }
  e->surface = scalar(c, "surface", 0.0, -INFINITY, 0);
  vec(c, "current", e->current, 3, zero, -INFINITY, 0);
  vec(c, "current_shear", e->shear, 3, zero, -INFINITY, 0);
  vec(c, "wind", e->wind, 3, zero, -INFINITY, 0);
  for (int i = 0; i < 3; i++) e->gravity[i] = c->m->opt.gravity[i];
  double g = mju_norm3(e->gravity), w[4 * HYDRO_MAX_WAVES];
  int n;
  numbers(c, "waves", w, 4 * HYDRO_MAX_WAVES, &n);
  if (n % 4) fail(c, "waves", "expected groups of 4 (amplitude period heading phase), got %d", n);
  if (n && g <= 0.0) fail(c, "waves", "waves need gravity (the dispersion relation)");
  e->nwave = n / 4;
  e->reach = e->slope = 0.0;
  for (int i = 0; i < e->nwave; i++) {
    double a = w[4 * i], period = w[4 * i + 1];
    e->reach += a;
    if (a < 0.0) fail(c, "waves", "amplitude must be >= 0, got %g", a);
    if (period <= 0.0) fail(c, "waves", "period must be > 0, got %g", period);
    hydro_wave* wv = e->wave + i;
    wv->amp = a;
    wv->omega = 2.0 * M_PI / period;
    wv->k = wv->omega * wv->omega / g;
    e->slope += a * wv->k;
    wv->dx = cos(w[4 * i + 2]);
    wv->dy = sin(w[4 * i + 2]);
    wv->phase = w[4 * i + 3];
  }
}

static void parse_rotors(ctx* c, hydro_instance* h) {
  const char* s = raw(c, "rotors");
  double air[64], water[64], inertia[64], coef[64];
  int n = h->nrotor;
  if (n > 64) fail(c, "rotors", "at most 64 rotors, got %d", n);
  if (!n) return;
  double one[64], zero[64];
  for (int i = 0; i < n; i++) one[i] = 1.0, zero[i] = 0.0;
  vec(c, "rotor_air", air, n, one, 0.0, 0);
  vec(c, "rotor_water", water, n, one, 0.0, 0);
  vec(c, "rotor_inertia", inertia, n, zero, 0.0, 0);
  vec(c, "rotor_thrust_coef", coef, n, one, 0.0, 1);
  char buf[2048];
  snprintf(buf, sizeof(buf), "%s", s);
  int i = 0;
  for (char* tok = strtok(buf, " \t,\n"); tok; tok = strtok(NULL, " \t,\n"), i++) {
    int id = mj_name2id(c->m, mjOBJ_ACTUATOR, tok);
    if (id < 0) fail(c, "rotors", "no actuator named '%s'", tok);
    if (c->m->actuator_trntype[id] != mjTRN_SITE) {
      fail(c, "rotors", "actuator '%s' must act on a site (its rotor disc)", tok);
    }
    hydro_rotor* r = h->rotor + i;
    r->actuator = id;
    r->site = c->m->actuator_trnid[2 * id];
    r->out = c->m->actuator_outadr[id];
    r->ctrl = c->m->actuator_ctrladr[id];
    int dyn = c->m->actuator_dyntype[id] != mjDYN_NONE && c->m->actuator_actadr[id] >= 0;
    r->act = dyn ? c->m->actuator_actadr[id] + c->m->actuator_actnum[id] - 1 : -1;
    int limited = c->m->actuator_ctrllimited[id];
    r->lo = limited ? c->m->actuator_ctrlrange[2 * r->ctrl] : -INFINITY;
    r->hi = limited ? c->m->actuator_ctrlrange[2 * r->ctrl + 1] : INFINITY;
    r->gain[0] = water[i];
    r->gain[1] = air[i];
    double yaw = c->m->actuator_gear[6 * r->out + 5];
    r->gyro = -copysign(inertia[i] / sqrt(coef[i]), yaw); /* spins opposite its reaction */
  }
}

static void parse_bodies(ctx* c, hydro_instance* h) {
  const mjModel* m = c->m;
  const char* sel = raw(c, "geoms");
  const char* mode = sel ? sel : "collision";
  const char* names = sel && strcmp(sel, "collision") && strcmp(sel, "all") ? sel : NULL;
  double cd = scalar(c, "drag_coefficient", 1.0, 0.0, 0), given[3];
  int ng = 0, k = 0;
  for (int b = 0; b < m->nbody; b++) {
    if (m->body_plugin[b] != h->instance) continue;
    hydro_body* body = h->body + k++;
    body->id = b;
    body->geomadr = ng;
    int j = m->body_jntadr[b];
    int free = m->body_jntnum[b] == 1 && m->jnt_type[j] == mjJNT_FREE;
    body->dof = free ? m->jnt_dofadr[j] : -1;
    int children = 0, armature = 0;
    for (int c = b + 1; c < m->nbody; c++) children += m->body_parentid[c] == b;
    for (int v = 0; free && v < 6; v++) armature |= m->dof_armature[body->dof + v] != 0.0;
    body->lone = free && !children && !armature;
    for (int g = m->body_geomadr[b]; g < m->body_geomadr[b] + m->body_geomnum[b]; g++) {
      if (selected(m, g, mode, names)) h->geoms[ng++] = g;
    }
    body->ngeom = ng - body->geomadr;
    for (int k2 = body->geomadr; k2 < ng; k2++) {
      h->full[4 * k2] = hydro_geom_volume(m, h->geoms[k2], h->full + 4 * k2 + 1);
    }
    snprintf(c->who, sizeof(c->who), "body '%s'", mj_id2name(m, mjOBJ_BODY, b));
    if (m->body_mass[b] <= 0.0) fail(c, "geoms", "a body in the fluid needs a mass");
    double area[3], adrag[3], added[6];
    hydro_body_shape(m, body, h->geoms, cd, h->env.rho_water, area, adrag, added);
    int blend = h->mode == HYDRO_BLEND, has_volume = raw(c, "volume") != NULL;
    if (!body->ngeom && (!blend || !has_volume)) {
      fail(c, "geoms", "no geoms to immerse (%s; immersible: sphere capsule ellipsoid "
                       "cylinder box mesh)", names ? "none of the named geoms is on it" :
                       !strcmp(mode, "all") ? "it has no immersible geom" :
                       "none has contype or conaffinity set");
    }
    if (!blend && (has_volume || raw(c, "cob"))) {
      fail(c, has_volume ? "volume" : "cob", "applies to immersion=\"blend\" only (geometric "
                                             "immersion takes both from the geoms)");
    }
    if (blend && vec(c, "volume", given, 1, NULL, 0.0, 1)) body->volume = given[0];
    vec(c, "cob", body->cob, 3, body->cvol, -INFINITY, 0);
    vec(c, "drag_water", body->drag[0], 3, area, 0.0, 0);
    vec(c, "drag_air", body->drag[1], 3, body->drag[0], 0.0, 0);
    vec(c, "angular_drag_water", body->adrag[0], 3, adrag, 0.0, 0);
    vec(c, "angular_drag_air", body->adrag[1], 3, body->adrag[0], 0.0, 0);
    if (blend) memset(added, 0, sizeof(added));
    vec(c, "added_mass", body->added, 3, added, 0.0, 0);
    vec(c, "added_inertia", body->added + 3, 3, added + 3, 0.0, 0);
    int any = 0;
    for (int i = 0; i < 6; i++) any |= body->added[i] > 0.0;
    h->nadded += any && (h->terms & HYDRO_ADDED_MASS);
    if (any && !body->lone) h->all_lone = 0;
  }
}

hydro_instance* hydro_create(const mjModel* m, int instance) {
  ctx c = {m, instance, "", NULL};
  int nbody = hydro_count_bodies(m, instance);
  const char* iname = m->names + m->name_pluginadr[instance];
  snprintf(c.who, sizeof(c.who), "instance '%s'", iname);
  for (int b = 0; b < m->nbody; b++) {
    if (m->body_plugin[b] == instance) {
      snprintf(c.who, sizeof(c.who), "body '%s'", mj_id2name(m, mjOBJ_BODY, b));
      break;
    }
  }
  if (!nbody) fail(&c, "instance", "no body uses it (add <plugin instance=\"%s\"/>)", iname);
  hydro_instance* h = c.h = calloc(1, sizeof(hydro_instance));
  if (!h) mju_error("%s: out of memory", HYDRO_NAME);
  h->instance = instance;
  h->nbody = nbody;
  h->all_lone = 1;
  h->nrotor = hydro_count_rotors(m, instance);
  h->body = calloc(nbody, sizeof(hydro_body));
  h->rotor = calloc(h->nrotor ? h->nrotor : 1, sizeof(hydro_rotor));
  h->geoms = calloc(m->ngeom ? m->ngeom : 1, sizeof(int));
  h->full = calloc(4 * (m->ngeom ? m->ngeom : 1), sizeof(double));
  h->flow = calloc(6 * (size_t)nbody, sizeof(double));
  if (!h->body || !h->rotor || !h->geoms || !h->full || !h->flow) {
    fail(&c, "instance", "out of memory");
  }
  const char* mode = raw(&c, "immersion");
  if (!mode || !strcmp(mode, "geometric")) h->mode = HYDRO_GEOMETRIC;
  else if (!strcmp(mode, "blend")) h->mode = HYDRO_BLEND;
  else fail(&c, "immersion", "unknown immersion mode '%s' (known: geometric, blend)", mode);
  h->terms = parse_terms(&c);
  parse_env(&c, &h->env);
  h->blend_width = scalar(&c, "blend_width", 0.1, 0.0, 1);
  h->rotor_blend = scalar(&c, "rotor_blend", 0.05, 0.0, 1);
  int nd;
  h->dist[3] = 1.0;
  if (numbers(&c, "disturbance", h->dist, 4, &nd) && nd != 3 && nd != 4) {
    fail(&c, "disturbance", "expected 3 or 4 numbers (bias amplitude frequency [scale]), got %d",
         nd);
  }
  parse_rotors(&c, h);
  parse_bodies(&c, h);
  for (int r = 0; r < h->nrotor; r++) {
    h->rotor[r].row = -1;
    for (int i = 0; i < h->nbody; i++) {
      if (h->body[i].id == m->site_bodyid[h->rotor[r].site]) h->rotor[r].row = i;
    }
  }
  h->paper_u = calloc(h->nrotor ? h->nrotor : 1, sizeof(double));
  if (!h->paper_u) fail(&c, "instance", "out of memory");
  h->paper = hydro_paper_eligible(m, h);
  if (h->nadded) {
    int n6 = 6 * h->nadded, nv = m->nv;
    size_t n = (size_t)2 * n6 * nv + (size_t)2 * n6 * n6 + 9 * (size_t)n6 + 9 * (size_t)nv;
    h->work = calloc(n, sizeof(double));
    if (!h->work) fail(&c, "added_mass", "out of memory");
  }
  return h;
}

/* Registration and lifecycle of the huauv.fluid engine plugin (see hydro.h).

   Following MuJoCo's own plugins (plugin/actuator/pid.cc, plugin/elasticity): the
   configuration is parsed and checked in init, which MuJoCo also runs when it compiles the
   model, so a bad attribute fails the compile; each mjData owns its parsed instance in
   plugin_data (no globals, so several mjData, mujoco.rollout and mujoco.batch threads are
   independent); the outputs of the last evaluation are in plugin_state. */

#include <string.h>

#include "hydro.h"

static int nstate(const mjModel* m, int instance) {
  return hydro_count_bodies(m, instance) * OUT_BODY_WIDTH +
         hydro_count_rotors(m, instance) * OUT_ROTOR_WIDTH;
}

static int init(const mjModel* m, mjData* d, int instance) {
  hydro_instance* h = hydro_create(m, instance); /* NULL, with a warning, on a bad attribute */
  if (!h) return -1;
  d->plugin_data[instance] = (uintptr_t)h;
  return 0;
}

static void destroy(mjData* d, int instance) {
  hydro_free((hydro_instance*)d->plugin_data[instance]);
  d->plugin_data[instance] = 0;
}

/* mj_copyData: what one step carries from its passive to its actuator stage, and what the
   last actuator stage added to qfrc_passive, so the copy continues exactly as the source */
static void copy(mjData* dest, const mjModel* m, const mjData* src, int instance) {
  hydro_instance* to = (hydro_instance*)dest->plugin_data[instance];
  const hydro_instance* from = (const hydro_instance*)src->plugin_data[instance];
  if (!to || !from) return;
  memcpy(to->paper_rot, from->paper_rot, sizeof(to->paper_rot));
  memcpy(to->paper_u, from->paper_u, sizeof(double) * (from->nrotor ? from->nrotor : 1));
  memcpy(to->flow, from->flow, sizeof(double) * 6 * from->nbody);
  memcpy(to->amix, from->amix, sizeof(double) * AMIX_WIDTH * from->nbody);
  memcpy(to->gnow, from->gnow, sizeof(double) * GNOW_WIDTH * (m->ngeom ? m->ngeom : 1));
  memcpy(to->contrib, from->contrib, sizeof(double) * (m->nv ? 3 * m->nv : 1));
  to->passive_ran = from->passive_ran;
  to->contributed = from->contributed;
  to->early_applied = from->early_applied;
}

static void reset(const mjModel* m, mjtNum* state, void* data, int instance) {
  hydro_instance* h = (hydro_instance*)data;
  memset(state, 0, sizeof(mjtNum) * m->plugin_statenum[instance]);
  if (!h) return;
  h->passive_ran = h->contributed = h->early_applied = 0; /* mj_resetData zeroes qfrc_passive */
  for (int i = 0; i < h->nbody; i++) {
    state[i * OUT_BODY_WIDTH + OUT_BODY] = h->body[i].id;
    state[i * OUT_BODY_WIDTH + OUT_DENSITY] = h->env.rho_air;
  }
  for (int r = 0; r < h->nrotor; r++) {
    mjtNum* row = state + h->nbody * OUT_BODY_WIDTH + r * OUT_ROTOR_WIDTH;
    row[OUT_ACTUATOR] = h->rotor[r].actuator;
    row[OUT_EFFECTIVENESS] = 1.0;
    row[OUT_AIR] = 1.0;
  }
}

/* mujoco.batch's set_models runs an mjData made for one model on another (of the same
   layout, maybe another configuration): the instance is parsed again from the model it now
   runs on. The configuration was checked when that model was compiled. */
static hydro_instance* for_model(const mjModel* m, mjData* d, int instance) {
  hydro_instance* h = (hydro_instance*)d->plugin_data[instance];
  if (h->model == m) return h;
  hydro_instance* fresh = hydro_create(m, instance);
  if (!fresh) mju_error("huauv.fluid: the configuration of the model now stepped is invalid");
  hydro_free(h);
  d->plugin_data[instance] = (uintptr_t)fresh;
  return fresh;
}

static void compute(const mjModel* m, mjData* d, int instance, int capability) {
  hydro_instance* h = for_model(m, d, instance);
  mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
  hydro_frames(d, h);
  if (capability == mjPLUGIN_PASSIVE) {
    h->early_applied = 0; /* MuJoCo has just made qfrc_passive afresh */
    h->passive_ran = 1;
    h->passive(m, d, h, state);
    if (!hydro_actuator_stage_runs(m)) hydro_actuate_early(m, d, h);
    /* (MuJoCo calls this stage only when springs or dampers are enabled: hydro_fluid_on) */
  } else if (capability == mjPLUGIN_ACTUATOR) {
    hydro_actuate(m, d, h, state);
  }
}

mjPLUGIN_LIB_INIT(huauv_fluid) {
  mjpPlugin p;
  mjp_defaultPlugin(&p);
  p.name = HYDRO_NAME;
  p.capabilityflags = mjPLUGIN_PASSIVE | mjPLUGIN_ACTUATOR;
  p.nattribute = hydro_nattribute;
  p.attributes = hydro_attributes;
  p.nstate = nstate;
  p.init = init;
  p.destroy = destroy;
  p.copy = copy;
  p.reset = reset;
  p.compute = compute;
  mjp_registerPlugin(&p);
}

/* ---- read by huauv_mj.physics.hydro (ctypes): the state layout and the attribute names -------- */

static const struct {
  const char* name;
  int value;
} layout[] = {{"body_width", OUT_BODY_WIDTH}, {"rotor_width", OUT_ROTOR_WIDTH},
              {"body", OUT_BODY},             {"density", OUT_DENSITY},
              {"fraction", OUT_FRACTION},     {"volume", OUT_VOLUME},
              {"buoyancy_centre", OUT_CB},    {"disturbance", OUT_DISTURBANCE},
              {"surface", OUT_SURFACE},       {"fraction_rate", OUT_FRACTION_RATE},
              {"actuator", OUT_ACTUATOR},
              {"effectiveness", OUT_EFFECTIVENESS}, {"thrust", OUT_THRUST},
              {"height", OUT_HEIGHT},         {"air", OUT_AIR},
              {"ventilated", OUT_VENTILATED}};

const char* huauv_hydro_layout(int i, int* value) {
  if (i < 0 || i >= (int)(sizeof(layout) / sizeof(layout[0]))) return NULL;
  *value = layout[i].value;
  return layout[i].name;
}

const char* huauv_hydro_attribute(int i) {
  return i >= 0 && i < hydro_nattribute ? hydro_attributes[i] : NULL;
}

/* the registry slot of huauv.fluid: model instances with m->plugin[i] == slot are ours */
int huauv_hydro_slot(void) {
  int slot = -1;
  return mjp_getPlugin(HYDRO_NAME, &slot) ? slot : -1;
}

/* instance of d if it is huauv.fluid's, else NULL */
static const hydro_instance* ours(const mjData* d, int instance) {
  int slot = -1;
  if (instance < 0 || instance >= d->nplugin || !d->plugin_data[instance]) return NULL;
  if (!mjp_getPlugin(HYDRO_NAME, &slot) || d->plugin[instance] != slot) return NULL;
  return (const hydro_instance*)d->plugin_data[instance];
}

/* a body's coefficients as the instance uses them (defaults filled in from the geometry):
   volume, cob[3], drag[water, air][3], angular drag[water, air][3], added mass and inertia
   [6], and whether drag and added mass work geom by geom (1) or per body (0): 24 numbers.
   Returns 0, or -1 for no such instance or body. */
int huauv_hydro_coefficients(const mjData* d, int instance, int body, double* out) {
  const hydro_instance* h = ours(d, instance);
  if (!h) return -1;
  for (int i = 0; i < h->nbody; i++) {
    const hydro_body* b = h->body + i;
    if (b->id != body) continue;
    int k = 0;
    out[k++] = b->volume;
    for (int j = 0; j < 3; j++) out[k++] = h->mode == HYDRO_BLEND ? b->cob[j] : b->cvol[j];
    for (int md = 0; md < 2; md++) {
      for (int j = 0; j < 3; j++) out[k++] = b->drag[md][j];
    }
    for (int md = 0; md < 2; md++) {
      for (int j = 0; j < 3; j++) out[k++] = b->adrag[md][j];
    }
    for (int j = 0; j < 6; j++) out[k++] = b->added[j];
    out[k++] = b->geomdrag;
    out[k++] = b->geomadded;
    return 0;
  }
  return -1;
}

/* The water's surface height eta(x_i, y_i, t) as the instance's physics uses it (still level
   plus its waves), at n points; grad (2n numbers, may be NULL) gets d eta / dx, d eta / dy.
   For renderers: one formula, the plugin's. Returns 0, or -1 for no such instance. */
int huauv_hydro_surface(const mjData* d, int instance, int n, const double* xy, double t,
                        double* eta, double* grad) {
  const hydro_instance* h = ours(d, instance);
  if (!h) return -1;
  for (int i = 0; i < n; i++) {
    double g[2];
    eta[i] = hydro_surface(&h->env, xy[2 * i], xy[2 * i + 1], t, g);
    if (grad) {
      grad[2 * i] = g[0];
      grad[2 * i + 1] = g[1];
    }
  }
  return 0;
}

/* What the instance has worked out afresh for its own physics rather than kept, for tests:
   out[0] its sea's evaluations (the surface memo's misses, hydro_surface_at), out[1] the
   added-mass rows it blended (hydro_added_matrix), out[2] the lone bodies' systems it
   factored (hydro_added.c). Returns 0, or -1 for no such instance. */
int huauv_hydro_afresh(const mjData* d, int instance, long out[3]) {
  const hydro_instance* h = ours(d, instance);
  if (!h) return -1;
  out[0] = h->memo->evaluations, out[1] = h->blends, out[2] = h->factors;
  return 0;
}

/* a body's added-mass matrix as the last step used it: 6 x 6, its inertial frame, twist
   [v, omega] at the CoM, blended by the immersion the passive stage found (geom by geom, or
   the body's fraction). Returns 0, or -1 for no such instance or body. */
int huauv_hydro_added_matrix(const mjData* d, int instance, int body, double* out) {
  const hydro_instance* h = ours(d, instance);
  if (!h) return -1;
  for (int i = 0; i < h->nbody; i++) {
    if (h->body[i].id != body) continue;
    memcpy(out, h->amix + AMIX_WIDTH * i, 36 * sizeof(double));
    return 0;
  }
  return -1;
}

/* The compiled control dispatch for huauv_mj's mjcb_control (the fluid is the huauv.fluid
   engine plugin, hydro_*.c, and needs no callback).

   huauv_control: a rate divider, dispatched per model (by mjModel pointer). It forwards a
   model's control callback only on the steps where its fixed-rate loop runs, so the Python
   loop is not entered on the others. Where the model has a compiled controller
   (huauv_controller.c) it runs that instead of the Python loop, and writes the log rows,
   reading the fluid's outputs of the step from the plugin's state.

   Whatever a model has beside these (Python handlers, other models, foreign callbacks) is
   passed on to the callback that held the slot before: huauv_mj.callbacks installs its
   Python dispatcher first, through the bindings, and puts this function on top of it. */

#include <math.h>
#include <string.h>

#include <mujoco/mujoco.h>

#include "huauv_controller.h"

#define HUAUV_MAX_MODELS 256

typedef struct {
  const mjModel* model;
  huauv_controller* controller; /* NULL: no compiled controller */
  int python_control;  /* the model also has Python control handlers */
  long period;         /* control steps per call; 0: no divider (forward every step) */
  long next_step, last_step;
} huauv_entry;

typedef void (*huauv_callback)(const mjModel*, mjData*);

static huauv_entry entries[HUAUV_MAX_MODELS];
static int nentries = 0;
static huauv_callback below_control = NULL;
/* Models with no entry are passed down only if something foreign sits below our Python
   dispatcher; otherwise they get nothing, without entering Python at all. That also keeps
   MuJoCo's compiler (which steps an internal model) out of the Python bindings. */
static int foreign_control = 0;

static huauv_entry* find(const mjModel* m) {
  for (int i = 0; i < nentries; i++) {
    if (entries[i].model == m) return &entries[i];
  }
  return NULL;
}

/* ---- registration, called from Python through ctypes -------------------------------- */

int huauv_set(const mjModel* m, long period, huauv_controller* controller, int python_control) {
  huauv_entry* e = find(m);
  if (!e) {
    if (nentries == HUAUV_MAX_MODELS) return -1;
    e = &entries[nentries++];
    memset(e, 0, sizeof(*e));
    e->model = m;
    e->last_step = -1;
  }
  e->controller = controller;
  e->python_control = python_control;
  if (e->period != period) {
    e->period = period;
    e->next_step = 0;
    e->last_step = -1;
  }
  return 0;
}

void huauv_forget(const mjModel* m) {
  for (int i = 0; i < nentries; i++) {
    if (entries[i].model == m) {
      entries[i] = entries[--nentries];
      return;
    }
  }
}

void huauv_set_below(huauv_callback control, int foreign) {
  below_control = control;
  foreign_control = foreign;
}

/* The divider's phase: the next step it forwards and the last step it saw (ControlLoop's
   _next_step and _last_step). set: write them; else read them. Returns -1 for no entry. */
int huauv_divider_phase(const mjModel* m, long* next_step, long* last_step, int set) {
  huauv_entry* e = find(m);
  if (!e) return -1;
  if (set) {
    e->next_step = *next_step;
    e->last_step = *last_step;
  } else {
    *next_step = e->next_step;
    *last_step = e->last_step;
  }
  return 0;
}

void huauv_reset_divider(const mjModel* m) {
  huauv_entry* e = find(m);
  if (e) {
    e->next_step = 0;
    e->last_step = -1;
  }
}

/* A row of Simulation.run's log (huauv_mj/stepping.py: ROW) at a period's first step, once
   its command is in place: the state at the step's start, the command, the fluid's outputs
   for the step and the controller's. The plugin has run its passive stage for this step, so
   its density, disturbance and rotor effectiveness are in plugin_state; the thrust each
   rotor delivers is that effectiveness times MuJoCo's actuator force for the command. */
static void log_row(huauv_controller* c, const mjData* d) {
  if (!c->log_every) return;
  int phase = c->log_phase;
  c->log_phase = (phase + 1) % c->log_every;
  if (phase || c->log_rows >= HUAUV_REF_MAX) return;
  double* r = c->log[c->log_rows++];
  const mjtNum* q = d->qpos + c->qadr;
  const mjtNum* v = d->qvel + c->vadr;
  const mjtNum* fluid = d->plugin_state;
  int k = 0;
  r[k++] = d->time;
  for (int i = 0; i < 7; i++) r[k++] = q[i];
  huauv_quat_to_euler(q + 3, r + k);
  k += 3;
  for (int i = 0; i < 6; i++) r[k++] = v[i];
  for (int i = 0; i < 8; i++) r[k++] = d->ctrl[c->ctrl_ids[i]];
  for (int i = 0; i < 8; i++) {
    double u = c->act_ids[i] >= 0 ? d->act[c->act_ids[i]] : d->ctrl[c->ctrl_ids[i]];
    u = u < c->ctrl_lo[i] ? c->ctrl_lo[i] : (u > c->ctrl_hi[i] ? c->ctrl_hi[i] : u);
    r[k++] = fluid[c->fluid_eff[i]] * (c->rotor_gain[i] * u);
  }
  r[k++] = fluid[c->fluid_density];
  for (int i = 0; i < 6; i++) r[k++] = fluid[c->fluid_disturbance];
  for (int i = 0; i < 3; i++) r[k++] = c->last_ref[i];
  for (int i = 0; i < 3; i++) r[k++] = c->last_att_ref[i];
  for (int i = 0; i < 4; i++) r[k++] = c->last_wrench[i];
}

void huauv_control(const mjModel* m, mjData* d) {
  huauv_entry* e = find(m);
  if (!e) {
    if (foreign_control && below_control) below_control(m, d);
    return;
  }
  if (e->period > 0) {
    long k = (long)nearbyint(d->time / m->opt.timestep); /* half to even, as Python's round */
    if (k < e->last_step) e->next_step = k; /* time went backwards: the data was reset */
    e->last_step = k;
    if (k < e->next_step) return;
    e->next_step = k + e->period;
  }
  int python = e->python_control && below_control;
  if (!python && !e->controller) return;
  int updated = e->controller && huauv_controller_update(e->controller, m, d);
  if (python) below_control(m, d);
  if (updated) log_row(e->controller, d);
}

int huauv_controller_abi(void) { return (int)sizeof(huauv_controller); }

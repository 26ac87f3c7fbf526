/* The control-rate divider for huauv_mj's mjcb_control (the fluid is the huauv.fluid
   engine plugin, hydro_*.c, and needs no callback; the control laws are Python, compiled by
   numba, huauv_mj/sim/control_update.py).

   huauv_control: dispatched per model (by mjModel pointer), it forwards a model's control
   callback only on the steps where its fixed-rate loop runs, so Python is not entered on
   the others. Where the loop's update is compiled (a numba cfunc, with its context), it
   calls that instead, and Python only if the update reports that it could not run (no
   reference was prepared for it: the Python loop then prepares one and runs it). It
   decides when and what to call, nothing else.

   A vehicle of a mujoco.batch (huauv_mj.sim.batch_parts) is found from its data instead:
   many vehicles share one model there, each with its own update, context and schedule, in a
   huauv_vehicle whose address its data's last two userdata hold (with HUAUV_TAG beside it).
   The batch steps them on threads that hold no Python lock, so nothing is passed down to
   Python for them (a Python controller's compiled update takes the lock itself to call its
   update): an update that cannot run records the step, and the caller raises after the call.

   Whatever a model has beside these (Python handlers, other models, foreign callbacks) is
   passed on to the callback that held the slot before: huauv_mj.physics.dispatch installs its
   Python dispatcher first, through the bindings, and puts this function on top of it. */

#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

#define HUAUV_MAX_MODELS 256

/* a compiled update: 1 done, 0 not (Python must handle this step) */
typedef int (*huauv_update)(void** ctx, double time, mjtNum* qpos, mjtNum* qvel, mjtNum* ctrl,
                            mjtNum* act, mjtNum* plugin_state);

typedef struct {
  const mjModel* model;
  huauv_update update; /* NULL: the Python handler does the update */
  void** context;
  long period;         /* control steps per call; 0: no divider (forward every step) */
  long next_step, last_step;
} huauv_entry;

/* A vehicle of a batch: its data's userdata[nuserdata - 2] holds this struct's address (an
   integer below 2^53, exact in a double) and userdata[nuserdata - 1] HUAUV_TAG. Its layout is
   huauv_mj.physics.native.BatchVehicle's. */
#define HUAUV_TAG 1213546837.0 /* "HUAU" as an integer */

typedef struct {
  huauv_update update;
  void** context;
  long period;     /* control steps per update */
  long next_step, last_step;
  long failed;     /* 1 + the step of the first update that could not run; 0: none */
  long timed;      /* 1: add each update's time to seconds (a monotonic clock: an update of a
                      microsecond is seldom preempted, and a thread's CPU clock costs more) */
  double seconds;
} huauv_vehicle;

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

int huauv_set(const mjModel* m, long period, huauv_update update, void** context) {
  huauv_entry* e = find(m);
  if (!e) {
    if (nentries == HUAUV_MAX_MODELS) return -1;
    e = &entries[nentries++];
    memset(e, 0, sizeof(*e));
    e->model = m;
    e->last_step = -1;
  }
  e->update = update;
  e->context = context;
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

long huauv_vehicle_size(void) { return (long)sizeof(huauv_vehicle); }

void huauv_set_below(huauv_callback control, int foreign) {
  below_control = control;
  foreign_control = foreign;
}

/* The divider's phase: the next step it forwards and the last step it saw (ControlLoop.phase). set: write them; else read them. Returns -1 for no entry. */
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

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The step of d if a loop of ``period`` steps is due at it (advancing its schedule), else
   -1. The step count is rounded half to even, as Python's round. */
static long due(const mjModel* m, const mjData* d, long period, long* next_step,
                long* last_step) {
  long k = (long)nearbyint(d->time / m->opt.timestep);
  if (k < *last_step) *next_step = k; /* time went backwards: the data was reset */
  *last_step = k;
  if (k < *next_step) return -1;
  *next_step = k + period;
  return k;
}

static void vehicle_control(const mjModel* m, mjData* d, huauv_vehicle* v) {
  if (v->failed) return; /* after a failure the command is held */
  long k = due(m, d, v->period, &v->next_step, &v->last_step);
  if (k < 0) return;
  double start = v->timed ? now() : 0.0;
  int done = v->update(v->context, d->time, d->qpos, d->qvel, d->ctrl, d->act, d->plugin_state);
  if (v->timed) v->seconds += now() - start;
  if (!done) v->failed = 1 + k;
}

void huauv_control(const mjModel* m, mjData* d) {
  if (m->nuserdata >= 2 && d->userdata[m->nuserdata - 1] == HUAUV_TAG) {
    vehicle_control(m, d, (huauv_vehicle*)(uintptr_t)d->userdata[m->nuserdata - 2]);
    return;
  }
  huauv_entry* e = find(m);
  if (!e) {
    if (foreign_control && below_control) below_control(m, d);
    return;
  }
  if (e->period > 0 && due(m, d, e->period, &e->next_step, &e->last_step) < 0) return;
  if (e->update &&
      e->update(e->context, d->time, d->qpos, d->qvel, d->ctrl, d->act, d->plugin_state)) {
    return;
  }
  if (below_control) below_control(m, d);
}

/* Compiled fast path for huauv_mj's MuJoCo callbacks.

   Two pieces, both dispatched per model (by mjModel pointer), both optional:

   * huauv_passive: the fluid forces of huauv_mj/fluid.py (FluidModel.passive), term for term
     and in the same floating-point order. The Python class stays the reference; the tests
     compare the two.
   * huauv_control: a rate divider. It forwards a model's control callback only on the steps
     where its fixed-rate loop runs, so the Python loop is not entered on the others. Where
     the model has a compiled controller (huauv_controller.c) it runs that instead of the
     Python loop. Where the model has a native fluid, a command changed in the control phase
     is corrected for in the same step (FluidModel.command_changed, done here).

   Whatever a model has beside these (Python handlers, other models, foreign callbacks) is
   passed on to the callback that held the slot before: huauv_mj.callbacks installs its
   Python dispatcher first, through the bindings, and puts these functions on top of it.
   Only struct fields are read, so the library needs MuJoCo's headers, not its library. */

#include <math.h>
#include <string.h>

#include <mujoco/mujoco.h>

#include "huauv_controller.h"

#define HUAUV_MAX_MODELS 256

typedef struct {
  /* configuration, written once by Python */
  int qadr, vadr;
  int ctrl_ids[8];
  int act_ids[8]; /* >= 0: a lagged rotor, which thrusts with d->act[act_ids[i]] */
  int buoyancy, linear_drag, angular_drag, gyroscopic, medium, uncertainty;
  double dt, mass, ix, iy, iz, volume, gravity, cob_offset;
  double r_c, rho_air, rho_water;
  double drag_linear[3], drag_angular[3];
  double rotors[8][3], yaw[8], lo[8], hi[8], gyro[8], gain[8];
  double reach, blend, air_max, water_max;
  double unc_scale, unc_bias, unc_amplitude, unc_frequency;
  /* outputs of the last evaluation, read by Python */
  double density, disturbance;
  double rot[9], eff[8], effective_thrust[8];
} huauv_fluid;

typedef struct {
  const mjModel* model;
  huauv_fluid* fluid;  /* NULL: no native fluid */
  int python_passive;  /* the model also has Python passive handlers */
  huauv_controller* controller; /* NULL: no compiled controller */
  int python_control;  /* the model also has Python control handlers */
  long period;         /* control steps per call; 0: no divider (forward every step) */
  long next_step, last_step;
} huauv_entry;

typedef void (*huauv_callback)(const mjModel*, mjData*);

static huauv_entry entries[HUAUV_MAX_MODELS];
static int nentries = 0;
static huauv_callback below_passive = NULL, below_control = NULL;
/* Models with no entry are passed down only if something foreign sits below our Python
   dispatcher; otherwise they get nothing, without entering Python at all. That also keeps
   MuJoCo's compiler (which steps an internal model) out of the Python bindings. */
static int foreign_passive = 0, foreign_control = 0;

static huauv_entry* find(const mjModel* m) {
  for (int i = 0; i < nentries; i++) {
    if (entries[i].model == m) return &entries[i];
  }
  return NULL;
}

/* ---- registration, called from Python through ctypes -------------------------------- */

int huauv_set(const mjModel* m, huauv_fluid* fluid, int python_passive, long period,
              huauv_controller* controller, int python_control) {
  huauv_entry* e = find(m);
  if (!e) {
    if (nentries == HUAUV_MAX_MODELS) return -1;
    e = &entries[nentries++];
    memset(e, 0, sizeof(*e));
    e->model = m;
    e->last_step = -1;
  }
  e->fluid = fluid;
  e->python_passive = python_passive;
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

void huauv_set_below(huauv_callback passive, huauv_callback control, int foreign_p,
                     int foreign_c) {
  below_passive = passive;
  below_control = control;
  foreign_passive = foreign_p;
  foreign_control = foreign_c;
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

/* ---- the fluid ----------------------------------------------------------------------- */

static void fluid_passive(huauv_fluid* p, mjData* d) {
  const mjtNum* qpos = d->qpos + p->qadr;
  const mjtNum* qvel = d->qvel + p->vadr;
  double z = qpos[2], qw = qpos[3], qx = qpos[4], qy = qpos[5], qz = qpos[6];
  double vx = qvel[0], vy = qvel[1], vz = qvel[2], wx = qvel[3], wy = qvel[4], wz = qvel[5];
  double n = qw * qw + qx * qx + qy * qy + qz * qz;
  double s2 = 2.0 / n;
  double r00 = 1.0 - s2 * (qy * qy + qz * qz);
  double r01 = s2 * (qx * qy - qw * qz);
  double r02 = s2 * (qx * qz + qw * qy);
  double r10 = s2 * (qx * qy + qw * qz);
  double r11 = 1.0 - s2 * (qx * qx + qz * qz);
  double r12 = s2 * (qy * qz - qw * qx);
  double r20 = s2 * (qx * qz - qw * qy);
  double r21 = s2 * (qy * qz + qw * qx);
  double r22 = 1.0 - s2 * (qx * qx + qy * qy);
  double rot[9] = {r00, r01, r02, r10, r11, r12, r20, r21, r22};
  memcpy(p->rot, rot, sizeof(rot));

  double s = (p->r_c - z) / (2.0 * p->r_c);
  s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
  double rho = p->rho_air + s * (p->rho_water - p->rho_air);
  p->density = rho;

  double fx = 0.0, fy = 0.0, fz = 0.0, bx = 0.0, by = 0.0, bz = 0.0;
  double tx = 0.0, ty = 0.0, tz = 0.0, dt = p->dt;
  if (p->buoyancy) {
    double buoy = rho * p->volume * p->gravity;
    fz += buoy;
    tx -= p->cob_offset * buoy * r21;
    ty += p->cob_offset * buoy * r20;
  }
  if (p->linear_drag) {
    double ux = r00 * vx + r10 * vy + r20 * vz;
    double uy = r01 * vx + r11 * vy + r21 * vz;
    double uz = r02 * vx + r12 * vy + r22 * vz;
    double half = 0.5 * rho * sqrt(vx * vx + vy * vy + vz * vz);
    double kx = half * p->drag_linear[0], ky = half * p->drag_linear[1];
    double kz = half * p->drag_linear[2];
    double mdt = dt / p->mass;
    bx -= kx * ux / (1.0 + kx * mdt);
    by -= ky * uy / (1.0 + ky * mdt);
    bz -= kz * uz / (1.0 + kz * mdt);
  }
  if (p->angular_drag) {
    double half = 0.5 * rho * sqrt(wx * wx + wy * wy + wz * wz);
    double cx = half * p->drag_angular[0], cy = half * p->drag_angular[1];
    double cz = half * p->drag_angular[2];
    tx -= cx * wx / (1.0 + cx * dt / p->ix);
    ty -= cy * wy / (1.0 + cy * dt / p->iy);
    tz -= cz * wz / (1.0 + cz * dt / p->iz);
  }
  double u[8];
  for (int i = 0; i < 8; i++) {
    double ui = p->act_ids[i] >= 0 ? d->act[p->act_ids[i]] : d->ctrl[p->ctrl_ids[i]];
    u[i] = ui < p->lo[i] ? p->lo[i] : (ui > p->hi[i] ? p->hi[i] : ui);
  }
  if (p->gyroscopic) { /* rotor speeds follow the command, before any weakening */
    double h = 0.0;
    for (int i = 0; i < 8; i++) {
      if (u[i] != 0.0) h += p->gyro[i] * copysign(sqrt(fabs(u[i])), u[i]);
    }
    tx -= wy * h;
    ty += wx * h;
  }
  for (int i = 0; i < 8; i++) {
    if (p->gain[i] != 1.0) u[i] = p->gain[i] * u[i]; /* a weakened rotor delivers k u */
  }
  for (int i = 0; i < 8; i++) {
    double air;
    if (!p->medium) {
      p->eff[i] = 1.0;
      continue;
    }
    if (z > p->reach) {
      air = 1.0;
    } else if (z < -p->reach) {
      air = 0.0;
    } else {
      double w = p->blend;
      double sb = (z + r20 * p->rotors[i][0] + r21 * p->rotors[i][1] + r22 * p->rotors[i][2] + w)
                  / (2.0 * w);
      air = sb <= 0.0 ? 0.0 : (sb >= 1.0 ? 1.0 : sb * sb * (3.0 - 2.0 * sb));
    }
    p->eff[i] = i < 4 ? air : 1.0 - air;
  }
  for (int i = 0; i < 8; i++) {
    p->effective_thrust[i] = p->eff[i] * u[i];
    double lost = (p->eff[i] - 1.0) * u[i];
    if (lost != 0.0) {
      bz += lost;
      tx += p->rotors[i][1] * lost;
      ty -= p->rotors[i][0] * lost;
      tz += p->yaw[i] * lost;
    }
  }
  double lam = 0.0;
  if (p->uncertainty) {
    lam = p->unc_scale * (p->unc_bias + p->unc_amplitude * sin(p->unc_frequency * d->time));
  }
  if (lam != 0.0) {
    double mlam = p->mass * lam;
    fx += mlam;
    fy += mlam;
    fz += mlam;
    tx += p->ix * lam;
    ty += p->iy * lam;
    tz += p->iz * lam;
  }
  p->disturbance = lam;

  mjtNum* q = d->qfrc_passive + p->vadr;
  q[0] = q[0] + fx + r00 * bx + r01 * by + r02 * bz;
  q[1] = q[1] + fy + r10 * bx + r11 * by + r12 * bz;
  q[2] = q[2] + fz + r20 * bx + r21 * by + r22 * bz;
  q[3] = q[3] + tx;
  q[4] = q[4] + ty;
  q[5] = q[5] + tz;
}

/* ---- the callbacks MuJoCo calls ------------------------------------------------------ */

void huauv_passive(const mjModel* m, mjData* d) {
  huauv_entry* e = find(m);
  if (!e) {
    if (foreign_passive && below_passive) below_passive(m, d);
    return;
  }
  if (e->fluid) {
    fluid_passive(e->fluid, d);
    if (!e->python_passive) return;
  }
  if (below_passive) below_passive(m, d);
}

/* A command written inside mjcb_control arrives after the passive phase has used the old
   one: add (e_i - 1)(new_i - old_i) for each rotor, as FluidModel.command_changed does. */
static void fluid_command_changed(huauv_fluid* p, mjData* d, const double* old) {
  double bz = 0.0, tx = 0.0, ty = 0.0, tz = 0.0;
  int changed = 0;
  for (int i = 0; i < 8; i++) {
    if (p->act_ids[i] >= 0) continue; /* its force this step is its state */
    double un = d->ctrl[p->ctrl_ids[i]];
    un = p->gain[i] * (un < p->lo[i] ? p->lo[i] : (un > p->hi[i] ? p->hi[i] : un));
    double delta = un - p->gain[i] * old[i];
    if (delta == 0.0) continue;
    changed = 1;
    p->effective_thrust[i] = p->eff[i] * un;
    double lost = (p->eff[i] - 1.0) * delta;
    if (lost != 0.0) {
      bz += lost;
      tx += p->rotors[i][1] * lost;
      ty -= p->rotors[i][0] * lost;
      tz += p->yaw[i] * lost;
    }
  }
  if (!changed) return;
  mjtNum* q = d->qfrc_passive + p->vadr;
  q[0] += p->rot[2] * bz;
  q[1] += p->rot[5] * bz;
  q[2] += p->rot[8] * bz;
  q[3] += tx;
  q[4] += ty;
  q[5] += tz;
}

/* A row of Simulation.run's log (huauv_mj/stepping.py: ROW) at a period's first step, once
   its command is in place: the state at the step's start, the command, the fluid's outputs
   for the step and the controller's. */
static void log_row(huauv_controller* c, const huauv_fluid* p, const mjData* d) {
  if (!c->log_every) return;
  int phase = c->log_phase;
  c->log_phase = (phase + 1) % c->log_every;
  if (phase || c->log_rows >= HUAUV_REF_MAX) return;
  double* r = c->log[c->log_rows++];
  const mjtNum* q = d->qpos + c->qadr;
  const mjtNum* v = d->qvel + c->vadr;
  int k = 0;
  r[k++] = d->time;
  for (int i = 0; i < 7; i++) r[k++] = q[i];
  huauv_quat_to_euler(q + 3, r + k);
  k += 3;
  for (int i = 0; i < 6; i++) r[k++] = v[i];
  for (int i = 0; i < 8; i++) r[k++] = d->ctrl[c->ctrl_ids[i]];
  for (int i = 0; i < 8; i++) r[k++] = p->effective_thrust[i];
  r[k++] = p->density;
  for (int i = 0; i < 6; i++) r[k++] = p->disturbance;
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
  double old[8];
  huauv_fluid* p = e->fluid;
  if (p) {
    for (int i = 0; i < 8; i++) {
      double u = d->ctrl[p->ctrl_ids[i]];
      old[i] = u < p->lo[i] ? p->lo[i] : (u > p->hi[i] ? p->hi[i] : u);
    }
  }
  int updated = e->controller && huauv_controller_update(e->controller, m, d);
  if (python) below_control(m, d);
  if (p) fluid_command_changed(p, d, old);
  if (updated && p) log_row(e->controller, p, d);
}

int huauv_abi(void) { return (int)sizeof(huauv_fluid); }

int huauv_controller_abi(void) { return (int)sizeof(huauv_controller); }

/* The compiled control law (see huauv_controller.h). Every function names the Python it
   ports; the expressions keep Python's evaluation order (left to right) so that, with
   -ffp-contract=off, the two paths give the same bits. */

#include "huauv_controller.h"

#include <math.h>
#include <string.h>

#define PI 3.141592653589793

/* Python's float % (the result takes the divisor's sign) */
static double py_mod(double x, double y) {
  double r = fmod(x, y);
  if (r != 0.0) {
    if ((y < 0.0) != (r < 0.0)) r += y;
  } else {
    r = copysign(0.0, y);
  }
  return r;
}

/* controllers/pid.py, backstepping.py: _wrap */
static double wrap(double a) { return py_mod(a + PI, 2.0 * PI) - PI; }

static double clamp(double x, double bound) {
  return x > bound ? bound : (x < -bound ? -bound : x);
}

/* huauv_mj/params.py: density */
static double density(const huauv_controller* c, double z) {
  double s = (c->r_c - z) / (2.0 * c->r_c);
  s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
  return c->rho_air + s * (c->rho_water - c->rho_air);
}

/* huauv_mj/sensing.py: quat_to_euler */
void huauv_quat_to_euler(const double* q, double* e) {
  double w = q[0], x = q[1], y = q[2], z = q[3];
  e[0] = atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  double s = 2.0 * (w * y - z * x);
  s = s < 1.0 ? s : 1.0;   /* min(1.0, s): 1.0 unless s < 1.0 (so NaN gives 1.0) */
  s = s > -1.0 ? s : -1.0; /* max(-1.0, s) */
  e[1] = asin(s);
  e[2] = atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

/* controllers/base.py: euler_rates */
static void euler_rates(const double* eul, const double* om, double* out) {
  double a = eul[0], b = eul[1], p = om[0], q = om[1], r = om[2];
  double sa = sin(a), ca = cos(a), cb = cos(b);
  cb = fabs(cb) > 1e-6 ? cb : copysign(1e-6, cb);
  double tb = sin(b) / cb;
  out[0] = p + sa * tb * q + ca * tb * r;
  out[1] = ca * q - sa * r;
  out[2] = (sa * q + ca * r) / cb;
}

/* controllers/cascade.py: thrust_and_tilt; out = (thrust, alpha_ref, beta_ref) */
static void thrust_and_tilt(const huauv_controller* c, const double* acc, double yaw,
                            const double* eul, double max_tilt, double* out) {
  double ax = acc[0], ay = acc[1], az = acc[2], a_min = c->a_min, fwd, side;
  double fade = az / a_min;
  fade = fade < 0.0 ? 0.0 : (fade > 1.0 ? 1.0 : fade);
  double az_up = az > a_min ? az : a_min;
  if (yaw == 0.0) {
    fwd = ax;
    side = -ay;
  } else {
    double cg = cos(yaw), sg = sin(yaw);
    fwd = ax * cg + ay * sg;
    side = ax * sg - ay * cg;
  }
  double beta = atan(fwd / az_up);
  double alpha = asin(side / sqrt(fwd * fwd + side * side + az_up * az_up));
  beta = fade * clamp(beta, max_tilt);
  alpha = fade * clamp(alpha, max_tilt);
  double tilt = cos(eul[0]) * cos(eul[1]);
  out[0] = c->mass * az / (tilt > 0.5 ? tilt : 0.5);
  out[1] = alpha;
  out[2] = beta;
}

/* controllers/pid.py: PID._integrate */
static double integrate(double* store, double e, double dt, double ki, double limit) {
  if (ki <= 0.0) {
    *store = 0.0;
    return 0.0;
  }
  double bound = limit / ki;
  double x = clamp(*store + e * dt, bound);
  *store = x;
  return ki * x;
}

static double step_dt(huauv_controller* c, double t) {
  double dt = 0.0;
  if (c->has_t_prev) {
    dt = t - c->t_prev;
    if (0.0 > dt) dt = 0.0; /* max(t - t_prev, 0.0) */
  }
  c->t_prev = t;
  c->has_t_prev = 1;
  return dt;
}

/* controllers/pid.py: PID.update */
static void pid_update(huauv_controller* c, const double* pos, const double* vel,
                       const double* eul, const double* om, const double* ref, double t,
                       double* wrench) {
  double dt = step_dt(c, t), z = pos[2], acc[3], tt[3], rates[3];
  int w = z >= 0.0 ? 0 : 1;
  const double(*g)[3] = c->pid[w];
  double lim_pos = c->pid_limit[w][0], lim_att = c->pid_limit[w][1];
  for (int i = 0; i < 3; i++) {
    double e = pos[i] - ref[i], de = vel[i] - ref[3 + i], kp = g[0][i];
    double e_int = fabs(e) < 10.0 * lim_pos / (1e-9 > kp ? 1e-9 : kp) ? e : 0.0;
    double integ = integrate(&c->int_pos[i], e_int, dt, g[1][i], lim_pos);
    acc[i] = ref[6 + i] - kp * e - g[2][i] * de - integ;
  }
  acc[2] += (c->mass - density(c, z) * c->volume) * c->gravity / c->mass;
  thrust_and_tilt(c, acc, ref[9], eul, z >= 0.0 ? c->max_tilt : c->max_tilt_water, tt);
  c->last_att_ref[0] = tt[1];
  c->last_att_ref[1] = tt[2];
  c->last_att_ref[2] = ref[9];
  euler_rates(eul, om, rates);
  wrench[0] = tt[0];
  for (int j = 0; j < 3; j++) {
    double e = eul[j] - c->last_att_ref[j], kp = g[3][j];
    if (j == 2) e = wrap(e);
    double e_int = fabs(e) < 10.0 * lim_att / (1e-9 > kp ? 1e-9 : kp) ? e : 0.0;
    double integ = integrate(&c->int_att[j], e_int, dt, g[4][j], lim_att);
    double u = -kp * e - g[5][j] * rates[j] - integ;
    wrench[1 + j] = c->inertia[j] * u;
  }
}

/* controllers/backstepping.py: Backstepping._channel */
static double channel(huauv_controller* c, int i, double e1, double de1, double f,
                      double acc_d, double dt) {
  const double* k = c->chan[i];
  double k1 = k[0], k2 = k[1], k3 = k[2], bound = k[3], phi = k[4];
  double e2 = de1 + k1 * e1;
  c->e2[i] = e2;
  double u = -f + acc_d - k2 * e2 - k1 * de1;
  if (c->kind == HUAUV_ROBUST) {
    double drive;
    if (phi <= 0.0) {
      drive = e2 > 0.0 ? 1.0 : (e2 < 0.0 ? -1.0 : 0.0);
    } else {
      drive = e2 / phi;
      drive = drive > 1.0 ? 1.0 : (drive < -1.0 ? -1.0 : drive);
    }
    double lam = clamp(c->lam[i] - k3 * drive * dt, bound);
    c->lam[i] = lam;
    u += lam;
  }
  return u;
}

/* controllers/backstepping.py: Backstepping.update, with controllers/nominal.py's
   NominalModel.translational and .rotational (rotor_momentum 0) */
static void backstepping_update(huauv_controller* c, const double* pos, const double* vel,
                                const double* eul, const double* om, const double* ref,
                                double t, double* wrench) {
  double dt = step_dt(c, t), z = pos[2], acc[3], tt[3], rates[3], f_pos[3], f_att[3];
  double rho = density(c, z);
  const double* v = c->drag_measured ? vel : ref + 3;
  double speed = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  double cd = rho * speed / (2.0 * c->mass);
  f_pos[0] = -cd * c->drag_linear[0] * v[0];
  f_pos[1] = -cd * c->drag_linear[1] * v[1];
  f_pos[2] = -(c->mass - rho * c->volume) * c->gravity / c->mass - cd * c->drag_linear[2] * v[2];
  for (int i = 0; i < 3; i++) {
    acc[i] = channel(c, i, pos[i] - ref[i], vel[i] - ref[3 + i], f_pos[i], ref[6 + i], dt);
  }
  thrust_and_tilt(c, acc, ref[9], eul, z >= 0.0 ? c->max_tilt : c->max_tilt_water, tt);
  double att_ref[3] = {tt[1], tt[2], ref[9]};
  memcpy(c->last_att_ref, att_ref, sizeof(att_ref));
  if (c->has_att_prev && dt > 0.0 && c->ref_rate_filter > 0.0) {
    double blend = dt / (dt + c->ref_rate_filter);
    for (int j = 0; j < 3; j++) {
      double raw = wrap(att_ref[j] - c->att_ref_prev[j]) / dt;
      c->att_rate_ref[j] += blend * (raw - c->att_rate_ref[j]);
    }
  }
  memcpy(c->att_ref_prev, att_ref, sizeof(att_ref));
  c->has_att_prev = 1;
  euler_rates(eul, om, rates);
  const double* dr = c->drag_measured ? rates : c->att_rate_ref;
  double ip = c->inertia[0], iq = c->inertia[1], ir = c->inertia[2];
  double ad = rates[0], bd = rates[1], gd = rates[2], h = 0.0;
  double eta = sqrt(dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]);
  double restoring = rho * c->volume * c->gravity * c->cob_offset;
  const double* dz = c->drag_angular;
  f_att[0] = bd * gd * (iq - ir) / ip - h * bd / ip - restoring * sin(eul[0]) / ip -
             rho * dz[0] * eta * dr[0] / (2.0 * ip);
  f_att[1] = ad * gd * (ir - ip) / iq + h * ad / iq - restoring * sin(eul[1]) / iq -
             rho * dz[1] * eta * dr[1] / (2.0 * iq);
  f_att[2] = ad * bd * (ip - iq) / ir - rho * dz[2] * eta * dr[2] / (2.0 * ir);
  wrench[0] = tt[0];
  for (int j = 0; j < 3; j++) {
    double e1 = eul[j] - att_ref[j];
    if (j == 2) e1 = wrap(e1);
    double u = channel(c, 3 + j, e1, rates[j] - c->att_rate_ref[j], f_att[j], 0.0, dt);
    wrench[1 + j] = c->inertia[j] * u;
  }
}

/* controllers/nominal.py: NominalModel.layer_effectiveness */
static void layer_effectiveness(const huauv_controller* c, double z, const double* eul,
                                double* out) {
  if (z > c->reach || z < -c->reach) {
    double air = z > c->reach ? 1.0 : 0.0;
    for (int i = 0; i < 8; i++) out[i] = i < 4 ? air : 1.0 - air;
    return;
  }
  double a = eul[0], b = eul[1], w = c->rotor_blend;
  double r20 = -sin(b), r21 = sin(a) * cos(b), r22 = cos(a) * cos(b);
  for (int i = 0; i < 8; i++) {
    const double* r = c->rotors[i];
    double x = (z + r20 * r[0] + r21 * r[1] + r22 * r[2] + w) / (2.0 * w);
    double air = x <= 0.0 ? 0.0 : (x >= 1.0 ? 1.0 : x * x * (3.0 - 2.0 * x));
    out[i] = i < 4 ? air : 1.0 - air;
  }
}

/* huauv_mj/contact_gate.py: ContactGate.update, for the steps after this one */
static void contact_gate(const huauv_controller* c, const mjModel* m, const mjData* d) {
  const mjtNum* q = d->qpos + c->qadr;
  const mjtNum* v = d->qvel + c->vadr;
  double speed = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  double clearance = q[2] - c->gate_radius - c->gate_floor;
  mjOption* opt = (mjOption*)&m->opt; /* a flag the next steps read; the model is ours */
  if (clearance > c->gate_margin + 2.0 * speed * c->gate_horizon) {
    opt->disableflags |= mjDSBL_CONTACT;
  } else {
    opt->disableflags &= ~mjDSBL_CONTACT;
  }
}

/* huauv_mj/control_loop.py: ControlLoop.control, from the state onwards */
int huauv_controller_update(huauv_controller* c, const mjModel* m, mjData* d) {
  if (c->ref_next >= c->ref_count) {
    c->error = HUAUV_NO_REFERENCE;
    return 0;
  }
  if (c->ref_time[c->ref_next] != d->time) {
    c->error = HUAUV_TIME_MISMATCH;
    return 0;
  }
  if (c->gate_active) contact_gate(c, m, d);
  const double* ref = c->ref[c->ref_next];
  const double* n = c->draws[c->ref_next];
  c->ref_next++;
  const mjtNum* qpos = d->qpos + c->qadr;
  const mjtNum* qvel = d->qvel + c->vadr;
  double pos[3], vel[3], eul[3], om[3], wrench[4], eff[8], command[8];
  huauv_quat_to_euler(qpos + 3, eul);
  for (int i = 0; i < 3; i++) {
    pos[i] = qpos[i];
    vel[i] = qvel[i];
    om[i] = qvel[3 + i];
  }
  if (c->noise) { /* huauv_mj/sensing.py: read_state */
    for (int i = 0; i < 3; i++) {
      pos[i] = pos[i] + c->noise_sigma[0] * n[i];
      vel[i] = vel[i] + c->noise_sigma[1] * n[3 + i];
      eul[i] = eul[i] + c->noise_sigma[2] * n[6 + i];
      om[i] = om[i] + c->noise_sigma[3] * n[9 + i];
    }
  }
  if (c->kind == HUAUV_PID) {
    pid_update(c, pos, vel, eul, om, ref, d->time, wrench);
  } else {
    backstepping_update(c, pos, vel, eul, om, ref, d->time, wrench);
  }
  layer_effectiveness(c, pos[2], eul, eff);
  huauv_allocate(c, wrench, pos[2], eff, command);
  if (c->delay > 0) { /* a fault: the command reaches the rotors delay periods late */
    if (c->npending >= HUAUV_DELAY_MAX) { /* Python refuses delay >= HUAUV_DELAY_MAX */
      c->error = HUAUV_QUEUE_FULL;
      return 0;
    }
    memcpy(c->pending[c->npending++], command, sizeof(command));
    if (c->npending <= c->delay) {
      for (int i = 0; i < 8; i++) command[i] = d->ctrl[c->ctrl_ids[i]];
    } else {
      memcpy(command, c->pending[0], sizeof(command));
      memmove(c->pending[0], c->pending[1], sizeof(c->pending[0]) * (--c->npending));
    }
  }
  for (int i = 0; i < 8; i++) d->ctrl[c->ctrl_ids[i]] = command[i];
  c->calls++;
  memcpy(c->last_ref, ref, sizeof(c->last_ref));
  memcpy(c->last_wrench, wrench, sizeof(wrench));
  memcpy(c->last_command, command, sizeof(command));
  return 1;
}

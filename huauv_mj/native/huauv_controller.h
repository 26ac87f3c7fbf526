/* The compiled control law: one fixed-rate update of huauv_mj.control_loop.ControlLoop.

   huauv_controller.c (with huauv_allocation.c) ports, term for term and in the same floating-point order, the Python
   reference: controllers/pid.py, controllers/backstepping.py, controllers/cascade.py,
   controllers/nominal.py, controllers/allocation.py, controllers/base.py:euler_rates and
   huauv_mj/sensing.py:read_state. The gains, limits and allocation matrices are copied from
   the Python objects (huauv_mj/compiled_control.py), so there is one source for each number;
   tests/test_compiled_control.py compares the two paths log for log.

   The reference (and the sensor-noise draws) are not computed here: Python fills a table
   for the control updates of the next stretch of steps, each row tagged with the simulated
   time of the update it is for. Each update also runs the contact gate
   (huauv_mj/contact_gate.py) and, every log_every updates, huauv_native.c writes a log row
   with Simulation.run's columns (huauv_mj/stepping.py: ROW), the fluid's columns read from
   the huauv.fluid plugin's state. */

#ifndef HUAUV_CONTROLLER_H
#define HUAUV_CONTROLLER_H

#include <mujoco/mujoco.h>

#define HUAUV_REF_MAX 256
#define HUAUV_DELAY_MAX 16
#define HUAUV_LOG_WIDTH 50

enum { HUAUV_PID = 0, HUAUV_BACKSTEPPING = 1, HUAUV_ROBUST = 2 };

/* error codes left in huauv_controller.error (0: none) */
enum { HUAUV_NO_REFERENCE = 1, HUAUV_TIME_MISMATCH = 2, HUAUV_QUEUE_FULL = 3 };

typedef struct {
  /* configuration, written once by Python */
  int kind, drag_measured, noise, delay;
  int qadr, vadr;
  int ctrl_ids[8];
  int act_ids[8];           /* >= 0: a lagged rotor, which thrusts with d->act[act_ids[i]] */
  /* where huauv.fluid keeps its outputs for the vehicle (indices into d->plugin_state) */
  int fluid_density, fluid_disturbance, fluid_eff[8];
  double rotor_gain[8];     /* thrust per unit command (actuator gain) */
  double ctrl_lo[8], ctrl_hi[8]; /* the plant's ctrlrange, which MuJoCo clamps ctrl to */
  double mass, inertia[3], volume, gravity, cob_offset, r_c, rho_air, rho_water;
  double drag_linear[3], drag_angular[3];
  double rotors[8][3], reach, rotor_blend;
  double max_tilt, max_tilt_water, a_min;
  double noise_sigma[4];    /* pos, vel, euler, omega */
  double pid[2][6][3];      /* [air, water][kp_pos ki_pos kd_pos kp_att ki_att kd_att][axis] */
  double pid_limit[2][2];   /* [air, water][i_limit_pos, i_limit_att] */
  double chan[6][5];        /* per channel x y z alpha beta gamma: k1 k2 k3 bound phi */
  double ref_rate_filter;
  double inv[2][4][4], unit[2][4], room[2], lo[8], hi[8], handover, min_eff;
  /* controller state, loaded from and written back to the Python objects */
  int has_t_prev, has_att_prev, npending, error;
  long calls;
  double t_prev, int_pos[3], int_att[3], lam[6], e2[6], att_ref_prev[3], att_rate_ref[3];
  double pending[HUAUV_DELAY_MAX][8];
  /* the table for the next updates: time, reference (pos vel acc yaw), 12 normal draws */
  int ref_count, ref_next;
  double ref_time[HUAUV_REF_MAX], ref[HUAUV_REF_MAX][10], draws[HUAUV_REF_MAX][12];
  /* outputs of the last update, read by Python */
  double last_ref[10], last_att_ref[3], last_wrench[4], last_command[8];
  /* the contact gate: while the vehicle is far above the floor, mjDSBL_CONTACT is set */
  int gate_active;
  double gate_floor, gate_radius, gate_margin, gate_horizon;
  /* log rows since Python last took them; log_every 0: none */
  int log_every, log_phase, log_rows;
  double log[HUAUV_REF_MAX][HUAUV_LOG_WIDTH];
} huauv_controller;

/* One update at d->time; returns 0 (and sets c->error) where it had no prepared reference. */
int huauv_controller_update(huauv_controller* c, const mjModel* m, mjData* d);

void huauv_quat_to_euler(const double* q, double* e);

/* Rotor thrusts 1-8 for wrench (T, roll, pitch, yaw) at altitude z (huauv_allocation.c). */
void huauv_allocate(const huauv_controller* c, const double* wrench, double z,
                    const double* eff, double* out);

#endif

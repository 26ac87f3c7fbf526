/* huauv.fluid's actuator stage: rotor media and added mass.

   MuJoCo calls it in mj_fwdActuation, after actuator_force has been computed from ctrl (and
   so after mjcb_control) and before qfrc_actuator = moment' force; what it adds to
   qfrc_passive is summed in mj_fwdAcceleration. So a command written by a controller inside
   the step is delivered in that step, with no correction needed.

   * medium: each rotor delivers its effectiveness (hydro_rotor.c) times its actuator force;
   * gyroscopic: each rotor's spin momentum h_i = gyro_i sign(u_i) sqrt(|u_i|) along its
     site's z axis gives -omega x h on the rotor's body (u_i: its clamped command, or its
     activation where the rotor lags); it depends on the commands, so it is computed here,
     where MuJoCo's finite differences in the controls recompute it (hydro_gyroscopic);
   * added mass: hydro_added.c.
   What it adds to qfrc_passive is kept in contrib and taken back when the passive stage was
   skipped (mj_forwardSkip, mjd_transitionFD), so repeated passes do not pile up; so is the
   added mass a passive stage solved itself while actuation was disabled (dm_control's reset
   forwards so), when this stage then runs on it. In the
   paper's mode (hydro_paper.c) the gyroscopic torque stays in the passive stage, from the
   command seen there, as the Python fluid computes it. */

#include <math.h>
#include <string.h>

#include "hydro.h"

/* each rotor delivers its effectiveness (from the passive stage) times its force */
static void rotors(mjData* d, hydro_instance* h, mjtNum* state) {
  for (int r = 0; r < h->nrotor; r++) {
    mjtNum* row = state + h->nbody * OUT_BODY_WIDTH + r * OUT_ROTOR_WIDTH;
    double f = row[OUT_EFFECTIVENESS] * d->actuator_force[h->rotor[r].out];
    d->actuator_force[h->rotor[r].out] = f;
    row[OUT_THRUST] = f;
  }
}

void hydro_actuate(const mjModel* m, mjData* d, hydro_instance* h, mjtNum* state) {
  if (!hydro_fluid_on(m)) { /* MuJoCo zeroed qfrc_passive without a passive stage */
    h->contributed = h->passive_ran = h->early_applied = 0;
    return;
  }
  if (h->early_applied) { /* the passive stage solved the added mass itself: this stage does */
    const double* early = h->contrib + 2 * m->nv;
    for (int i = 0; i < m->nv; i++) d->qfrc_passive[i] -= early[i];
    h->early_applied = 0;
  }
  if (!h->passive_ran && h->contributed) { /* the passive stage was skipped: qfrc_passive */
    for (int i = 0; i < m->nv; i++) d->qfrc_passive[i] -= h->contrib[i]; /* still holds it */
  }
  h->passive_ran = 0;
  mju_zero(h->contrib, m->nv);
  if (h->paper) {
    hydro_paper_actuate(m, d, h, state, h->contrib);
    for (int i = 0; i < m->nv; i++) d->qfrc_passive[i] += h->contrib[i];
  } else {
    rotors(d, h, state);
    hydro_gyroscopic(m, d, h, h->contrib);
    for (int i = 0; i < m->nv; i++) d->qfrc_passive[i] += h->contrib[i]; /* the solve sees it */
    if (h->nadded) {
      double* added = h->contrib + m->nv;
      mju_zero(added, m->nv);
      hydro_added_mass(m, d, h, 0, added);
      for (int i = 0; i < m->nv; i++) {
        d->qfrc_passive[i] += added[i];
        h->contrib[i] += added[i];
      }
    }
  }
  h->contributed = 1;
}

void hydro_actuate_early(const mjModel* m, mjData* d, hydro_instance* h) {
  if (!h->nadded || h->paper) return;
  double* early = h->contrib + 2 * m->nv;
  mju_zero(early, m->nv);
  hydro_added_mass(m, d, h, 1, early);
  for (int i = 0; i < m->nv; i++) d->qfrc_passive[i] += early[i];
  h->early_applied = 1;
}

/* the rotors' gyroscopic torque on each body, -omega x sum_i h_i, from the rotors' inputs of
   this actuator stage (a command is the actuator stage's input, so finite differences in the
   controls see it) */
void hydro_gyroscopic(const mjModel* m, mjData* d, const hydro_instance* h, mjtNum* target) {
  if (!(h->terms & HYDRO_GYROSCOPIC)) return;
  for (int i = 0; i < h->nbody; i++) {
    const hydro_body* b = h->body + i;
    int id = b->id;
    double hv[3] = {0.0, 0.0, 0.0};
    int any = 0;
    for (int r = 0; r < h->nrotor; r++) {
      const hydro_rotor* ro = h->rotor + r;
      if (ro->row != i || ro->gyro == 0.0) continue;
      double u = hydro_rotor_input(d, ro);
      if (u == 0.0) continue;
      const mjtNum* sm = d->site_xmat + 9 * ro->site;
      double mag = ro->gyro * copysign(sqrt(fabs(u)), u);
      for (int j = 0; j < 3; j++) hv[j] += mag * sm[3 * j + 2];
      any = 1;
    }
    if (!any) continue;
    double vel[6], tq[3], zero[3] = {0.0, 0.0, 0.0};
    hydro_velocity(m, d, h, b, vel);
    hv_cross(tq, vel, hv);
    for (int j = 0; j < 3; j++) tq[j] = -tq[j];
    hydro_apply(m, d, b, zero, tq, hydro_com(d, h, b), target);
  }
}

/* huauv.fluid's actuator stage: rotor media and added mass.

   MuJoCo calls it in mj_fwdActuation, after actuator_force has been computed from ctrl (and
   so after mjcb_control) and before qfrc_actuator = moment' force; what it adds to
   qfrc_passive is summed in mj_fwdAcceleration. So a command written by a controller inside
   the step is delivered in that step, with no correction needed.

   * medium: each rotor delivers its effectiveness (hydro_forces.c) times its actuator force;
   * added mass: hydro_added.c. */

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
  if (h->paper) {
    hydro_paper_actuate(m, d, h, state);
    return;
  }
  rotors(d, h, state);
  if (h->nadded) hydro_added_mass(m, d, h, state, 0);
}

/* MuJoCo skips the actuator stage of a model without actuators, or with actuation disabled:
   then the added mass is solved at the end of the passive stage, which has every smooth
   force but the bias, computed here */
int hydro_actuator_stage_runs(const mjModel* m) {
  return m->nu > 0 && !(m->opt.disableflags & mjDSBL_ACTUATION);
}

void hydro_actuate_early(const mjModel* m, mjData* d, hydro_instance* h, mjtNum* state) {
  if (h->nadded && !h->paper) hydro_added_mass(m, d, h, state, 1);
}

/* huauv.fluid's leaf for a row's kinematics and the checks every stage shares: a row's
   inertial frame this step (hydro_frames), its velocity there and a force and torque applied
   there (hydro_velocity, hydro_apply: a free joint's dofs directly, any other body through
   mj_applyFT), whether a body has added mass, and whether MuJoCo runs the passive and the
   actuator stages. It calls no other stage (MuJoCo's plugin/elasticity keeps its shared
   geometry in such a leaf). */

#include <math.h>
#include <string.h>

#include "hydro.h"

/* whether body b has any added mass or inertia (its diagonal: amat is positive definite
   where any is non-zero); the term's flag is the caller's */
int hydro_body_added(const hydro_body* b) {
  int any = 0;
  for (int j = 0; j < 6; j++) any |= b->added[j] > 0.0;
  return any;
}

void hydro_frames(const mjData* d, hydro_instance* h) {
  for (int i = 0; i < h->nbody; i++) {
    const hydro_body* b = h->body + i;
    if (!b->composite) continue;
    double* f = h->frame + 12 * i, ri[9], p[3];
    mju_mulMatVec3(p, d->xmat + 9 * b->id, b->ipos);
    mju_add3(f, d->xpos + 3 * b->id, p);
    mju_quat2Mat(ri, b->iquat);
    mju_mulMatMat(f + 3, d->xmat + 9 * b->id, ri, 3, 3, 3);
  }
}

void hydro_velocity(const mjModel* m, const mjData* d, const hydro_instance* h,
                    const hydro_body* b, double vel[6]) {
  const mjtNum* com = hydro_com(d, h, b);
  if (b->dof < 0) {
    mj_objectVelocity(m, d, mjOBJ_BODY, b->id, vel, 0); /* at MuJoCo's CoM of the body */
    if (b->composite) { /* at the row's */
      const mjtNum* own = d->xipos + 3 * b->id;
      double r[3] = {com[0] - own[0], com[1] - own[1], com[2] - own[2]}, wr[3];
      hv_cross(wr, vel, r);
      for (int i = 0; i < 3; i++) vel[3 + i] += wr[i];
    }
    return;
  }
  /* free joint: linear velocity of the body origin (world), angular in the body frame */
  const mjtNum* q = d->qvel + b->dof;
  const mjtNum* org = d->xpos + 3 * b->id;
  double r[3] = {com[0] - org[0], com[1] - org[1], com[2] - org[2]}, wr[3];
  hv_mul(vel, d->xmat + 9 * b->id, q + 3);
  hv_cross(wr, vel, r);
  for (int i = 0; i < 3; i++) vel[3 + i] = q[i] + wr[i];
}

void hydro_apply(const mjModel* m, mjData* d, const hydro_body* b, const double f[3],
                 const double t[3], const double* point, mjtNum* qfrc) {
  if (b->dof < 0) {
    mj_applyFT(m, d, f, t, point, b->id, qfrc);
    return;
  }
  /* free joint: the force on the translational dofs, the torque about the body origin on
     the rotational ones, in the body frame */
  const mjtNum* org = d->xpos + 3 * b->id;
  double r[3] = {point[0] - org[0], point[1] - org[1], point[2] - org[2]}, rf[3], tw[3], tl[3];
  hv_cross(rf, r, f);
  for (int i = 0; i < 3; i++) tw[i] = t[i] + rf[i];
  hv_mult(tl, d->xmat + 9 * b->id, tw);
  mjtNum* q = qfrc + b->dof;
  for (int i = 0; i < 3; i++) {
    q[i] += f[i];
    q[3 + i] += tl[i];
  }
}

/* MuJoCo skips passive plugins when springs and dampers are both disabled: the fluid is off */
int hydro_fluid_on(const mjModel* m) {
  return !((m->opt.disableflags & mjDSBL_SPRING) && (m->opt.disableflags & mjDSBL_DAMPER));
}

/* MuJoCo skips the actuator stage of a model without actuators, or with actuation disabled:
   then the added mass is solved at the end of the passive stage, which has every smooth
   force but the bias, computed here */
int hydro_actuator_stage_runs(const mjModel* m) {
  return m->nactuator > 0 && !(m->opt.disableflags & mjDSBL_ACTUATION);
}

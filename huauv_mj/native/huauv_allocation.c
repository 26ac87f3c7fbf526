/* The compiled control allocation: controllers/allocation.py, term for term and in the same
   floating-point order (see huauv_controller.h). A wrench (T, roll, pitch, yaw) becomes the
   eight rotor thrusts: each layer takes its share, and saturates by the Python priority
   rules (roll and pitch first, then yaw by bisection, then the collective thrust). */

#include <string.h>

#include "huauv_controller.h"

static double spread4(const double* v) {
  double hi = v[0], lo = v[0];
  for (int i = 1; i < 4; i++) {
    if (v[i] > hi) hi = v[i];
    if (v[i] < lo) lo = v[i];
  }
  return hi - lo;
}

/* controllers/allocation.py: _unsaturated; returns 0 where a limit would act */
static int unsaturated(const double* req, const double (*inv)[4], const double* unit,
                       const double* lo, const double* hi, double room, double* out) {
  double p[4], q[4];
  for (int i = 0; i < 4; i++) p[i] = inv[i][1] * req[1] + inv[i][2] * req[2];
  if (spread4(p) > room) return 0;
  for (int i = 0; i < 4; i++) q[i] = p[i] + inv[i][3] * req[3];
  if (spread4(q) > room) return 0;
  for (int i = 0; i < 4; i++) {
    double f = q[i] + req[0] * unit[i];
    if (f < lo[i] || f > hi[i]) return 0;
    out[i] = f;
  }
  return 1;
}

/* controllers/allocation.py: Allocator._saturate (unit != NULL: full effectiveness) */
static void saturate(const double* req, const double (*inv)[4], const double* scale,
                     const double* lo, const double* hi, const double* unit, double room,
                     double* out) {
  double f_thrust[4], f_rp[4], f_yaw[4], f_att[4], tmp[4];
  if (unit && unsaturated(req, inv, unit, lo, hi, room, out)) return;
  for (int i = 0; i < 4; i++) {
    if (!unit) {
      f_thrust[i] = inv[i][0] * scale[i];
      f_rp[i] = (inv[i][1] * req[1] + inv[i][2] * req[2]) * scale[i];
      f_yaw[i] = inv[i][3] * req[3] * scale[i];
    } else {
      f_thrust[i] = unit[i];
      f_rp[i] = inv[i][1] * req[1] + inv[i][2] * req[2];
      f_yaw[i] = inv[i][3] * req[3];
    }
  }
  double spread = spread4(f_rp);
  if (spread > room) {
    for (int i = 0; i < 4; i++) f_rp[i] = room / spread * f_rp[i];
  }
  for (int i = 0; i < 4; i++) tmp[i] = f_rp[i] + f_yaw[i];
  if (spread4(tmp) > room) {
    double a = 0.0, b = 1.0; /* bisection on the yaw scale */
    for (int n = 0; n < 30; n++) {
      double mid = 0.5 * (a + b);
      for (int i = 0; i < 4; i++) tmp[i] = f_rp[i] + mid * f_yaw[i];
      if (spread4(tmp) <= room) {
        a = mid;
      } else {
        b = mid;
      }
    }
    for (int i = 0; i < 4; i++) f_att[i] = f_rp[i] + a * f_yaw[i];
  } else {
    memcpy(f_att, tmp, sizeof(tmp));
  }
  double t_lo = 0.0, t_hi = 0.0;
  for (int i = 0; i < 4; i++) {
    double l = (lo[i] - f_att[i]) / f_thrust[i], h = (hi[i] - f_att[i]) / f_thrust[i];
    if (i == 0 || l > t_lo) t_lo = l;
    if (i == 0 || h < t_hi) t_hi = h;
  }
  double thrust;
  if (t_lo <= t_hi) {
    thrust = t_lo > req[0] ? t_lo : req[0]; /* min(max(r0, t_lo), t_hi) */
    thrust = t_hi < thrust ? t_hi : thrust;
  } else {
    thrust = 0.5 * (t_lo + t_hi);
  }
  for (int i = 0; i < 4; i++) {
    double f = f_att[i] + thrust * f_thrust[i];
    f = lo[i] > f ? lo[i] : f;
    out[i] = hi[i] < f ? hi[i] : f;
  }
}

/* controllers/allocation.py: Allocator.allocate_list */
void huauv_allocate(const huauv_controller* c, const double* wrench, double z,
                     const double* eff, double* out) {
  double x = (z + c->handover) / (2.0 * c->handover);
  x = 0.0 > x ? 0.0 : x;
  x = 1.0 < x ? 1.0 : x;
  double w = x * x * (3.0 - 2.0 * x), floor = c->min_eff, scale[8];
  for (int i = 0; i < 8; i++) {
    scale[i] = 1.0 / (eff[i] > floor ? eff[i] : floor);
    out[i] = 0.0;
  }
  for (int layer = 0; layer < 2; layer++) {
    double share = layer == 0 ? w : 1.0 - w;
    if (share <= 0.0) continue;
    double req[4] = {share * wrench[0], share * wrench[1], share * wrench[2], share * wrench[3]};
    const double* k = scale + 4 * layer;
    int full = k[0] == 1.0 && k[1] == 1.0 && k[2] == 1.0 && k[3] == 1.0;
    saturate(req, (const double(*)[4])c->inv[layer], k, c->lo + 4 * layer, c->hi + 4 * layer,
             full ? c->unit[layer] : NULL, c->room[layer], out + 4 * layer);
  }
}

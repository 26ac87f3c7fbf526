/* What a body's geoms displace, present to the flow and add as mass (huauv.fluid defaults).

   Computed once, when an mjData is made, in the body's inertial frame (centred on its CoM,
   along its principal axes):

   * volume and its centroid: exact for every immersible type (hydro_clip_geom on the whole
     geom); overlapping geoms count twice;
   * linear drag area C_d A per axis: the exact projected area of each primitive along the axis
     (a mesh: of its bounding box), summed over the geoms;
   * angular drag coefficient per axis: a flat-plate strip estimate on the box, centred on the
     CoM, that encloses the geoms: D_x = C_d E_x (E_y^4 + E_z^4), and so on, with E the box's
     half extents (tau_x = -rho D_x |w| w_x / 2);
   * added mass and inertia: Lamb's coefficients for each geom's equivalent ellipsoid (the
     geom itself for spheres and ellipsoids; for other shapes the ellipsoid with the same
     half extents, scaled to the same volume), rotated into the inertial frame with the
     off-diagonal terms dropped, plus a parallel-axis term for geoms away from the CoM
     (the per-axis defaults of the explicit attributes). Sphere: m_a = rho V / 2, no added
     inertia. Lamb, Hydrodynamics (1932), sections 373-374.

   Per geom (geometric immersion's geom-by-geom forces, GEOM_* in hydro.h): its axes and
   centre in the inertial frame, C_d times its projected area along each of its axes, its
   own strip estimate of angular drag on its half extents, and its Lamb added mass moved to
   the CoM with its coupling terms (the body's added-mass matrix is their sum). */

#include <math.h>

#include "hydro.h"

int hydro_immersible(int type) {
  return type == mjGEOM_SPHERE || type == mjGEOM_CAPSULE || type == mjGEOM_ELLIPSOID ||
         type == mjGEOM_CYLINDER || type == mjGEOM_BOX || type == mjGEOM_MESH;
}

/* half extents of a mesh's vertices in its geom frame, and their centre */
static void mesh_box(const mjModel* m, int g, double half[3], double centre[3]) {
  int id = m->geom_dataid[g];
  const float* v = m->mesh_vert + 3 * m->mesh_vertadr[id];
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int i = 0; i < m->mesh_vertnum[id]; i++) {
    for (int j = 0; j < 3; j++) {
      lo[j] = hv_fmin(lo[j], v[3 * i + j]);
      hi[j] = hv_fmax(hi[j], v[3 * i + j]);
    }
  }
  for (int j = 0; j < 3; j++) {
    half[j] = (hi[j] - lo[j]) / 2.0;
    centre[j] = (hi[j] + lo[j]) / 2.0;
  }
}

/* the geom's half-width along unit direction n (geom frame): its support distance */
double hydro_geom_extent(const mjModel* m, int g, const double n[3]) {
  const mjtNum* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE:
      return s[0];
    case mjGEOM_ELLIPSOID:
      return sqrt(n[0] * n[0] * s[0] * s[0] + n[1] * n[1] * s[1] * s[1] + n[2] * n[2] * s[2] * s[2]);
    case mjGEOM_BOX:
      return fabs(n[0]) * s[0] + fabs(n[1]) * s[1] + fabs(n[2]) * s[2];
    case mjGEOM_CYLINDER:
      return fabs(n[2]) * s[1] + sqrt(hv_fmax(0.0, 1.0 - n[2] * n[2])) * s[0];
    case mjGEOM_CAPSULE:
      return fabs(n[2]) * s[1] + s[0];
    default:
      return m->geom_rbound[g];
  }
}

double hydro_geom_volume(const mjModel* m, const hydro_hull* hull, int g, double c[3]) {
  double up[3] = {0.0, 0.0, 1.0}, top = m->geom_rbound[g] + 1.0;
  if (m->geom_type[g] == mjGEOM_MESH) {
    double half[3], centre[3];
    mesh_box(m, g, half, centre);
    top = centre[2] + half[2] + 1.0;
  }
  return hydro_clip_geom(m, hull, g, up, top, c);
}

/* Carlson's symmetric elliptic integral R_D(x, y, z) (duplication; Numerical Recipes 6.11) */
static double carlson_rd(double x, double y, double z) {
  double sum = 0.0, fac = 1.0;
  for (int it = 0; it < 200; it++) {
    double sx = sqrt(x), sy = sqrt(y), sz = sqrt(z);
    double lam = sx * (sy + sz) + sy * sz;
    sum += fac / (sz * (z + lam));
    fac *= 0.25;
    x = 0.25 * (x + lam);
    y = 0.25 * (y + lam);
    z = 0.25 * (z + lam);
    double mu = (x + y + 3.0 * z) / 5.0;
    double dx = (mu - x) / mu, dy = (mu - y) / mu, dz = (mu - z) / mu;
    if (hv_fmax(fabs(dx), hv_fmax(fabs(dy), fabs(dz))) < 1e-4) {
      double ea = dx * dy, eb = dz * dz, ec = ea - eb, ed = ea - 6.0 * eb, ef = ed + ec + ec;
      double s = 1.0 + ed * (-3.0 / 14.0 + 9.0 / 88.0 * ed - 4.5 / 26.0 * dz * ef) +
                 dz * (ef / 6.0 + dz * (-9.0 / 22.0 * ec + 3.0 / 26.0 * dz * ea));
      return 3.0 * sum + fac * s / (mu * sqrt(mu));
    }
  }
  return NAN;
}

/* Lamb's added mass (3) and inertia (3) of an ellipsoid with semi-axes s, density rho */
static void lamb(const double s[3], double rho, double out[6]) {
  double a2 = s[0] * s[0], b2 = s[1] * s[1], c2 = s[2] * s[2], abc = s[0] * s[1] * s[2];
  double vol = 4.0 / 3.0 * M_PI * abc;
  double k[3] = {2.0 / 3.0 * abc * carlson_rd(b2, c2, a2), 2.0 / 3.0 * abc * carlson_rd(a2, c2, b2),
                 2.0 / 3.0 * abc * carlson_rd(a2, b2, c2)};
  double sq[3] = {a2, b2, c2};
  for (int i = 0; i < 3; i++) {
    out[i] = rho * vol * k[i] / (2.0 - k[i]);
    int j = (i + 1) % 3, l = (i + 2) % 3; /* rotation about i moves along j and l */
    double diff = sq[j] - sq[l];
    double den = 2.0 * diff + (sq[j] + sq[l]) * (k[j] - k[l]);
    out[3 + i] = fabs(diff) < 1e-12 * (sq[j] + sq[l]) || den == 0.0
                     ? 0.0
                     : rho * vol / 5.0 * diff * diff * (k[l] - k[j]) / den;
  }
}

/* the equivalent ellipsoid's semi-axes in the geom frame, and the geom's volume */
static double equivalent_ellipsoid(const mjModel* m, const hydro_hull* hull, int g,
                                   double s[3]) {
  const mjtNum* size = m->geom_size + 3 * g;
  double c[3], vol = hydro_geom_volume(m, hull, g, c), half[3] = {size[0], size[0], size[0]};
  switch (m->geom_type[g]) {
    case mjGEOM_ELLIPSOID:
    case mjGEOM_BOX:
      half[0] = size[0], half[1] = size[1], half[2] = size[2];
      break;
    case mjGEOM_CYLINDER:
      half[2] = size[1];
      break;
    case mjGEOM_CAPSULE:
      half[2] = size[1] + size[0];
      break;
    case mjGEOM_MESH: {
      double centre[3];
      mesh_box(m, g, half, centre);
      break;
    }
    default:
      break;
  }
  double scale = cbrt(vol / (4.0 / 3.0 * M_PI * half[0] * half[1] * half[2]));
  for (int i = 0; i < 3; i++) s[i] = half[i] * scale;
  return vol;
}

/* the geom's half extent along unit direction u (geom frame) and its projected area */
static void extent_and_area(const mjModel* m, int g, const double u[3], double* ext,
                            double* area) {
  const mjtNum* size = m->geom_size + 3 * g;
  double e[3] = {size[0], size[1], size[2]}, ax = fabs(u[2]), side = sqrt(hv_fmax(0.0, 1.0 - ax * ax));
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE:
      *ext = e[0];
      *area = M_PI * e[0] * e[0];
      return;
    case mjGEOM_ELLIPSOID: {
      double q = 0.0, r = 0.0;
      for (int i = 0; i < 3; i++) {
        q += u[i] * u[i] * e[i] * e[i];
        r += u[i] * u[i] / (e[i] * e[i]);
      }
      *ext = sqrt(q);
      *area = M_PI * e[0] * e[1] * e[2] * sqrt(r);
      return;
    }
    case mjGEOM_CYLINDER:
      *ext = ax * e[1] + side * e[0];
      *area = M_PI * e[0] * e[0] * ax + 4.0 * e[0] * e[1] * side;
      return;
    case mjGEOM_CAPSULE:
      *ext = ax * e[1] + e[0];
      *area = M_PI * e[0] * e[0] + 4.0 * e[0] * e[1] * side;
      return;
    default: /* a box, or a mesh's bounding box */
      if (m->geom_type[g] == mjGEOM_MESH) {
        double centre[3];
        mesh_box(m, g, e, centre);
      }
      *ext = fabs(u[0]) * e[0] + fabs(u[1]) * e[1] + fabs(u[2]) * e[2];
      *area = 4.0 * (e[1] * e[2] * fabs(u[0]) + e[0] * e[2] * fabs(u[1]) + e[0] * e[1] * fabs(u[2]));
  }
}

/* geom k's own numbers (GEOM_* in hydro.h): r its axes and off its centre in the inertial
   frame, lm its Lamb coefficients; its added mass moves to the CoM as J' diag(lm) J, with
   J = [r', -r' [off]x; 0, r'] the map from the body's twist [v, omega] at the CoM to the
   geom's own (so the coupling terms of a geom away from the CoM are kept) */
static void geom_shape(const mjModel* m, int g, double cd, const double r[9],
                       const double off[3], const double lm[6], double* out) {
  double jac[36] = {0.0}, ox[9] = {0.0, -off[2], off[1], off[2], 0.0, -off[0], -off[1], off[0], 0.0};
  for (int i = 0; i < 9; i++) out[GEOM_AXES + i] = r[i];
  for (int i = 0; i < 3; i++) out[GEOM_OFFSET + i] = off[i];
  double ext[3];
  for (int j = 0; j < 3; j++) {
    double u[3] = {j == 0, j == 1, j == 2}, a;
    extent_and_area(m, g, u, ext + j, &a);
    out[GEOM_DRAG + j] = cd * a;
  }
  for (int j = 0; j < 3; j++) {
    int p = (j + 1) % 3, q = (j + 2) % 3;
    out[GEOM_ADRAG + j] = cd * ext[j] * (pow(ext[p], 4) + pow(ext[q], 4));
  }
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      double rt = r[3 * j + i], rox = 0.0; /* (r')_ij and (-r' [off]x)_ij */
      for (int l = 0; l < 3; l++) rox -= r[3 * l + i] * ox[3 * l + j];
      jac[6 * i + j] = rt;
      jac[6 * i + 3 + j] = rox;
      jac[6 * (3 + i) + 3 + j] = rt;
    }
  }
  double* ma = out + GEOM_ADDED;
  for (int i = 0; i < 6; i++) {
    for (int j = 0; j < 6; j++) {
      double s = 0.0;
      for (int l = 0; l < 6; l++) s += jac[6 * l + i] * lm[l] * jac[6 * l + j];
      ma[6 * i + j] = s;
    }
  }
}

void hydro_body_shape(const mjModel* m, const hydro_hull* hull, hydro_body* b,
                      const int* geoms, double cd, double rho_water, double area[3],
                      double adrag[3], double added[6], double* gshape) {
  double ri[9], big[3] = {0.0, 0.0, 0.0}, mom[3] = {0.0, 0.0, 0.0};
  mju_quat2Mat(ri, b->iquat);
  const mjtNum* ipos = b->ipos;
  b->volume = 0.0;
  for (int i = 0; i < 3; i++) area[i] = adrag[i] = added[i] = added[3 + i] = 0.0;
  for (int k = 0; k < b->ngeom; k++) {
    int g = geoms[b->geomadr + k];
    double rg[9], r[9], rel[3], off[3], cl[3], cw[3], s[3], lm[6], gpos[3], gquat[4];
    hydro_geom_in(m, g, b->id, gpos, gquat); /* on the body or a welded descendant */
    mju_quat2Mat(rg, gquat);
    mju_mulMatTMat(r, ri, rg, 3, 3, 3); /* geom axes in the inertial frame */
    for (int i = 0; i < 3; i++) rel[i] = gpos[i] - ipos[i];
    hv_mult(off, ri, rel);
    double vol = equivalent_ellipsoid(m, hull, g, s);
    hydro_geom_volume(m, hull, g, cl);
    hv_mul(cw, r, cl);
    b->volume += vol;
    lamb(s, rho_water, lm);
    geom_shape(m, g, cd, r, off, lm, gshape + GEOM_WIDTH * (b->geomadr + k));
    double dm[3] = {0.0, 0.0, 0.0}, dj[3] = {0.0, 0.0, 0.0};
    for (int j = 0; j < 3; j++) {
      double u[3] = {r[3 * j], r[3 * j + 1], r[3 * j + 2]}, ext, a;
      extent_and_area(m, g, u, &ext, &a);
      area[j] += cd * a;
      mom[j] += vol * (off[j] + cw[j]);
      big[j] = hv_fmax(big[j], fabs(off[j]) + ext);
      for (int l = 0; l < 3; l++) {
        dm[j] += u[l] * u[l] * lm[l];
        dj[j] += u[l] * u[l] * lm[3 + l];
      }
    }
    for (int j = 0; j < 3; j++) {
      int p = (j + 1) % 3, q = (j + 2) % 3;
      added[j] += dm[j];
      added[3 + j] += dj[j] + dm[p] * off[q] * off[q] + dm[q] * off[p] * off[p];
    }
  }
  for (int j = 0; j < 3; j++) {
    int p = (j + 1) % 3, q = (j + 2) % 3;
    b->cvol[j] = b->volume > 0.0 ? mom[j] / b->volume : 0.0;
    adrag[j] = cd * big[j] * (pow(big[p], 4) + pow(big[q], 4));
  }
}

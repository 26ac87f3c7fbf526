/* Submerged volume and centre of buoyancy of one geom below a plane (huauv.fluid).

   Every function works in the geom's own frame: the water occupies {x : n.x < delta}, with n
   a unit vector. It returns the submerged volume and writes the centroid of that volume.

   * sphere, ellipsoid: the spherical cap, exactly (an ellipsoid is an affine image of the
     unit ball: volumes scale by abc, centroids map linearly);
   * box and mesh: each face is clipped against the plane and the divergence theorem is summed
     over the clipped faces, with the apex of every tetrahedron on the plane itself, so the
     cap the plane cuts contributes nothing and needs no construction. Exact for any closed,
     outward-oriented mesh;
   * cylinder and capsule: in hydro_round.c. */

#include <math.h>
#include <string.h>

#include "hydro.h"

static double clip(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

/* ---- sphere and ellipsoid --------------------------------------------------------------- */

double hydro_clip_sphere(double r, const double n[3], double delta, double c[3]) {
  double h = clip(r + delta, 0.0, 2.0 * r); /* height of the submerged cap */
  double v = M_PI * h * h * (3.0 * r - h) / 3.0;
  double zbar = v > 0.0 ? 3.0 * (2.0 * r - h) * (2.0 * r - h) / (4.0 * (3.0 * r - h)) : 0.0;
  for (int i = 0; i < 3; i++) c[i] = -zbar * n[i];
  return v;
}

double hydro_clip_ellipsoid(const double s[3], const double n[3], double delta, double c[3]) {
  double mvec[3] = {n[0] * s[0], n[1] * s[1], n[2] * s[2]};
  double mn = sqrt(mvec[0] * mvec[0] + mvec[1] * mvec[1] + mvec[2] * mvec[2]);
  double u[3] = {mvec[0] / mn, mvec[1] / mn, mvec[2] / mn}, cu[3];
  double v = hydro_clip_sphere(1.0, u, delta / mn, cu);
  for (int i = 0; i < 3; i++) c[i] = s[i] * cu[i];
  return v * s[0] * s[1] * s[2];
}

/* ---- polyhedra: clipped faces, tetrahedra with their apex on the plane ------------------ */

typedef struct {
  double n[3], delta, p0[3]; /* the plane and a point on it */
  double vol, mom[3];        /* accumulated volume and first moment */
} polyacc;

static void tetra(polyacc* a, const double* x, const double* y, const double* z) {
  double u[3], v[3], w[3];
  for (int i = 0; i < 3; i++) {
    u[i] = x[i] - a->p0[i];
    v[i] = y[i] - a->p0[i];
    w[i] = z[i] - a->p0[i];
  }
  double vol = (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                u[2] * (v[0] * w[1] - v[1] * w[0])) / 6.0;
  a->vol += vol;
  for (int i = 0; i < 3; i++) a->mom[i] += vol * (a->p0[i] + x[i] + y[i] + z[i]) / 4.0;
}

/* Clip a convex polygon (k vertices, at most 8) to n.x <= delta and add its fan. */
static void polygon(polyacc* a, const double (*p)[3], int k) {
  double out[16][3];
  int m = 0;
  for (int i = 0; i < k; i++) {
    const double* s = p[i];
    const double* e = p[(i + 1) % k];
    double ds = a->n[0] * s[0] + a->n[1] * s[1] + a->n[2] * s[2] - a->delta;
    double de = a->n[0] * e[0] + a->n[1] * e[1] + a->n[2] * e[2] - a->delta;
    if (ds <= 0.0) memcpy(out[m++], s, sizeof(out[0]));
    if ((ds < 0.0 && de > 0.0) || (ds > 0.0 && de < 0.0)) {
      double t = ds / (ds - de);
      for (int j = 0; j < 3; j++) out[m][j] = s[j] + t * (e[j] - s[j]);
      m++;
    }
  }
  for (int i = 1; i + 1 < m; i++) tetra(a, out[0], out[i], out[i + 1]);
}

static void polyacc_init(polyacc* a, const double n[3], double delta) {
  memset(a, 0, sizeof(*a));
  for (int i = 0; i < 3; i++) {
    a->n[i] = n[i];
    a->p0[i] = delta * n[i];
  }
  a->delta = delta;
}

static double polyacc_result(const polyacc* a, double c[3]) {
  for (int i = 0; i < 3; i++) c[i] = a->vol > 0.0 ? a->mom[i] / a->vol : 0.0;
  return a->vol > 0.0 ? a->vol : 0.0;
}

/* the pyramid from p0 over a whole, planar, outward face (k corners, area-weighted normal) */
static void pyramid(polyacc* a, const double (*p)[3], int k, const double area_normal[3]) {
  double centre[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i < k; i++) {
    for (int j = 0; j < 3; j++) centre[j] += p[i][j] / k;
  }
  double h = 0.0;
  for (int j = 0; j < 3; j++) h += area_normal[j] * (centre[j] - a->p0[j]);
  double vol = h / 3.0;
  a->vol += vol;
  for (int j = 0; j < 3; j++) a->mom[j] += vol * (a->p0[j] + 0.75 * (centre[j] - a->p0[j]));
}

double hydro_clip_box(const double e[3], const double n[3], double delta, double c[3]) {
  polyacc a;
  polyacc_init(&a, n, delta);
  static const double corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int ax = 0; ax < 3; ax++) {
    int b = (ax + 1) % 3, cc = (ax + 2) % 3;
    for (int sign = -1; sign <= 1; sign += 2) {
      double face[4][3];
      int below = 0;
      for (int i = 0; i < 4; i++) {
        int j = sign > 0 ? i : 3 - i; /* reversed on the negative face: outward normals */
        face[i][ax] = sign * e[ax];
        face[i][b] = corner[j][0] * e[b];
        face[i][cc] = corner[j][1] * e[cc];
        below += n[0] * face[i][0] + n[1] * face[i][1] + n[2] * face[i][2] <= delta;
      }
      if (below == 0) continue;
      if (below == 4) { /* a whole face: one pyramid, no clipping */
        double an[3] = {0.0, 0.0, 0.0};
        an[ax] = sign * 4.0 * e[b] * e[cc];
        pyramid(&a, (const double(*)[3])face, 4, an);
      } else {
        polygon(&a, (const double(*)[3])face, 4);
      }
    }
  }
  return polyacc_result(&a, c);
}

double hydro_clip_mesh(const float* vert, const int* face, int nface, const double n[3],
                       double delta, double c[3]) {
  polyacc a;
  polyacc_init(&a, n, delta);
  for (int f = 0; f < nface; f++) {
    double tri[3][3];
    for (int i = 0; i < 3; i++) {
      for (int j = 0; j < 3; j++) tri[i][j] = vert[3 * face[3 * f + i] + j];
    }
    polygon(&a, (const double(*)[3])tri, 3);
  }
  return polyacc_result(&a, c);
}

/* One geom of the model: its frame, its type and size (a mesh: its faces). */
double hydro_clip_geom(const mjModel* m, int g, const double n[3], double delta, double c[3]) {
  const mjtNum* size = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE:
      return hydro_clip_sphere(size[0], n, delta, c);
    case mjGEOM_ELLIPSOID:
      return hydro_clip_ellipsoid(size, n, delta, c);
    case mjGEOM_BOX:
      return hydro_clip_box(size, n, delta, c);
    case mjGEOM_CYLINDER:
      return hydro_clip_cylinder(size[0], size[1], n, delta, c);
    case mjGEOM_CAPSULE:
      return hydro_clip_capsule(size[0], size[1], n, delta, c);
    case mjGEOM_MESH: {
      int id = m->geom_dataid[g];
      return hydro_clip_mesh(m->mesh_vert + 3 * m->mesh_vertadr[id],
                             m->mesh_face + 3 * m->mesh_faceadr[id], m->mesh_facenum[id], n,
                             delta, c);
    }
    default:
      c[0] = c[1] = c[2] = 0.0;
      return 0.0;
  }
}

/* The exported entry for tests: one primitive (mjtGeom type) in its own frame. */
double huauv_hydro_clip(int type, const double size[3], const double n[3], double delta,
                        double c[3]) {
  switch (type) {
    case mjGEOM_SPHERE:
      return hydro_clip_sphere(size[0], n, delta, c);
    case mjGEOM_ELLIPSOID:
      return hydro_clip_ellipsoid(size, n, delta, c);
    case mjGEOM_BOX:
      return hydro_clip_box(size, n, delta, c);
    case mjGEOM_CYLINDER:
      return hydro_clip_cylinder(size[0], size[1], n, delta, c);
    case mjGEOM_CAPSULE:
      return hydro_clip_capsule(size[0], size[1], n, delta, c);
    default:
      c[0] = c[1] = c[2] = 0.0;
      return -1.0;
  }
}

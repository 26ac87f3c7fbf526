/* Submerged volume and centre of buoyancy of one geom below a plane (huauv.fluid).

   Every function works in the geom's own frame: the water occupies {x : n.x < delta}, with n
   a unit vector. It returns the submerged volume and writes the centroid of that volume.

   * sphere, ellipsoid: the spherical cap, exactly (an ellipsoid is an affine image of the
     unit ball: volumes scale by abc, centroids map linearly);
   * box and mesh: in hydro_polyhedron.c (a mesh of many faces through its tree of boxes,
     hydro_bvh.c);
   * cylinder and capsule: in hydro_round.c.
   and one geom of the model, in its own frame, through the right one of them. */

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

/* One primitive (mjtGeom type) in its own frame; -1 for a type that is not one. */
static double clip_primitive(int type, const double size[3], const double n[3], double delta,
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

/* One geom of the model: its frame, its type and size (a mesh: its faces, or its convex
   hull's where hull[g] has one); cap (or NULL) gets the area of the cut for a box or a mesh,
   0 for the others. */
double hydro_clip_geom_cap(const mjModel* m, const hydro_hull* hull, int g, const double n[3],
                           double delta, double c[3], double* cap) {
  if (m->geom_type[g] == mjGEOM_MESH) {
    int id = m->geom_dataid[g], nface = m->mesh_facenum[id];
    const int* face = m->mesh_face + 3 * m->mesh_faceadr[id];
    if (hull && hull[g].bvh) return hydro_bvh_clip(hull[g].bvh, n, delta, c, cap);
    if (hull && hull[g].face) face = hull[g].face, nface = hull[g].nface;
    const float* vert = m->mesh_vert + 3 * m->mesh_vertadr[id];
    return hydro_clip_mesh(vert, face, nface, n, delta, c, cap);
  }
  if (m->geom_type[g] == mjGEOM_BOX) {
    return hydro_clip_box_cap(m->geom_size + 3 * g, n, delta, c, cap);
  }
  if (cap) *cap = 0.0;
  double v = clip_primitive(m->geom_type[g], m->geom_size + 3 * g, n, delta, c);
  return v < 0.0 ? 0.0 : v;
}

double hydro_clip_geom(const mjModel* m, const hydro_hull* hull, int g, const double n[3],
                       double delta, double c[3]) {
  return hydro_clip_geom_cap(m, hull, g, n, delta, c, NULL);
}

/* The exported entry for tests: one primitive (mjtGeom type) in its own frame. */
double huauv_hydro_clip(int type, const double size[3], const double n[3], double delta,
                        double c[3]) {
  return clip_primitive(type, size, n, delta, c);
}

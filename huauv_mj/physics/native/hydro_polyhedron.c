/* Submerged volume and centroid of a polyhedron below a plane (huauv.fluid): a box, and a
   mesh's faces (summed into an accumulator that hydro_bvh.c also fills leaf by leaf).

   In the polyhedron's own frame, the water occupies {x : n.x < delta}, n a unit vector: each
   face is clipped against the plane and the divergence theorem is summed over the clipped
   faces, with the apex of every pyramid on the plane itself, so the cap the plane cuts
   contributes nothing and needs no construction. Exact for any closed, outward-oriented mesh
   (a box's faces are clipped in their own 2-D coordinates). The cut's area comes from the
   same sums (minus the kept faces' area vector along n). A leaf: it calls no other file. */

#include <math.h>
#include <string.h>

#include "hydro.h"

/* ---- polyhedra: clipped faces, tetrahedra with their apex on the plane ------------------ */

typedef hydro_polyacc polyacc; /* the plane, a point on it, the volume and moment so far */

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
  for (int i = 1; i + 1 < m; i++) {
    tetra(a, out[0], out[i], out[i + 1]);
    double u[3], v[3], w[3];
    mju_sub3(u, out[i], out[0]);
    mju_sub3(v, out[i + 1], out[0]);
    mju_cross(w, u, v);
    for (int j = 0; j < 3; j++) a->area[j] += 0.5 * w[j];
  }
}

void hydro_polyacc_init(polyacc* a, const double n[3], double delta) {
  memset(a, 0, sizeof(*a));
  for (int i = 0; i < 3; i++) {
    a->n[i] = n[i];
    a->p0[i] = delta * n[i];
  }
  a->delta = delta;
}

double hydro_polyacc_cap(const polyacc* a) { /* (>= 0: round-off where the plane grazes it) */
  return hv_fmax(0.0, -(a->n[0] * a->area[0] + a->n[1] * a->area[1] + a->n[2] * a->area[2]));
}

double hydro_polyacc_result(const polyacc* a, double c[3]) {
  for (int i = 0; i < 3; i++) c[i] = a->vol > 0.0 ? a->mom[i] / a->vol : 0.0;
  return a->vol > 0.0 ? a->vol : 0.0;
}

/* A box face by face, in each face's own 2-D coordinates: the face (a rectangle) is clipped
   by the water's line on it, its area A and centroid c come from the shoelace formula, and
   it adds the pyramid from p0 over it: volume A (c - p0).n_face / 3, centroid
   p0 + 3/4 (c - p0). Exact, as the 3-D clip, and a few times cheaper. */
/* the box's submerged volume and centroid, and (cap, or NULL) the area of its cut by the
   plane: by the divergence theorem the cut's area vector balances the clipped faces', so
   cap = -sum over them of area sign n_ax */
double hydro_clip_box_cap(const double e[3], const double n[3], double delta, double c[3],
                          double* cap) {
  double p0[3] = {delta * n[0], delta * n[1], delta * n[2]}, vol = 0.0, mom[3] = {0, 0, 0};
  double cut = 0.0, whole = 0.0;
  static const double corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int ax = 0; ax < 3; ax++) {
    int b = (ax + 1) % 3, cc = (ax + 2) % 3;
    for (int sign = -1; sign <= 1; sign += 2) {
      /* on this face x_ax = sign e_ax; water where n_b u + n_c w <= dl */
      double dl = delta - n[ax] * sign * e[ax], pu[4], pw[4], dist[4];
      int below = 0;
      for (int i = 0; i < 4; i++) {
        pu[i] = corner[i][0] * e[b];
        pw[i] = corner[i][1] * e[cc];
        dist[i] = n[b] * pu[i] + n[cc] * pw[i] - dl;
        below += dist[i] <= 0.0;
      }
      if (below == 0) continue;
      double qu[8], qw[8];
      int k = 0;
      for (int i = 0; i < 4; i++) {
        int j = (i + 1) % 4;
        if (dist[i] <= 0.0) qu[k] = pu[i], qw[k++] = pw[i];
        if ((dist[i] < 0.0 && dist[j] > 0.0) || (dist[i] > 0.0 && dist[j] < 0.0)) {
          double t = dist[i] / (dist[i] - dist[j]);
          qu[k] = pu[i] + t * (pu[j] - pu[i]);
          qw[k++] = pw[i] + t * (pw[j] - pw[i]);
        }
      }
      double area = 0.0, cu = 0.0, cw = 0.0; /* shoelace, counter-clockwise in (u, w) */
      for (int i = 0; i < k; i++) {
        int j = (i + 1) % k;
        double cross = qu[i] * qw[j] - qu[j] * qw[i];
        area += cross;
        cu += (qu[i] + qu[j]) * cross;
        cw += (qw[i] + qw[j]) * cross;
      }
      area *= 0.5;
      if (area <= 0.0) continue;
      cut -= area * sign * n[ax];
      whole += area;
      double cf[3];
      cf[ax] = sign * e[ax];
      cf[b] = cu / (6.0 * area);
      cf[cc] = cw / (6.0 * area);
      double pyramid = area * sign * (cf[ax] - p0[ax]) / 3.0;
      vol += pyramid;
      for (int i = 0; i < 3; i++) mom[i] += pyramid * (p0[i] + 0.75 * (cf[i] - p0[i]));
    }
  }
  for (int i = 0; i < 3; i++) c[i] = vol > 0.0 ? mom[i] / vol : 0.0;
  if (cap) *cap = whole > 0.0 && cut > 0.0 ? cut : 0.0;
  return vol > 0.0 ? vol : 0.0;
}

double hydro_clip_box(const double e[3], const double n[3], double delta, double c[3]) {
  return hydro_clip_box_cap(e, n, delta, c, NULL);
}

void hydro_polyacc_faces(polyacc* a, const float* vert, const int* face, int nface) {
  for (int f = 0; f < nface; f++) {
    double tri[3][3];
    for (int i = 0; i < 3; i++) {
      for (int j = 0; j < 3; j++) tri[i][j] = vert[3 * face[3 * f + i] + j];
    }
    polygon(a, (const double(*)[3])tri, 3);
  }
}

double hydro_clip_mesh(const float* vert, const int* face, int nface, const double n[3],
                       double delta, double c[3], double* cap) {
  polyacc a;
  hydro_polyacc_init(&a, n, delta);
  hydro_polyacc_faces(&a, vert, face, nface);
  if (cap) *cap = hydro_polyacc_cap(&a);
  return hydro_polyacc_result(&a, c);
}

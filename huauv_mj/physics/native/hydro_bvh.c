/* A mesh's faces in a tree of axis-aligned boxes, for clipping it against the water plane
   (huauv.fluid): what a step at the surface costs grows with the faces the plane cuts, not
   with all of them.

   The clip (hydro_polyhedron.c) sums, over the faces below the plane, the tetrahedra from a
   point p on the plane: volume (D - p.N) / 6 and first moment (D - p.N)(p + s) / 24, with
   D = a.(b x c), N = a x b + b x c + c x a and s = a + b + c for the face (a, b, c). For the
   faces of a box that lies wholly below the plane these sum in closed form,
     V = (sum D - p.sum N) / 6,
     M = (p (sum D - p.sum N) + sum D s - (sum s N') p) / 24,
   from sixteen numbers kept per box; a box wholly above adds nothing; only the leaves the
   plane cuts are clipped face by face. Exact: the same sums, in another order (round-off).
   The cut's area comes with it: the kept faces' area vectors sum to minus the cut's (half
   sum N for a box below). */

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hydro.h"

enum { LEAF = 4 }; /* faces per leaf: 4 was fastest of 4, 8 and 16 on 120 to 99 224 faces */

typedef struct {
  double lo[3], hi[3];
  double d, nsum[3], ds[3], sn[9]; /* sum D, sum N, sum D s, sum s N' */
  int left, right, start, count;   /* children (-1: a leaf), its faces */
} node;

struct hydro_bvh {
  const float* vert;
  int* face; /* the faces, reordered so that each node's are contiguous */
  node* nodes;
  int nnode;
};

typedef struct {
  double key;
  int f;
} keyed;

static int by_key(const void* pa, const void* pb) {
  double a = ((const keyed*)pa)->key, b = ((const keyed*)pb)->key;
  return a < b ? -1 : (a > b ? 1 : 0);
}

static void corner(const float* vert, const int* f, int i, double x[3]) {
  for (int j = 0; j < 3; j++) x[j] = vert[3 * f[i] + j];
}

/* the node over faces [start, start + count) of t->face (sorted in place), and below it */
static int build(hydro_bvh* t, keyed* keys, int* scratch, int start, int count) {
  int id = t->nnode++;
  node* nd = t->nodes + id;
  memset(nd, 0, sizeof(*nd));
  nd->start = start, nd->count = count, nd->left = nd->right = -1;
  double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int j = 0; j < 3; j++) nd->lo[j] = INFINITY, nd->hi[j] = -INFINITY;
  for (int k = start; k < start + count; k++) {
    const int* f = t->face + 3 * k;
    double a[3], b[3], c[3], n[3], u[3], s[3];
    corner(t->vert, f, 0, a), corner(t->vert, f, 1, b), corner(t->vert, f, 2, c);
    mju_cross(u, b, c);
    double dd = mju_dot3(a, u);
    double ab[3], ca[3];
    mju_cross(ab, a, b), mju_cross(ca, c, a);
    for (int j = 0; j < 3; j++) {
      n[j] = ab[j] + u[j] + ca[j];
      s[j] = a[j] + b[j] + c[j];
      double lo = hv_fmin(a[j], hv_fmin(b[j], c[j])), hi = hv_fmax(a[j], hv_fmax(b[j], c[j]));
      nd->lo[j] = hv_fmin(nd->lo[j], lo), nd->hi[j] = hv_fmax(nd->hi[j], hi);
      clo[j] = hv_fmin(clo[j], s[j] / 3), chi[j] = hv_fmax(chi[j], s[j] / 3);
    }
    nd->d += dd;
    for (int j = 0; j < 3; j++) {
      nd->nsum[j] += n[j];
      nd->ds[j] += dd * s[j];
      for (int l = 0; l < 3; l++) nd->sn[3 * j + l] += s[j] * n[l];
    }
  }
  if (count <= LEAF) return id;
  int ax = 0; /* split at the median of the centroids along their longest extent */
  for (int j = 1; j < 3; j++) ax = chi[j] - clo[j] > chi[ax] - clo[ax] ? j : ax;
  for (int k = 0; k < count; k++) {
    const int* f = t->face + 3 * (start + k);
    double x = 0.0;
    for (int i = 0; i < 3; i++) x += t->vert[3 * f[i] + ax];
    keys[k] = (keyed){x, start + k};
  }
  qsort(keys, count, sizeof(keyed), by_key);
  for (int k = 0; k < count; k++) {
    memcpy(scratch + 3 * k, t->face + 3 * keys[k].f, 3 * sizeof(int));
  }
  memcpy(t->face + 3 * start, scratch, 3 * sizeof(int) * count);
  int half = count / 2;
  int left = build(t, keys, scratch, start, half);
  int right = build(t, keys, scratch, start + half, count - half);
  t->nodes[id].left = left, t->nodes[id].right = right;
  return id;
}

hydro_bvh* hydro_bvh_build(const float* vert, const int* face, int nface) {
  hydro_bvh* t = calloc(1, sizeof(hydro_bvh));
  keyed* keys = malloc(sizeof(keyed) * (nface ? nface : 1));
  int* scratch = malloc(3 * sizeof(int) * (nface ? nface : 1));
  if (t) t->face = malloc(3 * sizeof(int) * (nface ? nface : 1));
  if (t) t->nodes = malloc(sizeof(node) * (2 * (nface / LEAF + 1) + 1) * 2);
  if (!t || !keys || !scratch || !t->face || !t->nodes) {
    free(keys), free(scratch);
    hydro_bvh_free(t);
    return NULL;
  }
  t->vert = vert;
  memcpy(t->face, face, 3 * sizeof(int) * nface);
  build(t, keys, scratch, 0, nface);
  free(keys), free(scratch);
  return t;
}

void hydro_bvh_free(hydro_bvh* t) {
  if (!t) return;
  free(t->face), free(t->nodes), free(t);
}

double hydro_bvh_clip(const hydro_bvh* t, const double n[3], double delta, double c[3],
                      double* cap) {
  hydro_polyacc a;
  hydro_polyacc_init(&a, n, delta);
  const double* p = a.p0;
  int stack[128], top = 0;
  stack[top++] = 0;
  while (top) {
    const node* nd = t->nodes + stack[--top];
    double mid = 0.0, rad = 0.0;
    for (int j = 0; j < 3; j++) {
      mid += n[j] * 0.5 * (nd->lo[j] + nd->hi[j]);
      rad += fabs(n[j]) * 0.5 * (nd->hi[j] - nd->lo[j]);
    }
    if (mid - rad > delta) continue; /* wholly above the water */
    if (mid + rad <= delta) {        /* wholly below: its faces' sums */
      double w = nd->d - mju_dot3(p, nd->nsum), sp[3];
      mju_mulMatVec3(sp, nd->sn, p);
      a.vol += w / 6.0;
      for (int j = 0; j < 3; j++) {
        a.mom[j] += (p[j] * w + nd->ds[j] - sp[j]) / 24.0;
        a.area[j] += 0.5 * nd->nsum[j]; /* N is twice a face's area vector */
      }
    } else if (nd->left < 0 || top + 2 > 128) {
      hydro_polyacc_faces(&a, t->vert, t->face + 3 * nd->start, nd->count);
    } else {
      stack[top++] = nd->left;
      stack[top++] = nd->right;
    }
  }
  if (cap) *cap = hydro_polyacc_cap(&a);
  return hydro_polyacc_result(&a, c);
}

/* The exported entry for tests: faces over vert clipped at (n, delta), through a tree
   (tree = 1) or face by face (0); writes the centroid and the cut's area. */
double huauv_hydro_clip_faces(const float* vert, const int* face, int nface, const double n[3],
                              double delta, int tree, double c[3], double* cap) {
  if (!tree) return hydro_clip_mesh(vert, face, nface, n, delta, c, cap);
  hydro_bvh* t = hydro_bvh_build(vert, face, nface);
  if (!t) return -1.0;
  double v = hydro_bvh_clip(t, n, delta, c, cap);
  hydro_bvh_free(t);
  return v;
}

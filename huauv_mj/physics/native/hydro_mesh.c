/* Whether a mesh encloses a volume (huauv.fluid), and its convex hull's faces.

   Buoyancy of a mesh is the divergence theorem over its faces (hydro_polyhedron.c): exact for a
   closed, consistently oriented surface, silently wrong for any other. A mesh is closed here
   when, after welding vertices at the same position, every directed edge a->b of a face has
   exactly one opposite edge b->a in another face, and none is repeated: each edge is shared by
   two faces that traverse it in opposite directions. Faces that welding turns into a line or a
   point (no area, no volume) are left out, as MuJoCo's own orientation check leaves them. MuJoCo keeps its convex hull in
   mesh_graph (for a mesh that collides, or whose inertia is "convex"), outward oriented. */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hydro.h"

typedef struct {
  float x, y, z;
  int index;
} welded;

static int by_position(const void* pa, const void* pb) {
  const welded *a = pa, *b = pb;
  if (a->x != b->x) return a->x < b->x ? -1 : 1;
  if (a->y != b->y) return a->y < b->y ? -1 : 1;
  if (a->z != b->z) return a->z < b->z ? -1 : 1;
  return a->index - b->index;
}

static int by_key(const void* pa, const void* pb) {
  long long a = *(const long long*)pa, b = *(const long long*)pb;
  return a < b ? -1 : (a > b ? 1 : 0);
}

/* how many of each key there are in the sorted keys[0..n) */
static int count_of(const long long* keys, int n, long long key) {
  const long long* hit = bsearch(&key, keys, n, sizeof(long long), by_key);
  if (!hit) return 0;
  const long long *lo = hit, *hi = hit;
  while (lo > keys && lo[-1] == key) lo--;
  while (hi + 1 < keys + n && hi[1] == key) hi++;
  return (int)(hi - lo) + 1;
}

int hydro_mesh_open_edges(const mjModel* m, int mesh) {
  int nv = m->mesh_vertnum[mesh], nf = m->mesh_facenum[mesh];
  const float* vert = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
  const int* face = m->mesh_face + 3 * m->mesh_faceadr[mesh];
  welded* w = malloc(sizeof(welded) * (nv ? nv : 1));
  int* root = malloc(sizeof(int) * (nv ? nv : 1));
  long long* keys = malloc(sizeof(long long) * (3 * (size_t)nf + 1));
  if (!w || !root || !keys) {
    free(w), free(root), free(keys);
    return -1;
  }
  for (int i = 0; i < nv; i++) {
    w[i] = (welded){vert[3 * i], vert[3 * i + 1], vert[3 * i + 2], i};
  }
  qsort(w, nv, sizeof(welded), by_position);
  for (int i = 0; i < nv; i++) { /* each vertex to the first one at its position */
    int same = i > 0 && w[i].x == w[i - 1].x && w[i].y == w[i - 1].y && w[i].z == w[i - 1].z;
    root[w[i].index] = same ? root[w[i - 1].index] : w[i].index;
  }
  int n = 0;
  for (int f = 0; f < nf; f++) {
    long long v0 = root[face[3 * f]], v1 = root[face[3 * f + 1]], v2 = root[face[3 * f + 2]];
    if (v0 == v1 || v1 == v2 || v2 == v0) continue; /* welded to a line or a point: no area */
    long long v[3] = {v0, v1, v2};
    for (int e = 0; e < 3; e++) keys[n++] = v[e] * nv + v[(e + 1) % 3];
  }
  qsort(keys, n, sizeof(long long), by_key);
  int open = 0;
  for (int i = 0; i < n; i++) {
    long long a = keys[i] / nv, b = keys[i] % nv;
    int repeated = (i > 0 && keys[i - 1] == keys[i]) || (i + 1 < n && keys[i + 1] == keys[i]);
    open += repeated || count_of(keys, n, b * nv + a) != 1;
  }
  free(w), free(root), free(keys);
  return open;
}

const int* hydro_mesh_hull(const mjModel* m, int mesh, int* nface) {
  int adr = m->mesh_graphadr[mesh];
  if (adr < 0) {
    *nface = 0;
    return NULL;
  }
  const int* graph = m->mesh_graph + adr;
  int numvert = graph[0], numface = graph[1];
  *nface = numface;
  /* numvert, numface, vert_edgeadr, vert_globalid, edge_localid (numvert + 3 numface),
     face_globalid: each hull face's three vertices, as indices into the mesh's vertices */
  return graph + 2 + 3 * numvert + 3 * numface;
}

int hydro_mesh_find_hull(const mjModel* m, int mesh, hydro_hull* hull) {
  const char* name = mj_id2name(m, mjOBJ_MESH, mesh);
  char key[256];
  int id = -1;
  if (name && snprintf(key, sizeof(key), "huauv_hull:%s", name) < (int)sizeof(key)) {
    id = mj_name2id(m, mjOBJ_NUMERIC, key);
  }
  if (id < 0) {
    hull->face = hydro_mesh_hull(m, mesh, &hull->nface);
    return hull->face && hull->nface >= 4 ? 0 : -1;
  }
  int n = m->numeric_size[id], nv = m->mesh_vertnum[mesh];
  const mjtNum* data = m->numeric_data + m->numeric_adr[id];
  if (n < 12 || n % 3) return -2;
  hull->own = malloc(sizeof(int) * n);
  if (!hull->own) return -1;
  for (int i = 0; i < n; i++) {
    if (!(data[i] >= 0 && data[i] < nv) || data[i] != floor(data[i])) { /* (NaN fails too) */
      free(hull->own);
      hull->own = NULL;
      return -2;
    }
    hull->own[i] = (int)data[i];
  }
  hull->face = hull->own;
  hull->nface = n / 3;
  return 0;
}

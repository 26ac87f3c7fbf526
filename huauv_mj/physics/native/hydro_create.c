/* Making a huauv.fluid instance: its bodies (geoms, defaults from the geometry, explicit
   coefficients), its rotors and its scratch memory. Any error returns through hydro_fail's
   longjmp to hydro_create, which frees what was taken and returns NULL: init then fails, and
   MuJoCo frees the mjData it was making and raises, the warning in its message. (An
   mju_error from inside init would leave that mjData unfreed.) */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hydro_config.h"

/* the geoms attribute: "collision" (contype or conaffinity set; the default), "all",
   "group:N[,M...]" (the geoms of those MuJoCo groups, as authors put visual or fluid shapes
   in a group of their own) or geom names */
typedef struct {
  int all;
  unsigned groups;   /* a bit per geom group 0-31 (0: not a group selection) */
  const char* names; /* NULL unless the selection is names */
} hydro_selection;

static hydro_selection parse_selection(hydro_ctx* c) {
  hydro_selection sel = {0, 0, NULL};
  const char* s = hydro_raw(c, "geoms");
  if (!s || !strcmp(s, "collision")) return sel;
  if (!strcmp(s, "all")) {
    sel.all = 1;
    return sel;
  }
  if (!strncmp(s, "class:", 6)) {
    hydro_fail(c, "geoms", "'%s': the compiled model keeps no default classes, so a class is "
                           "chosen on the spec: huauv_mj.physics.hydro.prepare(spec) (or "
                           "hydro.attach, huauv fluid-check) turns it into the geoms' names", s);
  }
  if (strncmp(s, "group:", 6)) {
    sel.names = s;
    return sel;
  }
  char tok[64];
  for (const char* p = hydro_token(c, "geoms", s + 6, tok, sizeof(tok)); p;
       p = hydro_token(c, "geoms", p, tok, sizeof(tok))) {
    long g = 0;
    int digits = 1;
    for (const char* q = tok; *q; q++) digits &= *q >= '0' && *q <= '9';
    if (digits && strlen(tok) <= 2) g = strtol(tok, NULL, 10);
    if (!digits || strlen(tok) > 2 || g > 31) {
      hydro_fail(c, "geoms", "'%s': a geom group is a whole number from 0 to 31, got '%s'", s, tok);
    }
    sel.groups |= 1u << g;
  }
  if (!sel.groups) hydro_fail(c, "geoms", "'%s' names no group", s);
  return sel;
}

static int selected(const mjModel* m, int g, const hydro_selection* sel) {
  if (!hydro_immersible(m->geom_type[g])) return 0;
  if (sel->all) return 1;
  if (sel->groups) {
    int group = m->geom_group[g];
    return group >= 0 && group < 32 && (sel->groups >> group & 1u);
  }
  if (!sel->names) return m->geom_contype[g] || m->geom_conaffinity[g];
  const char* name = mj_id2name(m, mjOBJ_GEOM, g);
  if (!name) return 0;
  const char* names = sel->names;
  size_t len = strlen(name);
  for (const char* p = strstr(names, name); p; p = strstr(p + 1, name)) {
    int start = p == names || strchr(" \t,\n", p[-1]);
    if (start && (p[len] == 0 || strchr(" \t,\n", p[len]))) return 1;
  }
  return 0;
}

/* A mesh must be closed to displace water by its faces; open_meshes="hull" floats an open
   one by its convex hull instead (MuJoCo's, in mesh_graph). */
static void check_mesh(hydro_ctx* c, hydro_instance* h, int g, int use_hull) {
  const mjModel* m = c->m;
  if (m->geom_type[g] != mjGEOM_MESH) return;
  int mesh = m->geom_dataid[g], open = hydro_mesh_open_edges(m, mesh);
  if (open < 0) hydro_fail(c, "geoms", "out of memory");
  if (!open) return;
  const char* gname = mj_id2name(m, mjOBJ_GEOM, g);
  const char* mname = mj_id2name(m, mjOBJ_MESH, mesh);
  gname = gname ? gname : "(unnamed)";
  mname = mname ? mname : "(unnamed)";
  if (!use_hull) {
    hydro_fail(c, "geoms", "geom '%s': mesh '%s' is not closed (%d open or non-manifold edges "
                           "after welding), so its buoyancy would be wrong: close it, leave the "
                           "geom out (geoms=...), or set open_meshes=\"hull\" to float it by "
                           "its convex hull", gname, mname, open);
  }
  int found = hydro_mesh_find_hull(m, mesh, h->hull + g);
  if (found == -2) {
    hydro_fail(c, "open_meshes", "geom '%s': numeric 'huauv_hull:%s' is not a convex hull of "
                                 "the mesh (triangles as indices into its %d vertices)",
               gname, mname, m->mesh_vertnum[mesh]);
  }
  if (found < 0) {
    hydro_fail(c, "open_meshes", "geom '%s': mesh '%s' has no convex hull in the model (add "
                                 "one: huauv_mj.physics.hydro.attach or hydro.add_hulls "
                                 "computes it; MuJoCo makes one for a mesh that collides or "
                                 "has inertia=\"convex\")", gname, mname);
  }
}

/* moving body w with its welded descendants as one rigid body: their mass, CoM and principal
   inertia and axes in w's frame, as MuJoCo's fusestatic would merge them (w alone, or with
   massless descendants: its own numbers, exactly) */
static void welded_frame(const mjModel* m, int w, hydro_body* body) {
  body->mass = m->body_mass[w];
  body->composite = 0;
  mju_copy3(body->inertia, m->body_inertia + 3 * w);
  mju_copy3(body->ipos, m->body_ipos + 3 * w);
  mju_copy4(body->iquat, m->body_iquat + 4 * w);
  for (int c = w + 1; c < m->nbody; c++) {
    body->composite |= m->body_weldid[c] == w && m->body_mass[c] > 0.0;
  }
  if (!body->composite) return;
  double com[3] = {0.0, 0.0, 0.0}, big[9] = {0}, mass = 0.0, at[3], ax[9];
  for (int pass = 0; pass < 2; pass++) { /* the CoM, then the inertia about it */
    for (int c = w; c < m->nbody; c++) {
      if ((c != w && m->body_weldid[c] != w) || m->body_mass[c] <= 0.0) continue;
      double pos[3], quat[4], q[4], r[3], mc = m->body_mass[c];
      hydro_body_in(m, c, w, pos, quat);
      mju_rotVecQuat(r, m->body_ipos + 3 * c, quat);
      mju_add3(at, pos, r);
      if (!pass) {
        mass += mc;
        for (int i = 0; i < 3; i++) com[i] += mc * at[i];
        continue;
      }
      mju_mulQuat(q, quat, m->body_iquat + 4 * c);
      mju_quat2Mat(ax, q); /* c's principal axes in w's frame */
      double dv[3];
      mju_sub3(dv, at, com);
      double d2 = mju_dot3(dv, dv);
      for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
          double rot = 0.0;
          for (int l = 0; l < 3; l++) {
            rot += ax[3 * i + l] * m->body_inertia[3 * c + l] * ax[3 * j + l];
          }
          big[3 * i + j] += rot + mc * ((i == j ? d2 : 0.0) - dv[i] * dv[j]);
        }
      }
    }
    if (!pass) {
      for (int i = 0; i < 3; i++) com[i] /= mass;
    }
  }
  double vec[9];
  body->mass = mass;
  mju_copy3(body->ipos, com);
  mju_eig3(body->inertia, vec, body->iquat, big);
}

/* a mesh of many faces gets its tree of boxes (hydro_bvh.c): at the surface a step clips
   only the faces near the water */
static void index_mesh(hydro_ctx* c, hydro_instance* h, int g) {
  const mjModel* m = c->m;
  if (m->geom_type[g] != mjGEOM_MESH) return;
  int id = m->geom_dataid[g], nface = m->mesh_facenum[id];
  const int* face = m->mesh_face + 3 * m->mesh_faceadr[id];
  hydro_hull* hull = h->hull + g;
  if (hull->face) face = hull->face, nface = hull->nface;
  if (nface <= HYDRO_BVH_FACES || hull->bvh) return;
  hull->bvh = hydro_bvh_build(m->mesh_vert + 3 * m->mesh_vertadr[id], face, nface);
  if (!hull->bvh) hydro_fail(c, "geoms", "out of memory");
}

static void parse_bodies(hydro_ctx* c, hydro_instance* h) {
  const mjModel* m = c->m;
  hydro_selection sel = parse_selection(c);
  double cd = hydro_scalar(c, "drag_coefficient", 1.0, 0.0, 0), given[3];
  const char* open = hydro_raw(c, "open_meshes");
  if (open && strcmp(open, "refuse") && strcmp(open, "hull")) {
    hydro_fail(c, "open_meshes", "unknown value '%s' (known: refuse, hull)", open);
  }
  int use_hull = open && !strcmp(open, "hull"), ng = 0, k = 0;
  for (int b = 0; b < m->nbody && k < h->nbody; b++) {
    if (!hydro_row_uses(m, b, h->instance)) continue; /* a row per moving body (README) */
    for (int c2 = b; c2 < m->nbody; c2++) { /* one rigid body, one instance */
      int other = m->body_plugin[c2];
      if (m->body_weldid[c2] != b || other < 0 || other == h->instance) continue;
      int slot = -1;
      if (mjp_getPlugin(HYDRO_NAME, &slot) && m->plugin[other] == slot) {
        char n1[32], n2[32];
        hydro_fail(c, "instance", "bodies '%s' and '%s' are welded into one rigid body but use "
                                  "two huauv.fluid instances: give them one",
                   hydro_body_name(m, b, n1, sizeof(n1)), hydro_body_name(m, c2, n2, sizeof(n2)));
      }
    }
    hydro_body* body = h->body + k++;
    body->id = b;
    body->geomadr = ng;
    int j = m->body_jntadr[b];
    int free = m->body_jntnum[b] == 1 && m->jnt_type[j] == mjJNT_FREE;
    body->dof = free ? m->jnt_dofadr[j] : -1;
    int children = 0, armature = 0;
    for (int c2 = b + 1; c2 < m->nbody; c2++) children += m->body_parentid[c2] == b;
    for (int v = 0; free && v < 6; v++) armature |= m->dof_armature[body->dof + v] != 0.0;
    body->lone = free && !children && !armature;
    /* its own geoms, then its welded descendants' (those in no other instance) */
    for (int c2 = b; c2 < m->nbody; c2++) {
      if (m->body_weldid[c2] != b || !hydro_member(m, c2, h->instance)) continue;
      for (int g = m->body_geomadr[c2]; g < m->body_geomadr[c2] + m->body_geomnum[c2]; g++) {
        if (selected(m, g, &sel)) h->geoms[ng++] = g;
      }
    }
    body->ngeom = ng - body->geomadr;
    welded_frame(m, b, body);
    char nb[32];
    snprintf(c->who, sizeof(c->who), "body '%s'", hydro_body_name(m, b, nb, sizeof(nb)));
    for (int k2 = body->geomadr; k2 < ng; k2++) {
      check_mesh(c, h, h->geoms[k2], use_hull);
      index_mesh(c, h, h->geoms[k2]);
    }
    for (int k2 = body->geomadr; k2 < ng; k2++) {
      h->full[4 * k2] = hydro_geom_volume(m, h->hull, h->geoms[k2], h->full + 4 * k2 + 1);
    }
    if (body->mass <= 0.0) {
      hydro_fail(c, "instance", "a body in the fluid needs a mass (its inertial, its geoms' "
                                "or its welded descendants')");
    }
    for (int k2 = body->geomadr; k2 < ng; k2++) {
      if (h->full[4 * k2] <= 0.0) {
        const char* gname = mj_id2name(m, mjOBJ_GEOM, h->geoms[k2]);
        hydro_fail(c, "geoms", "geom '%s' encloses no volume (a mesh turned inside out, or "
                               "not closed?)", gname ? gname : "(unnamed)");
      }
    }
    double area[3], adrag[3], added[6];
    hydro_body_shape(m, h->hull, body, h->geoms, cd, h->env.rho_water, area, adrag, added,
                     h->gshape);
    int blend = h->mode == HYDRO_BLEND, has_volume = hydro_raw(c, "volume") != NULL;
    if (!body->ngeom && (!blend || !has_volume)) {
      hydro_fail(c, "geoms", "no geoms to immerse (%s; immersible: sphere capsule ellipsoid "
                       "cylinder box mesh)", sel.names ? "none of the named geoms is on it" :
                       sel.all ? "it has no immersible geom" :
                       sel.groups ? "none of its immersible geoms is in the groups named" :
                       "none has contype or conaffinity set");
    }
    if (!blend && (has_volume || hydro_raw(c, "cob"))) {
      hydro_fail(c, has_volume ? "volume" : "cob", "applies to immersion=\"blend\" only (geometric "
                                             "immersion takes both from the geoms)");
    }
    if (blend && hydro_vec(c, "volume", given, 1, NULL, 0.0, 1)) body->volume = given[0];
    hydro_vec(c, "cob", body->cob, 3, body->cvol, -INFINITY, 0);
    hydro_vec(c, "drag_water", body->drag[0], 3, area, 0.0, 0);
    hydro_vec(c, "drag_air", body->drag[1], 3, body->drag[0], 0.0, 0);
    hydro_vec(c, "angular_drag_water", body->adrag[0], 3, adrag, 0.0, 0);
    hydro_vec(c, "angular_drag_air", body->adrag[1], 3, body->adrag[0], 0.0, 0);
    if (blend) memset(added, 0, sizeof(added));
    hydro_vec(c, "added_mass", body->added, 3, added, 0.0, 0);
    hydro_vec(c, "added_inertia", body->added + 3, 3, added + 3, 0.0, 0);
    /* geometric immersion works geom by geom unless the body's coefficients are given: any
       drag attribute makes the whole drag the body's per-axis one, any added-mass attribute
       the added mass (README: "Per geom, or per body") */
    body->geomdrag = !blend && !hydro_raw(c, "drag_water") && !hydro_raw(c, "drag_air") &&
                     !hydro_raw(c, "angular_drag_water") && !hydro_raw(c, "angular_drag_air");
    body->geomadded = !blend && !hydro_raw(c, "added_mass") && !hydro_raw(c, "added_inertia");
    memset(body->amat, 0, sizeof(body->amat));
    if (body->geomadded) {
      for (int k2 = body->geomadr; k2 < ng; k2++) {
        const double* ma = h->gshape + GEOM_WIDTH * k2 + GEOM_ADDED;
        for (int j = 0; j < 36; j++) body->amat[j] += ma[j];
      }
      for (int j = 0; j < 6; j++) body->added[j] = body->amat[7 * j];
    } else {
      for (int j = 0; j < 6; j++) body->amat[7 * j] = body->added[j];
    }
    int any = hydro_body_added(body);
    h->nadded += any && (h->terms & HYDRO_ADDED_MASS);
    if (any && !body->lone) h->all_lone = 0;
  }
}

static void check_geom_names(hydro_ctx* c, const hydro_instance* h, const char* names) {
  char tok[256];
  for (const char* p = hydro_token(c, "geoms", names, tok, sizeof(tok)); p;
       p = hydro_token(c, "geoms", p, tok, sizeof(tok))) {
    int g = mj_name2id(c->m, mjOBJ_GEOM, tok), found = 0;
    found = g >= 0 && hydro_member(c->m, c->m->geom_bodyid[g], h->instance);
    if (g < 0 || !found) hydro_fail(c, "geoms", "no geom '%s' on the bodies of this instance", tok);
    if (!hydro_immersible(c->m->geom_type[g])) {
      hydro_fail(c, "geoms", "geom '%s' cannot be immersed (immersible: sphere capsule "
                             "ellipsoid cylinder box mesh)", tok);
    }
  }
}

hydro_instance* hydro_create(const mjModel* m, int instance) {
  hydro_ctx c;
  memset(&c, 0, sizeof(c));
  c.m = m;
  c.instance = instance;
  if (setjmp(c.fail)) { /* hydro_fail has issued the warning */
    hydro_free(c.h);
    return NULL; /* init fails: MuJoCo frees the mjData it was making, then raises */
  }
  int nbody = hydro_count_bodies(m, instance);
  const char* iname = m->names + m->name_pluginadr[instance];
  snprintf(c.who, sizeof(c.who), "instance '%s'", iname);
  for (int b = 0; b < m->nbody; b++) {
    if (m->body_plugin[b] == instance) {
      char nb[32];
      snprintf(c.who, sizeof(c.who), "body '%s'", hydro_body_name(m, b, nb, sizeof(nb)));
      break;
    }
  }
  if (!nbody) {
    for (int b = 1; b < m->nbody; b++) {
      if (m->body_plugin[b] == instance) {
        hydro_fail(&c, "instance", "its bodies are welded to the world (no joint on them or "
                                   "above them), so they cannot move: give one a joint");
      }
    }
    hydro_fail(&c, "instance", "no body uses it (add <plugin instance=\"%s\"/>)", iname);
  }
  if (m->opt.enableflags & mjENBL_SLEEP) {
    hydro_fail(&c, "instance", "sleeping bodies are not supported: turn the sleep flag off");
  }
  hydro_instance* h = c.h = calloc(1, sizeof(hydro_instance));
  if (!h) hydro_fail(&c, "instance", "out of memory");
  h->model = m;
  h->instance = instance;
  h->nbody = nbody;
  h->all_lone = 1;
  h->nrotor = hydro_count_rotors(m, instance);
  h->body = calloc(nbody, sizeof(hydro_body));
  h->rotor = calloc(h->nrotor ? h->nrotor : 1, sizeof(hydro_rotor));
  h->geoms = calloc(m->ngeom ? m->ngeom : 1, sizeof(int));
  h->hull = calloc(m->ngeom ? m->ngeom : 1, sizeof(hydro_hull));
  h->nhull = h->hull ? m->ngeom : 0;
  h->full = calloc(4 * (m->ngeom ? m->ngeom : 1), sizeof(double));
  h->gshape = calloc(GEOM_WIDTH * (size_t)(m->ngeom ? m->ngeom : 1), sizeof(double));
  h->gnow = calloc(GNOW_WIDTH * (size_t)(m->ngeom ? m->ngeom : 1), sizeof(double));
  h->flow = calloc(6 * (size_t)nbody, sizeof(double));
  h->amix = calloc(AMIX_WIDTH * (size_t)nbody, sizeof(double));
  h->frame = calloc(12 * (size_t)nbody, sizeof(double));
  h->memo = calloc(1, sizeof(hydro_memo));
  if (!h->body || !h->rotor || !h->geoms || !h->hull || !h->full || !h->flow || !h->gshape ||
      !h->gnow || !h->amix || !h->frame || !h->memo) {
    hydro_fail(&c, "instance", "out of memory");
  }
  for (int g = 0; g < m->ngeom; g++) { /* no added-mass row blended yet */
    h->gnow[GNOW_WIDTH * g + GNOW_MIXED] = h->gnow[GNOW_WIDTH * g + GNOW_MIXED + 1] = NAN;
  }
  const char* mode = hydro_raw(&c, "immersion");
  if (!mode || !strcmp(mode, "geometric")) h->mode = HYDRO_GEOMETRIC;
  else if (!strcmp(mode, "blend")) h->mode = HYDRO_BLEND;
  else hydro_fail(&c, "immersion", "unknown immersion mode '%s' (known: geometric, blend)", mode);
  h->terms = hydro_parse_terms(&c);
  h->wave_inertia = hydro_scalar(&c, "wave_inertia", 1.0, 0.0, 0);
  if (h->mode == HYDRO_BLEND) {
    if (hydro_raw(&c, "wave_inertia")) {
      hydro_fail(&c, "wave_inertia", "applies to immersion=\"geometric\" only (blend immersion "
                                     "is the paper's model, which has no wave inertia)");
    }
    h->wave_inertia = 0.0;
  }
  hydro_parse_env(&c, &h->env);
  h->blend_width = hydro_scalar(&c, "blend_width", 0.1, 0.0, 1);
  h->rotor_blend = hydro_scalar(&c, "rotor_blend", 0.05, 0.0, 1);
  int nd;
  h->dist[3] = 1.0;
  h->dist[4] = 0.0;
  if (hydro_numbers(&c, "disturbance", h->dist, 5, &nd) && (nd < 3 || nd > 5)) {
    hydro_fail(&c, "disturbance",
               "expected 3 to 5 numbers (bias amplitude frequency [scale [phase]]), got %d", nd);
  }
  hydro_parse_rotors(&c, h);
  hydro_parse_rotor_effects(&c, h);
  parse_bodies(&c, h);
  const char* sel = hydro_raw(&c, "geoms");
  if (sel && strcmp(sel, "collision") && strcmp(sel, "all") && strncmp(sel, "group:", 6)) {
    check_geom_names(&c, h, sel);
  }
  for (int r = 0; r < h->nrotor; r++) {
    h->rotor[r].row = -1;
    for (int i = 0; i < h->nbody; i++) {
      if (h->body[i].id == hydro_row_body(m, m->site_bodyid[h->rotor[r].site])) h->rotor[r].row = i;
    }
  }
  h->paper_u = calloc(h->nrotor ? h->nrotor : 1, sizeof(double));
  h->contrib = calloc(m->nv ? 3 * (size_t)m->nv : 1, sizeof(double)); /* + scratch, early */
  if (!h->paper_u || !h->contrib) hydro_fail(&c, "instance", "out of memory");
  h->paper = hydro_paper_eligible(m, h);
  h->passive = h->paper ? hydro_paper_passive : hydro_passive; /* the mode, once */
  if (h->nadded) {
    h->work = calloc(hydro_added_work(m, h->nadded), sizeof(double));
    h->lone = calloc(LONE_WIDTH * (size_t)nbody, sizeof(double));
    if (!h->work || !h->lone) {
      hydro_fail(&c, "added_mass", "out of memory");
    }
    for (int i = 0; i < nbody; i++) h->lone[LONE_WIDTH * i + LONE_SYSTEM] = NAN; /* none yet */
  }
  return h;
}

/* huauv.fluid, a MuJoCo engine plugin: water with a free surface for any body.

   One plugin instance holds one configuration (its MJCF <config> attributes, parsed and
   checked in hydro_config.c when an mjData is made, so a bad value fails the model's
   compile). Every body that names the instance (<body><plugin instance="..."/>) gets:

   * passive stage (hydro_forces.c): buoyancy, drag by medium, the matched disturbance and
     the rotors' gyroscopic torque, added to qfrc_passive;
   * actuator stage (hydro_actuate.c), after MuJoCo has computed actuator_force from ctrl:
     each configured rotor's force is scaled by its medium effectiveness, and the added-mass
     forces are solved for together with the rest of the smooth dynamics.

   The outputs of the last evaluation live in plugin_state (layout below); hydro_plugin.c
   exports the layout so that Python reads them without a copy of these numbers. */

#ifndef HUAUV_HYDRO_H
#define HUAUV_HYDRO_H

#include <math.h>

#include <mujoco/mujoco.h>

#define HYDRO_NAME "huauv.fluid"
#define HYDRO_MAX_WAVES 512

enum { HYDRO_BLEND = 0, HYDRO_GEOMETRIC = 1 };

/* force terms, each switched by the "terms" attribute */
enum {
  HYDRO_BUOYANCY = 1 << 0,
  HYDRO_LINEAR_DRAG = 1 << 1,
  HYDRO_ANGULAR_DRAG = 1 << 2,
  HYDRO_ADDED_MASS = 1 << 3,
  HYDRO_GYROSCOPIC = 1 << 4,
  HYDRO_MEDIUM = 1 << 5,
  HYDRO_DISTURBANCE = 1 << 6,
  HYDRO_RADIATION = 1 << 7,
  HYDRO_ALL_TERMS = (1 << 8) - 1
};

/* plugin_state: one row per body, then one row per rotor */
enum {
  OUT_BODY = 0,     /* body id */
  OUT_DENSITY,      /* mean density around the body [kg/m^3] */
  OUT_FRACTION,     /* submerged fraction in [0, 1] */
  OUT_VOLUME,       /* submerged volume [m^3] */
  OUT_CB,           /* centre of buoyancy, world [m] (3 values) */
  OUT_DISTURBANCE = OUT_CB + 3, /* the matched disturbance Lambda(t) [m/s^2, rad/s^2] */
  OUT_SURFACE,      /* water height above the body's CoM [m] */
  OUT_FRACTION_RATE, /* its rate of change along the body's motion [1/s] */
  OUT_BODY_WIDTH
};
enum {
  OUT_ACTUATOR = 0, /* actuator id */
  OUT_EFFECTIVENESS, /* thrust delivered per unit of actuator force */
  OUT_THRUST,       /* the delivered force [N] */
  OUT_HEIGHT,       /* its disc's centre above the local surface [m]; in waves beyond the
                       effects' or the blend's reach, above the surface at the CoM
                       (hydro_rotor.c) */
  OUT_AIR,          /* the part of its disc in air, in [0, 1] */
  OUT_VENTILATED,   /* 1 while it ventilates (the ventilation effect's state), else 0 */
  OUT_ROTOR_WIDTH
};

/* rotor surface effects, each switched by the "rotor_effects" attribute (hydro_rotor.c) */
enum { ROTOR_NEAR_WATER = 1 << 0, ROTOR_LOST_AREA = 1 << 1, ROTOR_VENTILATION = 1 << 2 };
#define ROTOR_ALL_EFFECTS ((1 << 3) - 1)

/* the waves' components, one array per quantity (so that the sea's loops run several
   components at once): amplitude, wavenumber, angular frequency, heading cos and sin, phase */
typedef struct {
  double amp[HYDRO_MAX_WAVES], k[HYDRO_MAX_WAVES], omega[HYDRO_MAX_WAVES];
  double dx[HYDRO_MAX_WAVES], dy[HYDRO_MAX_WAVES], phase[HYDRO_MAX_WAVES];
} hydro_waves;

/* the surface at the points asked for lately: a state evaluated again (mj_forward, then
   mj_step from that state) asks for the same points, some dozens of them in a sea at the
   surface, and each answer is a sine and a cosine per wave component. An answer is kept by
   its exact (x, y, t), so a repeat is the same bits: in a set picked by a hash of the three,
   HYDRO_MEMO_WAYS answers a set, the one used longest ago replaced (a state's points miss
   on a repeat only where more than HYDRO_MEMO_WAYS of them share a set). */
enum { HYDRO_MEMO_SETS = 64, HYDRO_MEMO_WAYS = 4 };
typedef struct {
  double x, y, t, eta, grad[2];
  long used; /* the memo's clock when last used; 0: empty */
} hydro_answer;
typedef struct {
  hydro_answer way[HYDRO_MEMO_SETS][HYDRO_MEMO_WAYS];
  long clock;       /* counts the lookups */
  long evaluations; /* the sea evaluated afresh (huauv_hydro_afresh) */
} hydro_memo;

/* a mesh's convex hull: outward triangles as indices into its vertices, the project's
   (custom numeric huauv_hull:MESH, owned) or MuJoCo's (mesh_graph) */
typedef struct hydro_bvh hydro_bvh;
typedef struct {
  const int* face;
  int nface;
  int* own;
  hydro_bvh* bvh;          /* the faces' bounding-volume tree (hydro_bvh.c), or NULL */
} hydro_hull;

/* a polyhedron's part below a plane, accumulated face by face (hydro_polyhedron.c) */
typedef struct {
  double n[3], delta, p0[3]; /* the plane and a point on it */
  double vol, mom[3];        /* accumulated volume and first moment */
  double area[3];            /* the kept faces' area vector */
} hydro_polyacc;

typedef struct {
  double rho_water, rho_air, surface, gravity[3];
  double current[3], shear[3], wind[3];
  int nwave;
  double reach;            /* sum of the wave amplitudes: the surface stays within it */
  double slope;            /* sum of a_i k_i: no part of the surface is steeper */
  hydro_waves wave;
} hydro_env;

typedef struct {
  int id, geomadr, ngeom;  /* id: a moving body; its welded descendants' geoms count for it */
  double mass;             /* of the body and its welded descendants [kg] */
  double inertia[3];       /* their principal inertia about their CoM [kg m^2] */
  int composite;           /* 1: welded descendants with mass; the row's inertial frame (CoM,
                              principal axes: ipos, iquat in the body frame) is theirs, in
                              h->frame each step; 0: MuJoCo's xipos and ximat */
  double ipos[3], iquat[4];
  int dof;                 /* >= 0: the body's only joint is free, at this dof (fast paths) */
  int lone;                /* free, no child bodies, no armature: M is diagonal in CoM axes */
  double volume;           /* displaced volume when submerged [m^3] */
  double cvol[3];          /* centroid of that volume, inertial frame, from the CoM [m] */
  double cob[3];           /* blend mode: the centre of buoyancy, inertial frame [m] */
  double drag[2][3];       /* linear drag area C_d A per inertial axis [water, air] [m^2] */
  double adrag[2][3];      /* angular drag coefficient per inertial axis [m^5] */
  double added[6];         /* added mass and inertia in water, inertial frame [kg, kg m^2]:
                              the diagonal of amat */
  double amat[36];         /* the added-mass matrix in water, inertial frame, twist [v, omega]
                              at the CoM: the sum of the geoms' (geomadded) or diag(added) */
  int geomdrag;            /* 1: drag geom by geom (geometric, no explicit drag attribute) */
  int geomadded;           /* 1: added mass geom by geom, each blended by its own immersion */
} hydro_body;

/* per selected geom, fixed when the mjData is made (hydro_shape.c) */
enum {
  GEOM_AXES = 0,           /* its axes in the body's inertial frame (9, columns) */
  GEOM_OFFSET = 9,         /* its centre from the CoM, inertial frame [m] (3) */
  GEOM_DRAG = 12,          /* C_d times its projected area along each of its axes [m^2] (3) */
  GEOM_ADRAG = 15,         /* its own angular drag about each of its axes [m^5] (3) */
  GEOM_ADDED = 18,         /* its added mass in water moved to the CoM, inertial frame (36) */
  GEOM_WIDTH = 54
};
/* a body's row of amix: its blended 6 x 6 added-mass matrix, the parts of 1/2 dM_A/dt from
   geoms entering (K+) and leaving (K-), and whether any rate is not zero */
enum { AMIX_MATRIX = 0, AMIX_KPOS = 36, AMIX_KNEG = 72, AMIX_RATES = 108 };
#define AMIX_WIDTH 109

/* a lone body's row of lone (hydro_added.c): the last 6 x 6 system of its added-mass solve,
   its Cholesky factor, and 1 where that factor is whole (rank 6) */
enum { LONE_SYSTEM = 0, LONE_FACTOR = 36, LONE_FULL = 72, LONE_WIDTH = 73 };

/* per selected geom, this step (hydro_forces.c): what the passive stage found */
enum {
  GNOW_FRACTION = 0,       /* its submerged fraction */
  GNOW_RATE = 1,           /* that fraction's rate along the body's motion [1/s] */
  GNOW_CENTROID,           /* its submerged part's centroid, world [m] (3) */
  GNOW_FLOW = 5,           /* the water's velocity at that centroid [m/s] (3), of a wet geom
                              whose inertia force or drag asks (hydro_forces.c, flows) */
  GNOW_FLOW_ACC = 8,       /* and its acceleration Du/Dt, for the waves' inertia [m/s^2] (3) */
  GNOW_MIXED = 11,         /* the fraction and rate (2) its body's amix row was blended from
                              (hydro_added_matrix; NaN: none yet) */
  GNOW_WIDTH = 13
};

typedef struct {
  int actuator, site, out;  /* out: index in actuator_force */
  int row;                  /* the instance's body row of the site's body, or -1 */
  int ctrl, act;            /* its control, and its activation (-1: none) */
  double lo, hi;            /* the range its control is clamped to (+-inf: unlimited) */
  double gain[2];           /* force delivered per unit, in [water, air] */
  double gyro;              /* signed I_r / sqrt(b): spin momentum per sqrt(N) */
  double radius;            /* its disc's radius R [m] (the surface effects) */
} hydro_rotor;

typedef struct hydro_instance_ {
  const mjModel* model;    /* the model it was parsed from (mujoco.batch may switch it) */
  int instance, mode, terms;
  hydro_env env;
  double blend_width, rotor_blend, dist[5]; /* dist: bias, amplitude, frequency, scale, phase */
  double wave_inertia;     /* geometric: the waves' inertia force's coefficient (0: off) */
  int rotor_effects;       /* ROTOR_* bits */
  double near_water[4];    /* gain, splash and penetration heights over R, loss */
  double ventilation[3];   /* start and stop depths over R, loss */
  int paper;               /* the paper's kind of body: hydro_paper.c, the Python fluid's bits */
  /* the passive stage, chosen at create time: hydro_passive, or hydro_paper_passive */
  void (*passive)(const mjModel* m, mjData* d, struct hydro_instance_* h, mjtNum* state);
  double paper_rot[9];     /* hydro_paper.c: this step's rotation, from qpos */
  double* paper_u;         /* hydro_paper.c: each rotor's thrust command at the passive stage */
  int nbody, nrotor;
  hydro_body* body;
  hydro_rotor* rotor;
  int* geoms;
  hydro_hull* hull;        /* per model geom: an open mesh's convex hull (face NULL: none) */
  int nhull;               /* its length (the model's ngeom: the model may be freed first) */
  double* full;            /* per selected geom: its whole volume and local centroid (4) */
  double* gshape;          /* per selected geom: GEOM_WIDTH numbers */
  double* gnow;            /* per selected geom: GNOW_WIDTH numbers */
  double* frame;           /* per body, this step: a composite row's CoM [3] and axes [9] */
  hydro_memo* memo;        /* the surface's last answers (hydro_surface_at) */
  double* amix;            /* per body, this step (AMIX_WIDTH): its blended added-mass matrix,
                              the parts of half its rate from geoms entering and leaving (3 x 36,
                              inertial frame; hydro_added_matrix), and 1 where that rate is not
                              zero, for both stages */
  double* flow;            /* per body, this step: the water's velocity and acceleration (6) */
  int nadded;              /* bodies with added mass */
  int passive_ran;         /* the passive stage ran since the last actuator stage */
  int contributed;         /* contrib holds what the last actuator stage added */
  double* contrib;         /* nv, then nv of scratch: that addition to qfrc_passive, to take
                              back if the passive stage is skipped (mj_forwardSkip, finite
                              differences); then nv: the added mass the passive stage solved
                              itself (actuation disabled), to take back if an actuator stage
                              then runs on it (dm_control's reset forwards without actuation) */
  int early_applied;       /* that last part is in qfrc_passive */
  int all_lone;            /* every one of them a lone free body: the closed-form solve */
  double* work;            /* scratch for the added-mass solve */
  double* lone;            /* per body, LONE_WIDTH: its lone solve's last factor */
  long blends, factors;    /* amix rows blended, lone systems factored (huauv_hydro_afresh) */
} hydro_instance;

/* small 3-vector helpers, inlined (MuJoCo's mju_* are calls across the library boundary) */
static inline void hv_cross(double r[3], const double a[3], const double b[3]) {
  double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
  r[0] = x, r[1] = y, r[2] = z;
}
static inline void hv_mul(double r[3], const double* mat, const double v[3]) { /* mat v */
  double x = mat[0] * v[0] + mat[1] * v[1] + mat[2] * v[2];
  double y = mat[3] * v[0] + mat[4] * v[1] + mat[5] * v[2];
  double z = mat[6] * v[0] + mat[7] * v[1] + mat[8] * v[2];
  r[0] = x, r[1] = y, r[2] = z;
}
static inline void hv_mult(double r[3], const double* mat, const double v[3]) { /* mat' v */
  double x = mat[0] * v[0] + mat[3] * v[1] + mat[6] * v[2];
  double y = mat[1] * v[0] + mat[4] * v[1] + mat[7] * v[2];
  double z = mat[2] * v[0] + mat[5] * v[1] + mat[8] * v[2];
  r[0] = x, r[1] = y, r[2] = z;
}
/* fmax and fmin as x86-64's libm takes them (maxsd, minsd: the second where the two are
   equal, the other where one is NaN), inlined, where the compiler would call libm's */
static inline double hv_fmax(double x, double y) { return x > y ? x : (y == y ? y : x); }
static inline double hv_fmin(double x, double y) { return x < y ? x : (y == y ? y : x); }
static inline double hv_norm(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* what drives a rotor: its activation where it lags, else its command clamped to ctrlrange */
static inline double hydro_rotor_input(const mjData* d, const hydro_rotor* r) {
  if (r->act >= 0) return d->act[r->act];
  double u = d->ctrl[r->ctrl];
  return u < r->lo ? r->lo : (u > r->hi ? r->hi : u);
}

/* hydro_create.c: make an instance from the model's attributes (NULL, with a warning naming
   the body and the key, on a bad one); hydro_config.c: free it, and the counts and frames */
hydro_instance* hydro_create(const mjModel* m, int instance);
void hydro_free(hydro_instance* h);
int hydro_count_bodies(const mjModel* m, int instance);
/* the row of a body in the fluid: the nearest moving body (itself, or the ancestor its
   weld ends at; 0 for one welded to the world, which cannot move and is left out) */
int hydro_row_body(const mjModel* m, int b);
/* whether moving body w (its own weld) has a body in its weld that uses the instance: its row */
int hydro_row_uses(const mjModel* m, int w, int instance);
/* whether body b's geoms are the instance's: it uses the instance, or uses none and is
   welded to a body of the instance's row (a propeller welded to an airframe in the water) */
int hydro_member(const mjModel* m, int b, int instance);
/* a row's inertial frame this step: its CoM (world) and its axes (world, rows as ximat) */
static inline const mjtNum* hydro_com(const mjData* d, const hydro_instance* h,
                                      const hydro_body* b) {
  return b->composite ? h->frame + 12 * (b - h->body) : d->xipos + 3 * b->id;
}
static inline const mjtNum* hydro_imat(const mjData* d, const hydro_instance* h,
                                       const hydro_body* b) {
  return b->composite ? h->frame + 12 * (b - h->body) + 3 : d->ximat + 9 * b->id;
}
/* the pose of body c, or of geom g, in the frame of body w (c or g's body is w or a welded
   descendant of it) */
void hydro_body_in(const mjModel* m, int c, int w, double pos[3], double quat[4]);
void hydro_geom_in(const mjModel* m, int g, int w, double pos[3], double quat[4]);
int hydro_count_rotors(const mjModel* m, int instance);
extern const char* const hydro_attributes[];
extern const int hydro_nattribute;

/* hydro_shape.c: what a geom displaces, projects and adds as mass */
int hydro_immersible(int type);
double hydro_geom_volume(const mjModel* m, const hydro_hull* hull, int g, double c[3]);
double hydro_geom_extent(const mjModel* m, int g, const double n[3]);
void hydro_body_shape(const mjModel* m, const hydro_hull* hull, hydro_body* b,
                      const int* geoms, double cd, double rho_water, double area[3],
                      double adrag[3], double added[6], double* gshape);

/* hydro_mesh.c: a mesh's open or non-manifold edges after welding (0: closed; -1: out of
   memory), and its convex hull's faces in mesh_graph (NULL where MuJoCo made none) */
int hydro_mesh_open_edges(const mjModel* m, int mesh);
const int* hydro_mesh_hull(const mjModel* m, int mesh, int* nface);
/* the hull of mesh: the model's numeric huauv_hull:NAME (faces copied to hull->own), else
   MuJoCo's; 0, or -1 for none, -2 for a numeric that is not faces of this mesh */
int hydro_mesh_find_hull(const mjModel* m, int mesh, hydro_hull* hull);

/* hydro_env.c: the water surface and the fluid's velocity */
double hydro_surface(const hydro_env* e, double x, double y, double t, double grad[2]);
/* hydro_surface through the instance's memo: the same bits, a repeat without its cost */
double hydro_surface_at(const hydro_instance* h, double x, double y, double t, double grad[2]);
void hydro_water_motion(const hydro_env* e, const double p[3], double t, double v[3],
                        double* a);
/* hydro_water_motion at n points, several at once where the sea has few components (a:
   NULL, or n accelerations), HYDRO_POINTS a pass; each point the same bits as alone */
enum { HYDRO_POINTS = 16 };
void hydro_water_motions(const hydro_env* e, int n, const double (*p)[3], double t,
                         double (*v)[3], double (*a)[3]);
double hydro_smoothstep(double x);

/* hydro_body.c, the stages' leaf: a row's inertial frame this step (every stage, before
   the forces), its velocity [omega, v] at its CoM (world) and a wrench on it there; whether
   a body has added mass; whether MuJoCo runs the actuator stage, and the fluid at all */
void hydro_frames(const mjData* d, hydro_instance* h);
void hydro_velocity(const mjModel* m, const mjData* d, const hydro_instance* h,
                    const hydro_body* b, double vel[6]);
void hydro_apply(const mjModel* m, mjData* d, const hydro_body* b, const double f[3],
                 const double t[3], const double* point, mjtNum* qfrc);
int hydro_body_added(const hydro_body* b);
int hydro_actuator_stage_runs(const mjModel* m);
int hydro_fluid_on(const mjModel* m);

/* hydro_drag.c: drag geom by geom, each geom's own shape, immersion and flow, summed onto
   the body with their moments and integrated implicitly with the body's mass (vel: the
   body's [omega, v] at its CoM, world) */
void hydro_geom_drag(const mjModel* m, const mjData* d, const hydro_instance* h,
                     const hydro_body* b, const double vel[6], double force[3],
                     double torque[3]);

/* hydro_added.c: the body's added-mass matrix in the inertial frame, blended by immersion
   (phi), and half its rate split by sign, into its amix row mix (AMIX_WIDTH), with 1 at
   AMIX_RATES where that rate is not zero */
void hydro_added_matrix(hydro_instance* h, const hydro_body* b, double frac, double rate,
                        double* mix);

/* hydro_rotor.c: each rotor's medium effectiveness, from its disc against the local surface */
void hydro_rotor_media(const mjData* d, const hydro_instance* h, mjtNum* state);
double hydro_disc_air(double h, double e);
double hydro_near_water(double x, const double nw[4]);

/* hydro_paper.c: blend immersion in the arithmetic of huauv_mj/physics/python_fluid.py */
int hydro_paper_eligible(const mjModel* m, const hydro_instance* h);
void hydro_paper_passive(const mjModel* m, mjData* d, hydro_instance* h, mjtNum* state);
void hydro_paper_actuate(const mjModel* m, mjData* d, hydro_instance* h, mjtNum* state,
                         mjtNum* target);

/* hydro_forces.c, hydro_actuate.c: the two stages */
void hydro_passive(const mjModel* m, mjData* d, hydro_instance* h, mjtNum* state);
void hydro_gyroscopic(const mjModel* m, mjData* d, const hydro_instance* h, mjtNum* target);
void hydro_actuate(const mjModel* m, mjData* d, hydro_instance* h, mjtNum* state);
/* hydro_added_terms.c: the added-mass force's shared parts; hydro_added_tree.c: its general
   solve */
double hydro_midpoint_step(const mjModel* m);
void hydro_added_fixed(const double* x, const double* acc0, const double* kp, const double* nu,
                       int rates, double* fixed);
void hydro_added_known(const double* fixed, const double* ma, const double* kn,
                       const double* mid, int rates, double* b);
/* the added-mass solve's scratch, in doubles, for nadded bodies of m; its last 3 nv */
size_t hydro_added_work(const mjModel* m, int nadded);
double* hydro_added_scratch(const mjModel* m, hydro_instance* h);
void hydro_added_tree(const mjModel* m, mjData* d, hydro_instance* h, const double* f,
                      mjtNum* target);
void hydro_added_mass(const mjModel* m, mjData* d, hydro_instance* h, int early,
                      mjtNum* target);
void hydro_actuate_early(const mjModel* m, mjData* d, hydro_instance* h);

/* hydro_geometry.c, hydro_polyhedron.c, hydro_round.c: one primitive in its own frame,
   water {n.x < delta} */
double hydro_clip_sphere(double r, const double n[3], double delta, double c[3]);
double hydro_clip_ellipsoid(const double s[3], const double n[3], double delta, double c[3]);
double hydro_clip_box(const double e[3], const double n[3], double delta, double c[3]);
double hydro_clip_box_cap(const double e[3], const double n[3], double delta, double c[3],
                          double* cap);
void hydro_polyacc_init(hydro_polyacc* a, const double n[3], double delta);
void hydro_polyacc_faces(hydro_polyacc* a, const float* vert, const int* face, int nface);
double hydro_polyacc_result(const hydro_polyacc* a, double c[3]);
/* the area of the cut of a closed surface: minus the kept faces' area vector along n */
double hydro_polyacc_cap(const hydro_polyacc* a);
/* hydro_bvh.c: a mesh's faces in a tree of boxes, each with the closed-form sums that give
   its faces' whole contribution; a clip visits only the boxes the plane cuts */
#define HYDRO_BVH_FACES 64 /* meshes with more faces get a tree */
hydro_bvh* hydro_bvh_build(const float* vert, const int* face, int nface);
void hydro_bvh_free(hydro_bvh* t);
double hydro_bvh_clip(const hydro_bvh* t, const double n[3], double delta, double c[3],
                      double* cap);
double hydro_clip_mesh(const float* vert, const int* face, int nface, const double n[3],
                       double delta, double c[3], double* cap);
double hydro_clip_cylinder(double r, double h, const double n[3], double delta, double c[3]);
double hydro_clip_capsule(double r, double h, const double n[3], double delta, double c[3]);
/* hull: per model geom, the convex hull a mesh displaces water by (or NULL) */
double hydro_clip_geom_cap(const mjModel* m, const hydro_hull* hull, int g, const double n[3],
                           double delta, double c[3], double* cap);
double hydro_clip_geom(const mjModel* m, const hydro_hull* hull, int g, const double n[3],
                       double delta, double c[3]);

#endif

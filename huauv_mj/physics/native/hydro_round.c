/* Submerged volume and centroid of a cylinder and a capsule below a plane (huauv.fluid).

   Geom frame, axis z, water {x : n.x < delta}; see hydro_geometry.c for the conventions.

   * cylinder: disc segments along the axis, integrated in closed form. Where the plane is
     within 0.05 (chord width over radius) of parallel to the axis the closed form cancels
     badly, and a 16-point Gauss-Legendre rule over the pieces between the chord kinks takes
     over, with a cosine substitution that makes the (r - |c|)^(3/2) ends smooth;
   * capsule: that cylinder plus two hemispheres, each a ball cut by the plane and by its own
     equator, integrated in closed form across the slices parallel to the water plane.

   Both agree with an independent quadrature to 1e-11 in volume and 1e-9 in centroid, relative
   to the shape's size (tests/test_hydro_geometry.py). */

#include <math.h>
#include <string.h>

#include "hydro.h"

static double clip(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

/* ---- cylinder: disc segments integrated along the axis ---------------------------------- */

/* Antiderivatives over the chord position c (x = c / r) of a disc of radius r:
   A(c) the area with u < c, c A(c), and the segment's first moment along u. */
static void disc_primitives(double r, double cpos, double out[3]) {
  double r3 = r * r * r, r4 = r3 * r;
  if (cpos <= -r) {
    out[0] = out[1] = out[2] = 0.0;
    return;
  }
  if (cpos >= r) {
    out[0] = M_PI * r3 + M_PI * r * r * (cpos - r);
    out[1] = 3.0 * M_PI * r4 / 8.0 + M_PI * r * r * (cpos * cpos - r * r) / 2.0;
    out[2] = -M_PI * r4 / 4.0;
    return;
  }
  double x = cpos / r, sq = sqrt(1.0 - x * x), ac = acos(x), as = asin(x);
  out[0] = r3 * (M_PI * x - x * ac + sq - sq * sq * sq / 3.0);
  out[1] = r4 * (M_PI * x * x / 2.0 - x * x * ac / 2.0 - as / 8.0 + x * sq * (1.0 + 2.0 * x * x) / 8.0
                 - M_PI / 16.0);
  out[2] = r4 * (-(x * (5.0 - 2.0 * x * x) * sq + 3.0 * as) / 12.0 - M_PI / 8.0);
}

/* area of the disc with u < c, and its first moment along u */
#define NEAR_PARALLEL 0.05
#define GAUSS_N 16
static const double gauss_x[GAUSS_N] = {
    -0.9894009349916499, -0.9445750230732326, -0.8656312023878318, -0.7554044083550030,
    -0.6178762444026438, -0.4580167776572274, -0.2816035507792589, -0.0950125098376374,
    0.0950125098376374, 0.2816035507792589, 0.4580167776572274, 0.6178762444026438,
    0.7554044083550030, 0.8656312023878318, 0.9445750230732326, 0.9894009349916499};
static const double gauss_w[GAUSS_N] = {
    0.0271524594117542, 0.0622535239386475, 0.0951585116824926, 0.1246289712555341,
    0.1495959888165767, 0.1691565193950026, 0.1826034150449236, 0.1894506104550686,
    0.1894506104550686, 0.1826034150449236, 0.1691565193950026, 0.1495959888165767,
    0.1246289712555341, 0.0951585116824926, 0.0622535239386475, 0.0271524594117542};

static void disc_segment(double r, double cpos, double* area, double* mom) {
  if (cpos <= -r) {
    *area = *mom = 0.0;
  } else if (cpos >= r) {
    *area = M_PI * r * r;
    *mom = 0.0;
  } else {
    double q = r * r - cpos * cpos;
    *area = r * r * (M_PI - acos(cpos / r)) + cpos * sqrt(q);
    *mom = -2.0 / 3.0 * q * sqrt(q);
  }
}

double hydro_clip_cylinder(double r, double h, const double n[3], double delta, double c[3]) {
  double nz = n[2], np = sqrt(n[0] * n[0] + n[1] * n[1]);
  double uhat[2] = {np > 0.0 ? n[0] / np : 1.0, np > 0.0 ? n[1] / np : 0.0};
  double vol, ms, mu; /* volume, axial and lateral moments */
  if (np < 1e-14) {   /* the plane is perpendicular to the axis: a slab */
    double lo = -h, hi = h;
    if (nz > 0.0) hi = clip(delta / nz, -h, h);
    else lo = clip(delta / nz, -h, h);
    vol = M_PI * r * r * (hi - lo);
    ms = vol * (hi + lo) / 2.0;
    mu = 0.0;
  } else if (fabs(nz) * 2.0 * h < NEAR_PARALLEL * r * np) {
    /* nearly parallel: Gauss-Legendre in s, split where the chord leaves the disc, with
       s = a + (b - a)(1 - cos phi)/2 so that the (r - |c|)^(3/2) ends become smooth */
    double cuts[4] = {-h, h, clip((delta - np * r) / nz, -h, h), clip((delta + np * r) / nz, -h, h)};
    if (cuts[2] > cuts[3]) {
      double t = cuts[2];
      cuts[2] = cuts[3];
      cuts[3] = t;
    }
    double pts[4] = {-h, cuts[2], cuts[3], h};
    vol = ms = mu = 0.0;
    for (int piece = 0; piece < 3; piece++) {
      double a = pts[piece], b = pts[piece + 1];
      if (b <= a) continue;
      for (int i = 0; i < GAUSS_N; i++) {
        double phi = M_PI / 2.0 * (gauss_x[i] + 1.0);
        double s = a + (b - a) * (1.0 - cos(phi)) / 2.0;
        double w = gauss_w[i] * M_PI / 2.0 * (b - a) * sin(phi) / 2.0, area, mom;
        disc_segment(r, (delta - nz * s) / np, &area, &mom);
        vol += w * area;
        ms += w * s * area;
        mu += w * mom;
      }
    }
  } else {
    double ca = (delta + nz * h) / np, cb = (delta - nz * h) / np; /* c at s = -h, +h */
    double lo = ca < cb ? ca : cb, hi = ca < cb ? cb : ca, plo[3], phi[3];
    disc_primitives(r, lo, plo);
    disc_primitives(r, hi, phi);
    double scale = np / fabs(nz);
    vol = scale * (phi[0] - plo[0]);
    ms = scale / nz * (delta * (phi[0] - plo[0]) - np * (phi[1] - plo[1]));
    mu = scale * (phi[2] - plo[2]);
  }
  if (vol <= 0.0) {
    c[0] = c[1] = c[2] = 0.0;
    return 0.0;
  }
  c[0] = mu * uhat[0] / vol;
  c[1] = mu * uhat[1] / vol;
  c[2] = ms / vol;
  return vol;
}

/* ---- hemisphere: the unit ball cut by its equator (t = x.e >= 0) and by n.x < delta -------

   Slices parallel to the water plane, at w = n.x, are discs of radius sqrt(1 - w^2); the
   equator cuts each along a chord. With k = cot(angle between n and e) and K = 1 + k^2, the
   chord leaves the disc for |w| > s = 1/sqrt(K): there the slice is whole or empty. The band
   |w| <= s is integrated with the antiderivatives below (derivation in docs/hydro.md). */

typedef struct {
  double k, kk, sk; /* k, K, sqrt(K) */
} hemi;

/* antiderivatives in the band at w: volume, moment along n, moment along xi. At the band's
   ends (edge = -1 or +1, w = -s or +s) the chord is tangent: q = 0 exactly, which the atan
   terms need (a rounded q of 1e-8 would cost 1e-5 where k is small). */
static void hemi_band(const hemi* p, double w, int edge, double out[3]) {
  double k = p->k, K = p->kk, sK = p->sk;
  double rho2 = (1.0 - w) * (1.0 + w);
  double q2 = rho2 - k * k * w * w; /* 1 - K w^2, without cancelling 1 against K w^2 */
  double q = edge || q2 <= 0.0 ? 0.0 : sqrt(q2);
  double y = edge || rho2 <= 0.0 ? (w * k > 0.0 ? 1.0 : -1.0) : w * k / sqrt(rho2);
  double g = acos(clip(y, -1.0, 1.0));
  double u = edge ? (double)edge : clip(sK * w, -1.0, 1.0), as = asin(u);
  double p1 = w - w * w * w / 3.0;
  double at = atan(q / k);
  out[0] = M_PI * p1 - p1 * g + k * q / (3.0 * K) + 2.0 / 3.0 * at - k * q * q2 / (3.0 * K);
  double pint = w * w / 2.0 - w * w * w * w / 4.0;
  double j1 = as / sK - as / (2.0 * K * sK) + u * q / (2.0 * K * sK);
  double ak = fabs(k);
  double j2 = atan2(ak * w, q) / ak;
  double w2q = (as / 8.0 - u * (1.0 - 2.0 * u * u) * q / 8.0) / (K * sK);
  out[1] = M_PI * pint - (pint * g + k * (-j1 / 4.0 + j2 / 4.0)) + k * w2q;
  out[2] = 2.0 / 3.0 * (u * (5.0 - 2.0 * u * u) * q + 3.0 * as) / (8.0 * sK);
}

/* whole slices between w = a and w = b */
static void whole_slices(double a, double b, double out[3]) {
  out[0] = M_PI * ((b - b * b * b / 3.0) - (a - a * a * a / 3.0));
  out[1] = M_PI * ((b * b / 2.0 - b * b * b * b / 4.0) - (a * a / 2.0 - a * a * a * a / 4.0));
  out[2] = 0.0;
}

/* unit ball, equator normal e, water n.x < delta: volume; centroid in c */
static double unit_hemisphere(const double e[3], const double n[3], double delta, double c[3]) {
  double ca = e[0] * n[0] + e[1] * n[1] + e[2] * n[2];
  ca = clip(ca, -1.0, 1.0);
  double sa = sqrt(1.0 - ca * ca);
  double d = clip(delta, -1.0, 1.0);
  double vol = 0.0, mn = 0.0, mx = 0.0;
  if (sa < 1e-12) { /* the plane is parallel to the equator: slab of the hemisphere */
    double lo = 0.0, hi = 1.0, t[3];
    if (ca > 0.0) hi = clip(d, 0.0, 1.0);
    else lo = clip(-d, 0.0, 1.0);
    whole_slices(lo, hi, t);
    vol = t[0];
    double mt = t[1];
    for (int i = 0; i < 3; i++) c[i] = vol > 0.0 ? mt / vol * e[i] : 0.0;
    return vol;
  }
  hemi p;
  p.k = ca / sa;
  if (fabs(p.k) < 1e-12) p.k = 1e-12;
  p.kk = 1.0 + p.k * p.k;
  p.sk = sqrt(p.kk);
  double s = 1.0 / p.sk, t[3], blo[3], bhi[3];
  if (p.k < 0.0 && d > -1.0) { /* whole slices below the band */
    whole_slices(-1.0, d < -s ? d : -s, t);
    vol += t[0];
    mn += t[1];
  }
  if (d > -s) { /* the band */
    hemi_band(&p, -s, -1, blo);
    if (d < s) hemi_band(&p, d, 0, bhi);
    else hemi_band(&p, s, 1, bhi);
    vol += bhi[0] - blo[0];
    mn += bhi[1] - blo[1];
    mx += bhi[2] - blo[2];
  }
  if (p.k > 0.0 && d > s) { /* whole slices above it */
    whole_slices(s, d, t);
    vol += t[0];
    mn += t[1];
  }
  if (vol <= 0.0) {
    c[0] = c[1] = c[2] = 0.0;
    return 0.0;
  }
  for (int i = 0; i < 3; i++) {
    double xi = (e[i] - ca * n[i]) / sa;
    c[i] = (mn * n[i] + mx * xi) / vol;
  }
  return vol;
}

double hydro_clip_capsule(double r, double h, const double n[3], double delta, double c[3]) {
  double cc[3], total = 0.0, mom[3] = {0, 0, 0};
  double v = hydro_clip_cylinder(r, h, n, delta, cc);
  total += v;
  for (int i = 0; i < 3; i++) mom[i] += v * cc[i];
  for (int sign = -1; sign <= 1; sign += 2) {
    double e[3] = {0.0, 0.0, (double)sign}, ch[3];
    double dl = (delta - sign * h * n[2]) / r; /* the plane relative to the cap's centre */
    double vh = unit_hemisphere(e, n, dl, ch) * r * r * r;
    total += vh;
    mom[0] += vh * ch[0] * r;
    mom[1] += vh * ch[1] * r;
    mom[2] += vh * (ch[2] * r + sign * h);
  }
  for (int i = 0; i < 3; i++) c[i] = total > 0.0 ? mom[i] / total : 0.0;
  return total;
}

/* huauv.fluid's sea arithmetic, one element at a time: the sine and cosine of a wave phase,
   e^x, a component's phase and its share of the surface and of the water's motion.
   hydro_env.c inlines these both into its loops over many components, which the compiler
   runs several at once, and into its path for a few components one at a time, so a sea's
   answer is the same bits either way. Internal to the plugin. */

#ifndef HUAUV_HYDRO_WIDE_H
#define HUAUV_HYDRO_WIDE_H

#include <math.h>
#include <stdint.h>
#include <string.h>

/* A loop over elements is written so that the compiler runs several at once: eight wide
   with AVX-512, four with AVX2, picked at load time where the processor has it
   (target_clones), two wide otherwise. The same operations in every lane and no fused
   multiply-add, so every clone gives the same bits. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__GLIBC__)
#define HYDRO_WIDE                                                          \
  __attribute__((optimize("O3", "no-trapping-math", "fp-contract=off"), \
                 target_clones("avx512f", "avx2", "default")))
#elif defined(__GNUC__) && !defined(__clang__)
#define HYDRO_WIDE __attribute__((optimize("O3", "no-trapping-math", "fp-contract=off")))
#else
#define HYDRO_WIDE
#endif
#if defined(__GNUC__)
#define HYDRO_INLINE static inline __attribute__((always_inline))
#else
#define HYDRO_INLINE static inline
#endif

/* phases beyond this are libm's own (hydro_sincos's reduction is exact below it) */
#define HYDRO_PHASE_FAR 1.6e6

/* fdlibm's arithmetic, written once for hydro_sincos and hydro_exp here and for their lanes in
   hydro_lanes.h (the macros take doubles or vectors of them alike): the rounding shift 1.5 2^52
   (x + shift - shift rounds x to a whole number, held in the sum's low bits); pi/2 in three
   parts (its first 33 bits, the next 33, the rest) and the sine and cosine kernels on
   [-pi/4, pi/4]; ln 2 in two parts and e^x's rational kernel. */
#define HW_SHIFT 0x1.8p52
#define HW_INVPIO2 6.36619772367581382433e-01
#define HW_PIO2_1 1.57079632673412561417e+00
#define HW_PIO2_2 6.07710050630396597660e-11
#define HW_PIO2_2T 2.02226624879595063154e-21
#define HW_S1 -1.66666666666666324348e-01
#define HW_S2 8.33333333332248946124e-03
#define HW_S3 -1.98412698298579493134e-04
#define HW_S4 2.75573137070700676789e-06
#define HW_S5 -2.50507602534068634195e-08
#define HW_S6 1.58969099521155010221e-10
#define HW_C1 4.16666666666666019037e-02
#define HW_C2 -1.38888888888741095749e-03
#define HW_C3 2.48015872894767294178e-05
#define HW_C4 -2.75573143513906633035e-07
#define HW_C5 2.08757232129817482790e-09
#define HW_C6 -1.13596475577881948265e-11
#define HW_INVLN2 1.44269504088896338700e+00
#define HW_LN2HI 6.93147180369123816490e-01
#define HW_LN2LO 1.90821492927058770002e-10
#define HW_P1 1.66666666666666019037e-01
#define HW_P2 -2.77777777770155933842e-03
#define HW_P3 6.61375632143793436117e-05
#define HW_P4 -1.65339022054652515390e-06
#define HW_P5 4.13813679705723846039e-08
/* x - n pi/2 from n = fn; the kernels at r (z = r^2); e^x's from r = hi - lo, t = r^2 */
#define HW_REDUCE(v, fn) ((((v) - (fn) * HW_PIO2_1) - (fn) * HW_PIO2_2) - (fn) * HW_PIO2_2T)
#define HW_SINPOLY(z) \
  (HW_S1 + (z) * (HW_S2 + (z) * (HW_S3 + (z) * (HW_S4 + (z) * (HW_S5 + (z) * HW_S6)))))
#define HW_COSPOLY(z) \
  (HW_C1 + (z) * (HW_C2 + (z) * (HW_C3 + (z) * (HW_C4 + (z) * (HW_C5 + (z) * HW_C6)))))
#define HW_SIN(r, z) ((r) + (r) * (z) * HW_SINPOLY(z))
#define HW_COS(z) (1.0 - (0.5 * (z) - (z) * (z) * HW_COSPOLY(z)))
#define HW_EXPPOLY(r, t) \
  ((r) - (t) * (HW_P1 + (t) * (HW_P2 + (t) * (HW_P3 + (t) * (HW_P4 + (t) * HW_P5)))))
#define HW_EXPKERNEL(hi, lo, r, c) (1.0 - (((lo) - ((r) * (c)) / (2.0 - (c))) - (hi)))

/* sin and cos of a wave phase x, |x| < HYDRO_PHASE_FAR: a reduction by pi/2 in three parts
   (fdlibm's 33-bit pi/2 split, exact products for |n| < 2^20) and fdlibm's kernels on
   [-pi/4, pi/4], the quadrant taken from the rounded quotient's low bits rather than a
   branch; within 2.3e-16 of libm's (tests/test_sea.py, against libm on 120 000 phases).
   Beyond, x counts as 0: the caller takes libm's there. */
HYDRO_INLINE void hydro_sincos(double x, double* s, double* c) {
  double v = fabs(x) < HYDRO_PHASE_FAR ? x : 0.0;
  double tn = v * HW_INVPIO2 + HW_SHIFT, fn = tn - HW_SHIFT; /* fn: the nearest whole number */
  double r = HW_REDUCE(v, fn);
  double z = r * r;
  double sr = HW_SIN(r, z), cr = HW_COS(z);
  uint64_t q; /* tn's low bits hold fn: fn mod 4, the quadrant */
  memcpy(&q, &tn, sizeof(q));
  q &= 3u;
  /* an odd quadrant swaps the kernels (+ 0.0: a zero is +0, whichever kernel gave it) */
  double sv = ((q & 1u) ? cr : sr) + 0.0, cv = ((q & 1u) ? sr : cr) + 0.0;
  *s = (q & 2u) ? -sv : sv;
  *c = ((q + 1u) & 2u) ? -cv : cv;
}

/* e^x: Tang's reduction by ln 2 (fdlibm's split, x = k ln 2 + r) and fdlibm's rational
   kernel, scaled by 2^k built in the exponent bits; within one unit in the last place of
   libm's (tests/test_sea.py). x is held to [-700, 700]: e^-700 is below 1e-304, nothing
   beside the orbital speeds it scales. */
HYDRO_INLINE double hydro_exp(double x) {
  static const double shift = HW_SHIFT;
  double v = x < -700.0 ? -700.0 : (x > 700.0 ? 700.0 : x);
  double tk = v * HW_INVLN2 + HW_SHIFT, k = tk - HW_SHIFT; /* k: the nearest whole number */
  double hi = v - k * HW_LN2HI, lo = k * HW_LN2LO, r = hi - lo;
  double t = r * r;
  double c = HW_EXPPOLY(r, t);
  double e = HW_EXPKERNEL(hi, lo, r, c);
  uint64_t bits, base; /* tk's low bits hold k: 2^k from them (unsigned: defined for any) */
  memcpy(&bits, &tk, sizeof(bits));
  memcpy(&base, &shift, sizeof(base));
  uint64_t scale = (bits - base + 1023u) << 52;
  double two;
  memcpy(&two, &scale, sizeof(two));
  return e * two;
}

/* a component's phase psi = k (x cos theta + y sin theta) - omega t + phi */
HYDRO_INLINE double hydro_phase(double k, double dx, double dy, double omega, double phase,
                                double x, double y, double t) {
  return k * (x * dx + y * dy) - omega * t + phase;
}

/* after hydro_sincos of n phases x: libm's sin and cos of those beyond HYDRO_PHASE_FAR (or
   not finite), which it counted as 0 */
HYDRO_INLINE void hydro_far_phases(int n, const double* restrict x, double* restrict s,
                                   double* restrict c) {
  int far = 0;
  for (int i = 0; i < n; i++) far |= !(fabs(x[i]) < HYDRO_PHASE_FAR);
  for (int i = 0; far && i < n; i++) {
    if (!(fabs(x[i]) < HYDRO_PHASE_FAR)) s[i] = sin(x[i]), c[i] = cos(x[i]);
  }
}

/* sin and cos of any phase: hydro_sincos, or libm's beyond HYDRO_PHASE_FAR */
HYDRO_INLINE void hydro_sincos_any(double x, double* s, double* c) {
  if (fabs(x) < HYDRO_PHASE_FAR) hydro_sincos(x, s, c);
  else *s = sin(x), *c = cos(x);
}

/* one component's share of the surface: a cos psi into *e, of its gradient into *gx, *gy */
HYDRO_INLINE void hydro_surface_share(double amp, double k, double dx, double dy, double s,
                                      double c, double* e, double* gx, double* gy) {
  *e = amp * c;
  double sl = -amp * k * s;
  *gx = sl * dx;
  *gy = sl * dy;
}

/* one component's share of the water's motion at a point, from its sin s and cos c of the
   phase and its decay e^{k z'} (which becomes its orbital speed a omega e^{k z'}):
   v = speed f(psi), f = (c dx, c dy, s), into term[0..3); with acc, its local acceleration
   into term[3..6) and its velocity gradient (row-major, along x, y through psi and along z
   through the decay) into term[6..15). term[r] is at term + r * stride. */
HYDRO_INLINE void hydro_motion_share(double amp, double k, double omega, double dx, double dy,
                                     double s, double c, double decay, int acc, double* term,
                                     int stride) {
  double sp = amp * omega * decay; /* a omega e^{k z'} */
  term[0] = sp * c * dx;
  term[stride] = sp * c * dy;
  term[2 * stride] = sp * s;
  if (!acc) return;
  double ac = sp * omega;
  term[3 * stride] = ac * s * dx;
  term[4 * stride] = ac * s * dy;
  term[5 * stride] = -(ac * c);
  double f0 = c * dx, f1 = c * dy, f2 = s;
  double d0 = -s * dx, d1 = -s * dy, d2 = c;
  double kx = sp * k * dx, ky = sp * k * dy, kz = sp * k;
  term[6 * stride] = kx * d0, term[7 * stride] = ky * d0, term[8 * stride] = kz * f0;
  term[9 * stride] = kx * d1, term[10 * stride] = ky * d1, term[11 * stride] = kz * f1;
  term[12 * stride] = kx * d2, term[13 * stride] = ky * d2, term[14 * stride] = kz * f2;
}

#endif

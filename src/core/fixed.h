/* SPDX-License-Identifier: Apache-2.0 */
/* fixed.h — fixed-point formats and arithmetic for the loop (pose, AUs, blendshapes).
 *
 * A value's Q format is part of its type or field name; QI.F means I integer bits (sign included)
 * and F fraction bits, value = raw / 2^F.
 *
 *   type     storage  format  range                      resolution   use
 *   q16_t    int32    Q16.16  -32768 .. 32767.99998      1.53e-5      general scalars, angles (rad)
 *   q15_t    int16    Q1.15   -1 .. 0.99997              3.05e-5      weights 0..1, coefficients
 *   q30_t    int32    Q2.30   -2 .. 1.999999999          9.31e-10     unit vectors, rotation matrices
 *   mm_q4    int32    Q27.4   +-134 km                   1/16 mm      positions in millimetres
 *
 * Worked examples (checked in tests/unit/test_core_fixed.c):
 *   q16: 1.5 -> 98304 (0x18000), -0.25 -> -16384; q16_mul(98304, -16384) = -24576 (-0.375);
 *        q16_div(Q16_ONE, 3 * Q16_ONE) = 21845 (0.33333); q16_sqrt(2 * Q16_ONE) = 92682 (1.41421);
 *        pi = 205887, q16_atan2(Q16_ONE, -Q16_ONE) = 154416 (3pi/4 = 2.35620).
 *   q15: 0.5 -> 16384, 0.75 -> 24576; q15_mul(16384, 24576) = 12288 (0.375); 1.0 saturates to 32767.
 *   q30: cos(30 deg) = 0.8660254 -> 929887697; q30_mul(Q30_ONE, x) = x.
 *   mm_q4: naming guidance for other unit-carrying values: <unit>_q<F> is an int32 in that unit with
 *        F fraction bits, e.g. 1234.5625 mm -> mm_q4 19753; px_q8 for sub-pixel coordinates.
 *
 * Rules: every conversion and product rounds to nearest with ties away from zero (so f(-x) = -f(x)),
 * every result that does not fit saturates to the type's MIN/MAX (never wraps), products use 64-bit
 * intermediates. Division by zero saturates towards the sign of the dividend (0/0 = 0). Angles are
 * q16_t radians. Right shifts of negative values are arithmetic (GCC/Clang define it so).
 * Error bounds (tests check them against double over random inputs): conversions, mul, div, sqrt
 * <= 0.5 LSB; sin/cos <= 1 LSB of Q16 (q30_sincos <= 4 LSB of Q30, 4e-9); atan2 <= 1 LSB of
 * Q16 (1.5e-5 rad) for any pair of int32 inputs of the same scale. */
#ifndef AVB_FIXED_H
#define AVB_FIXED_H
#include <math.h>
#include <stdint.h>

typedef int32_t q16_t;
typedef int16_t q15_t;
typedef int32_t q30_t;
typedef int32_t mm_q4;

#define Q16_ONE ((q16_t)65536)
#define Q16_MAX ((q16_t)INT32_MAX)
#define Q16_MIN ((q16_t)INT32_MIN)
#define Q16_PI ((q16_t)205887)      /* round(pi * 2^16) */
#define Q16_HALF_PI ((q16_t)102944) /* round(pi/2 * 2^16) */
#define Q15_MAX ((q15_t)INT16_MAX)
#define Q15_MIN ((q15_t)INT16_MIN)
#define Q30_ONE ((q30_t)(1 << 30))
#define Q30_MAX ((q30_t)INT32_MAX)
#define Q30_MIN ((q30_t)INT32_MIN)

/* ---- integer helpers ---- */
static inline int32_t avb_sat_i32(int64_t v)
{
    return v > INT32_MAX ? INT32_MAX : v < INT32_MIN ? INT32_MIN : (int32_t)v;
}
static inline int16_t avb_sat_i16(int64_t v)
{
    return v > INT16_MAX ? INT16_MAX : v < INT16_MIN ? INT16_MIN : (int16_t)v;
}
static inline int32_t avb_clamp_i32(int32_t v, int32_t lo, int32_t hi) { return v < lo ? lo : v > hi ? hi : v; }
static inline q16_t q16_clamp(q16_t v, q16_t lo, q16_t hi) { return avb_clamp_i32(v, lo, hi); }
static inline q15_t q15_clamp(q15_t v, q15_t lo, q15_t hi) { return v < lo ? lo : v > hi ? hi : v; }

/* v / 2^s rounded to nearest, ties away from zero; 1 <= s <= 62, |v| < 2^63 - 2^(s-1). */
static inline int64_t avb_rshift_round(int64_t v, int s)
{
    int64_t half = (int64_t)1 << (s - 1);
    return v >= 0 ? (v + half) >> s : -((-v + half) >> s);
}
/* (a * b) / 2^s rounded and saturated: products of mixed formats, e.g. an mm_q4 position times a
 * q30 rotation entry is avb_mul_shift(p, r, 30) in mm_q4. 1 <= s <= 62. */
static inline int32_t avb_mul_shift(int32_t a, int32_t b, int s) { return avb_sat_i32(avb_rshift_round((int64_t)a * b, s)); }
/* n / d rounded to nearest, ties away from zero; d != 0, |n| and |d| < 2^62. */
static inline int64_t avb_div_round(int64_t n, int64_t d)
{
    int neg = (n < 0) != (d < 0);
    uint64_t un = n < 0 ? (uint64_t)-n : (uint64_t)n, ud = d < 0 ? (uint64_t)-d : (uint64_t)d;
    uint64_t q = (un + ud / 2) / ud;
    return neg ? -(int64_t)q : (int64_t)q;
}
/* floor(sqrt(n)), exact for every input. */
uint16_t avb_isqrt32(uint32_t n);
uint32_t avb_isqrt64(uint64_t n);

/* ---- conversions (round to nearest, saturating; NaN -> 0) ---- */
static inline int32_t avb_fixed_from_double(double x, int frac_bits)
{
    if (x != x) return 0;
    double v = round(ldexp(x, frac_bits));
    return v >= 2147483647.0 ? INT32_MAX : v <= -2147483648.0 ? INT32_MIN : (int32_t)v;
}
static inline q16_t q16_from_double(double x) { return avb_fixed_from_double(x, 16); }
static inline double q16_to_double(q16_t x) { return x / 65536.0; }
static inline q16_t q16_from_int(int32_t i) { return avb_sat_i32((int64_t)i * 65536); }
/* Nearest integer (ties away from zero). */
static inline int32_t q16_to_int(q16_t x) { return (int32_t)avb_rshift_round(x, 16); }
static inline q15_t q15_from_double(double x) { return avb_sat_i16(avb_fixed_from_double(x, 15)); }
static inline double q15_to_double(q15_t x) { return x / 32768.0; }
static inline q30_t q30_from_double(double x) { return avb_fixed_from_double(x, 30); }
static inline double q30_to_double(q30_t x) { return x / 1073741824.0; }
static inline q16_t q16_from_q15(q15_t x) { return (q16_t)x * 2; }
static inline q15_t q15_from_q16(q16_t x) { return avb_sat_i16(avb_rshift_round(x, 1)); }
static inline q16_t q16_from_q30(q30_t x) { return (q16_t)avb_rshift_round(x, 14); }
static inline q30_t q30_from_q16(q16_t x) { return avb_sat_i32((int64_t)x * 16384); }

/* ---- arithmetic (saturating, rounded) ---- */
static inline q16_t q16_add(q16_t a, q16_t b) { return avb_sat_i32((int64_t)a + b); }
static inline q16_t q16_sub(q16_t a, q16_t b) { return avb_sat_i32((int64_t)a - b); }
static inline q16_t q16_mul(q16_t a, q16_t b) { return avb_sat_i32(avb_rshift_round((int64_t)a * b, 16)); }
static inline q16_t q16_div(q16_t a, q16_t b)
{
    if (b == 0) return a > 0 ? Q16_MAX : a < 0 ? Q16_MIN : 0;
    return avb_sat_i32(avb_div_round((int64_t)a * 65536, b));
}
/* 1/x; 0 -> Q16_MAX, |x| < 1 LSB results saturate. */
static inline q16_t q16_recip(q16_t x) { return q16_div(Q16_ONE, x); }
/* sqrt(x) rounded to nearest; negative input -> 0. */
q16_t q16_sqrt(q16_t x);

static inline q15_t q15_add(q15_t a, q15_t b) { return avb_sat_i16((int32_t)a + b); }
static inline q15_t q15_sub(q15_t a, q15_t b) { return avb_sat_i16((int32_t)a - b); }
/* (-1) * (-1) saturates to Q15_MAX. */
static inline q15_t q15_mul(q15_t a, q15_t b) { return avb_sat_i16(avb_rshift_round((int32_t)a * b, 15)); }
/* Weighted value: x (Q16) times weight w (Q15), result Q16. */
static inline q16_t q16_mul_q15(q16_t x, q15_t w) { return avb_sat_i32(avb_rshift_round((int64_t)x * w, 15)); }

static inline q30_t q30_add(q30_t a, q30_t b) { return avb_sat_i32((int64_t)a + b); }
static inline q30_t q30_sub(q30_t a, q30_t b) { return avb_sat_i32((int64_t)a - b); }
static inline q30_t q30_mul(q30_t a, q30_t b) { return avb_sat_i32(avb_rshift_round((int64_t)a * b, 30)); }

/* ---- trigonometry (CORDIC, fixed.c) ---- */
/* Any q16 angle (radians, reduced modulo 2pi exactly enough for the whole range). */
q16_t q16_sin(q16_t angle);
q16_t q16_cos(q16_t angle);
/* Both at once in Q2.30 (for rotation matrices). */
void q30_sincos(q16_t angle, q30_t *s, q30_t *c);
/* atan2(y, x) in q16 radians, -pi..pi; y and x may be any int32 of the same scale (q16, mm_q4,
 * pixels); atan2(0, 0) = 0. */
q16_t q16_atan2(int32_t y, int32_t x);
#endif

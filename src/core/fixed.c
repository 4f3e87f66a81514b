/* SPDX-License-Identifier: Apache-2.0 */
/* fixed.c — integer square roots and CORDIC trigonometry for fixed.h.
 *
 * CORDIC works on int64: angles in Q32 radians (pi = 13493037705), vectors in Q40 (rotation) or
 * normalised to ~2^40 (vectoring), 32 iterations, so the truncation of the shifts (~32 LSB of Q40)
 * stays far below one LSB of the q30 and q16 results. */
#include "core/fixed.h"
#include <stddef.h>

/* round(atan(2^-i) * 2^32), i = 0..31 (computed with double atan; from i = 11 on it is 2^(32-i)). */
static const int64_t atan_q32[32] = {
    3373259426ll, 1991351318ll, 1052175346ll, 534100635ll, 268086748ll, 134174063ll, 67103403ll,
    33553749ll, 16777131ll, 8388597ll, 4194303ll, 2097152ll, 1048576ll, 524288ll, 262144ll, 131072ll,
    65536ll, 32768ll, 16384ll, 8192ll, 4096ll, 2048ll, 1024ll, 512ll, 256ll, 128ll, 64ll, 32ll, 16ll,
    8ll, 4ll, 2ll,
};
#define PI_Q32 13493037705ll      /* round(pi * 2^32) */
#define TWO_PI_Q32 26986075409ll  /* floor(2 pi * 2^32) */
#define TWO_PI_LO_Q64 189141414ll /* 2 pi * 2^64 - TWO_PI_Q32 * 2^32, the next 32 bits (for reduction) */
#define HALF_PI_Q32 6746518852ll  /* round(pi/2 * 2^32) */
#define CORDIC_K_Q40 667681663043ll /* round(prod 1/sqrt(1 + 2^-2i) * 2^40) = 0.60725293500888 */

uint32_t avb_isqrt64(uint64_t n)
{
    if (n == 0) return 0;
    uint64_t res = 0, bit = 1ull << ((63 - __builtin_clzll(n)) & ~1); /* highest power of 4 <= n */
    while (bit) {
        if (n >= res + bit) {
            n -= res + bit;
            res = (res >> 1) + bit;
        } else {
            res >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)res;
}

/* floor(sqrt(n)) < 2^16 for every 32-bit n, so the 64-bit digit-by-digit root gives it exactly. */
uint16_t avb_isqrt32(uint32_t n) { return (uint16_t)avb_isqrt64(n); }

q16_t q16_sqrt(q16_t x)
{
    if (x <= 0) return 0;
    uint64_t v = (uint64_t)x << 16;
    uint64_t r = avb_isqrt64(v);
    if (v - r * r > r) r++; /* sqrt(v) >= r + 1/2  <=>  v > r^2 + r for integers */
    return (q16_t)r;
}

/* Rotation mode: (K, 0) rotated by z (Q32, |z| <= pi/2) gives (cos z, sin z) in Q40. */
static void cordic_rotate(int64_t z, int64_t *c, int64_t *s)
{
    int64_t x = CORDIC_K_Q40, y = 0;
    for (int i = 0; i < 32; i++) {
        int64_t dx = y >> i, dy = x >> i;
        if (z >= 0) {
            x -= dx; y += dy; z -= atan_q32[i];
        } else {
            x += dx; y -= dy; z += atan_q32[i];
        }
    }
    *c = x;
    *s = y;
}

void q30_sincos(q16_t angle, q30_t *s, q30_t *c)
{
    /* Two-constant reduction: k turns of floor(2pi) in Q32 would drift 0.044 LSB per turn. */
    int64_t a = (int64_t)angle * 65536, z = a;
    if (a > PI_Q32 || a < -PI_Q32) { /* the 64-bit division only for angles outside -pi..pi */
        int64_t k = avb_div_round(a, TWO_PI_Q32); /* |k| <= 5215 */
        z = a - k * TWO_PI_Q32 - avb_rshift_round(k * TWO_PI_LO_Q64, 32);
    }
    if (z > PI_Q32) z -= TWO_PI_Q32;
    if (z < -PI_Q32) z += TWO_PI_Q32;
    int neg = 0;
    if (z > HALF_PI_Q32) { z -= PI_Q32; neg = 1; }
    if (z < -HALF_PI_Q32) { z += PI_Q32; neg = 1; }
    int64_t cc, ss;
    cordic_rotate(z, &cc, &ss);
    if (neg) { cc = -cc; ss = -ss; }
    if (s) *s = avb_sat_i32(avb_rshift_round(ss, 10));
    if (c) *c = avb_sat_i32(avb_rshift_round(cc, 10));
}

q16_t q16_sin(q16_t angle)
{
    q30_t s;
    q30_sincos(angle, &s, NULL);
    return q16_from_q30(s);
}

q16_t q16_cos(q16_t angle)
{
    q30_t c;
    q30_sincos(angle, NULL, &c);
    return q16_from_q30(c);
}

q16_t q16_atan2(int32_t y32, int32_t x32)
{
    int64_t x = x32, y = y32, z = 0;
    if (x == 0 && y == 0) return 0;
    if (x < 0) { /* rotate by pi into the right half-plane, where vectoring converges */
        z = y >= 0 ? PI_Q32 : -PI_Q32;
        x = -x;
        y = -y;
    }
    /* Normalise so max(|x|, |y|) is in [2^39, 2^40): growth (1.65 * sqrt 2) stays below 2^42. */
    int64_t m = x > (y < 0 ? -y : y) ? x : (y < 0 ? -y : y);
    while (m < (1ll << 39)) { m *= 2; x *= 2; y *= 2; } /* not <<: y may be negative (UB) */
    for (int i = 0; i < 32; i++) {
        int64_t dx = y >> i, dy = x >> i;
        if (y > 0) {
            x += dx; y -= dy; z += atan_q32[i];
        } else {
            x -= dx; y += dy; z -= atan_q32[i];
        }
    }
    return (q16_t)avb_rshift_round(z, 16);
}

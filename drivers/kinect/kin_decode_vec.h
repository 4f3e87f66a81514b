/* SPDX-License-Identifier: Apache-2.0 */
/* kin_decode_vec.h — the vector kernels of the one-pass decoders (kin_decode.h), written once and
 * compiled once per instruction set: by kin_decode.c with the build's flags (SSE2 on x86-64, NEON on
 * aarch64, whatever -m flags add) and, on x86-64 with GCC, by kin_decode_avx2.c under
 * `#pragma GCC target("avx2")`, which kin_decode.c selects at run time when the CPU has AVX2.
 * Internal to drivers/kinect. Include core/simd.h only through this header, after any target
 * pragma. Pure functions, no allocation; every kernel gives exactly the bytes of its scalar twin.
 *
 *   unpack_row_vec(in, out)    one 880-byte row (80 groups), the count fixed at compile time
 *   unpack_groups_vec(in, out, n)  n >= 1 11-byte groups of 11-bit depth -> 8 n values, reading
 *                              exactly the 11 n input bytes (AVB_SIMD_TBL only); a row is 80 groups
 *   bayer_span_vec(...)        16 Bayer pixels per step from x = 2 while x + 17 <= w, then one
 *                              step at the last even x that fits (overlapping); returns the first
 *                              x not done (AVB_SIMD only)
 * struct kin_vec_ops names one compiled set: NULL members where the set has no vector kernel. */
#ifndef AVB_KIN_DECODE_VEC_H
#define AVB_KIN_DECODE_VEC_H
#include <stdint.h>
#include <string.h>
#include "kinect/kin_decode.h"
#include "kinect/kin_unpack.h"
#include "core/simd.h"

struct kin_vec_ops {
    void (*unpack_row)(const uint8_t *in, uint16_t *out);
    void (*unpack_groups)(const uint8_t *in, uint16_t *out, int n);
    int (*bayer_span)(const uint8_t *up, const uint8_t *cur, const uint8_t *dn, int w, int odd_row,
                      uint8_t *rgb, uint8_t *luma, uint8_t *avg);
    const char *name;
};

/* The AVX2 set (kin_decode_avx2.c): built where GCC targets x86-64 and the build flags do not
 * already select AVX2 (then the build's own set is the AVX2 one). */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(AVB_SIMD_OFF)
#define KIN_VEC_AVX2_TU 1
extern const struct kin_vec_ops kin_vec_avx2;
#else
#define KIN_VEC_AVX2_TU 0
#endif

#define KIN_VEC_GROUPS (KIN_DEPTH_W / 8) /* 11-byte groups per row */

#if AVB_SIMD_TBL
/* Pixel k of a group starts at bit 11k: byte b = 11k / 8, bit offset o = 11k % 8. Its 32-bit lane
 * gets bytes b, b+1, b+2 big-endian (the lane bytes, little-endian, are b+2, b+1, b, zero); times
 * 2^o it has the pixel at bits 13..23, so (lane * 2^o) >> 13 & 0x7FF is the value. Reads 12 bytes
 * (one past the group: the last group is read from the 16 bytes that end with it, or from a
 * 16-byte copy when it is the only one). */
static inline __attribute__((always_inline)) void unpack_groups_body(const uint8_t *in, uint16_t *out, int n)
{
    static const uint8_t idx_lo[16] = { 2, 1, 0, 0x80, 3, 2, 1, 0x80, 4, 3, 2, 0x80, 6, 5, 4, 0x80 };
    static const uint8_t idx_hi[16] = { 7, 6, 5, 0x80, 8, 7, 6, 0x80, 10, 9, 8, 0x80, 11, 10, 9, 0x80 };
    static const uint32_t mul_lo[4] = { 1, 8, 64, 2 }, mul_hi[4] = { 16, 128, 4, 32 };
    const avb_v8 il = avb_ld8(idx_lo), ih = avb_ld8(idx_hi);
    const avb_v32 ml = avb_ld32(mul_lo), mh = avb_ld32(mul_hi);
    int g = 0;
#if AVB_SIMD_W
    /* two groups per step, one per lane: the second group's load ends 27 bytes after the first's
     * start, inside the input while g + 2 < n. (lane * 2^o) >> 13 is lane >> (13 - o) (the
     * product stays below 2^31): one variable shift instead of a multiply and a shift */
    {
        static const uint32_t shr_lo[4] = { 13, 10, 7, 12 }, shr_hi[4] = { 9, 6, 11, 8 };
        const avb_w8 wl = avb_wdup8x16(idx_lo), wh = avb_wdup8x16(idx_hi);
        const avb_w32 wsl = avb_wdup32x4(shr_lo), wsh = avb_wdup32x4(shr_hi);
        for (; g + 2 < n; g += 2, in += 22, out += 16) {
            avb_w8 v = avb_wld8x2(in, in + 11);
            avb_w32 a = avb_wand32(avb_wshrv32(avb_wtbl8(v, wl), wsl), 0x7FF);
            avb_w32 b = avb_wand32(avb_wshrv32(avb_wtbl8(v, wh), wsh), 0x7FF);
            avb_wst16_from32(out, a, b);
        }
    }
#endif
    for (; g < n - 1; g++, in += 11, out += 8) {
        avb_v8 v = avb_ld8(in);
        avb_v32 a = avb_and32(avb_shr32(avb_mul32(avb_as32(avb_tbl8(v, il)), ml), 13), 0x7FF);
        avb_v32 b = avb_and32(avb_shr32(avb_mul32(avb_as32(avb_tbl8(v, ih)), mh), 13), 0x7FF);
        avb_st16_from32(out, a, b);
    }
    /* the last group: the 16 bytes that end with it (the group before is input too), the indices
     * 5 further; a lone group from a 16-byte copy. No read past the input either way. */
    avb_v8 v;
    avb_v8 tl = il, th = ih;
    if (n >= 2) {
        static const uint8_t idx_lo5[16] = { 7, 6, 5, 0x80, 8, 7, 6, 0x80, 9, 8, 7, 0x80, 11, 10, 9, 0x80 };
        /* pixel 7's lane would take byte 16, the one past the group, which its value never uses
         * (the shift drops it): zero instead */
        static const uint8_t idx_hi5[16] = { 12, 11, 10, 0x80, 13, 12, 11, 0x80, 15, 14, 13, 0x80, 0x80, 15, 14, 0x80 };
        v = avb_ld8(in - 5);
        tl = avb_ld8(idx_lo5);
        th = avb_ld8(idx_hi5);
    } else {
        uint8_t tail[16] = { 0 };
        memcpy(tail, in, 11);
        v = avb_ld8(tail);
    }
    avb_v32 a = avb_and32(avb_shr32(avb_mul32(avb_as32(avb_tbl8(v, tl)), ml), 13), 0x7FF);
    avb_v32 b = avb_and32(avb_shr32(avb_mul32(avb_as32(avb_tbl8(v, th)), mh), 13), 0x7FF);
    avb_st16_from32(out, a, b);
}
static void unpack_groups_vec(const uint8_t *in, uint16_t *out, int n) { unpack_groups_body(in, out, n); }
/* a row: the same body with the group count known at compile time */
static void unpack_row_vec(const uint8_t *in, uint16_t *out) { unpack_groups_body(in, out, KIN_VEC_GROUPS); }
#endif

#if AVB_SIMD
/* One step of the demosaic from even x (x >= 2): the same averages for every lane, then the site's
 * colour picked by lane parity. Written once for both vector widths: P is the operations' prefix
 * ("" or w, core/simd.h), T the type letter (v or w); bayer_step takes 16 pixels (x + 17 <= w),
 * bayer_step2 32 (x + 33 <= w; x..x+15 in the low 128-bit lanes, x+16..x+31 in the high ones). */
#define KIN_BAYER_STEP(NAME, P, T)                                                                                    \
    static inline __attribute__((always_inline)) void NAME(const uint8_t *up, const uint8_t *cur, const uint8_t *dn,   \
                                                           int x, int odd_row, avb_##T##8 m, uint8_t *rgb,               \
                                                           uint8_t *luma, uint8_t *avg)                                  \
    {                                                                                                                    \
        avb_##T##8 c = avb_##P##ld8(cur + x);                                                                            \
        avb_##T##8 hs = avb_##P##avgt8(avb_##P##ld8(cur + x - 1), avb_##P##ld8(cur + x + 1));                            \
        avb_##T##8 vs = avb_##P##avgt8(avb_##P##ld8(up + x), avb_##P##ld8(dn + x));                                      \
        avb_##T##8 dl = avb_##P##avgt8(avb_##P##ld8(up + x - 1), avb_##P##ld8(dn + x - 1));                              \
        avb_##T##8 dr = avb_##P##avgt8(avb_##P##ld8(up + x + 1), avb_##P##ld8(dn + x + 1));                              \
        avb_##T##8 ds = avb_##P##avgt8(dl, dr), cross = avb_##P##avgt8(hs, vs);                                          \
        avb_##T##8 r, g, b;                                                                                              \
        if (!odd_row) { r = avb_##P##sel8(m, hs, c); g = avb_##P##sel8(m, c, cross); b = avb_##P##sel8(m, vs, ds); }     \
        else { r = avb_##P##sel8(m, ds, vs); g = avb_##P##sel8(m, cross, c); b = avb_##P##sel8(m, c, hs); }              \
        if (rgb) avb_##P##st3_8(rgb + 3 * x, r, g, b);                                                                   \
        avb_##T##16 rl = avb_##P##lo16(r), rh = avb_##P##hi16(r), gl = avb_##P##lo16(g), gh = avb_##P##hi16(g);          \
        avb_##T##16 bl = avb_##P##lo16(b), bh = avb_##P##hi16(b);                                                        \
        if (luma) {                                                                                                      \
            const avb_##T##16 half = avb_##P##dup16(128);                                                                \
            avb_##T##16 lo = avb_##P##add16(avb_##P##add16(avb_##P##mul16(rl, 77), avb_##P##mul16(gl, 150)),             \
                                            avb_##P##add16(avb_##P##mul16(bl, 29), half));                               \
            avb_##T##16 hi = avb_##P##add16(avb_##P##add16(avb_##P##mul16(rh, 77), avb_##P##mul16(gh, 150)),             \
                                            avb_##P##add16(avb_##P##mul16(bh, 29), half));                               \
            avb_##P##st8(luma + x, avb_##P##pack16(avb_##P##shr16(lo, 8), avb_##P##shr16(hi, 8)));                      \
        }                                                                                                                \
        if (avg) { /* (s * 21846) >> 16 == s / 3 for every s <= 765 */                                                   \
            avb_##T##16 lo = avb_##P##mulhi16(avb_##P##add16(avb_##P##add16(rl, gl), bl), 21846);                        \
            avb_##T##16 hi = avb_##P##mulhi16(avb_##P##add16(avb_##P##add16(rh, gh), bh), 21846);                        \
            avb_##P##st8(avg + x, avb_##P##pack16(lo, hi));                                                              \
        }                                                                                                                \
    }
KIN_BAYER_STEP(bayer_step, , v)
#if AVB_SIMD_W
KIN_BAYER_STEP(bayer_step2, w, w)
#endif

/* The steps from x = 2 (32 pixels at a time where the set has 256-bit vectors), then one more at
 * the last even x with x + 17 <= w, overlapping the step
 * before it (those pixels get the same values again), so at most 2 pixels are left for the scalar
 * border. Returns the first x not done. */
static int bayer_span_vec(const uint8_t *up, const uint8_t *cur, const uint8_t *dn, int w, int odd_row,
                          uint8_t *rgb, uint8_t *luma, uint8_t *avg)
{
    static const uint8_t even_lanes[16] = { 255, 0, 255, 0, 255, 0, 255, 0, 255, 0, 255, 0, 255, 0, 255, 0 };
    const avb_v8 m = avb_ld8(even_lanes);
    const int last = (w - 17) & ~1;
    int x = 2;
#if AVB_SIMD_W
    {
        const avb_w8 wm = avb_wld8x2(even_lanes, even_lanes);
        for (; x + 33 <= w; x += 32) bayer_step2(up, cur, dn, x, odd_row, wm, rgb, luma, avg);
    }
#endif
    for (; x + 17 <= w; x += 16) bayer_step(up, cur, dn, x, odd_row, m, rgb, luma, avg);
    if (last >= 2 && last + 16 > x) {
        bayer_step(up, cur, dn, last, odd_row, m, rgb, luma, avg);
        x = last + 16;
    }
    return x;
}
#endif

/* The set compiled in this translation unit. */
#if AVB_SIMD_TBL
#define KIN_VEC_UNPACK_ROW unpack_row_vec
#define KIN_VEC_UNPACK_GROUPS unpack_groups_vec
#else
#define KIN_VEC_UNPACK_ROW NULL
#define KIN_VEC_UNPACK_GROUPS NULL
#endif
#if AVB_SIMD
#define KIN_VEC_BAYER_SPAN bayer_span_vec
#else
#define KIN_VEC_BAYER_SPAN NULL
#endif
#define KIN_VEC_OPS_HERE { KIN_VEC_UNPACK_ROW, KIN_VEC_UNPACK_GROUPS, KIN_VEC_BAYER_SPAN, AVB_SIMD_NAME }
#endif

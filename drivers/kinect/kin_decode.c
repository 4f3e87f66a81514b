/* SPDX-License-Identifier: Apache-2.0 */
/* kin_decode.c — one-pass depth and Bayer decoders (see kin_decode.h). */
#include "kinect/kin_decode.h"

#include <errno.h>
#include <string.h>

#include "core/log.h"
#include "core/simd.h"
#include "kinect/kin_unpack.h"

#define W KIN_DEPTH_W
#define H KIN_DEPTH_H
#define GROUPS (W / 8) /* 11-byte groups per row */

const char *kin_decode_simd_name(void) { return AVB_SIMD_NAME; }

/* ---- depth ---- */

/* The scalar path is the reference unpacker itself (kin_unpack.h). */
static void unpack_groups_scalar(const uint8_t *in, uint16_t *out, int groups)
{
    kin_unpack11_groups(in, out, (size_t)groups);
}

#if AVB_SIMD_TBL
/* Pixel k of a group starts at bit 11k: byte b = 11k / 8, bit offset o = 11k % 8. Its 32-bit lane
 * gets bytes b, b+1, b+2 big-endian (the lane bytes, little-endian, are b+2, b+1, b, zero); times
 * 2^o it has the pixel at bits 13..23, so (lane * 2^o) >> 13 & 0x7FF is the value. Reads 12 bytes
 * (one past the group: the last group of a row goes through the scalar code). */
static void unpack_row(const uint8_t *in, uint16_t *out)
{
    static const uint8_t idx_lo[16] = { 2, 1, 0, 0x80, 3, 2, 1, 0x80, 4, 3, 2, 0x80, 6, 5, 4, 0x80 };
    static const uint8_t idx_hi[16] = { 7, 6, 5, 0x80, 8, 7, 6, 0x80, 10, 9, 8, 0x80, 11, 10, 9, 0x80 };
    static const uint32_t mul_lo[4] = { 1, 8, 64, 2 }, mul_hi[4] = { 16, 128, 4, 32 };
    const avb_v8 il = avb_ld8(idx_lo), ih = avb_ld8(idx_hi);
    const avb_v32 ml = avb_ld32(mul_lo), mh = avb_ld32(mul_hi);
    int g = 0;
    for (; g < GROUPS - 1; g++, in += 11, out += 8) {
        avb_v8 v = avb_ld8(in);
        avb_v32 a = avb_and32(avb_shr32(avb_mul32(avb_as32(avb_tbl8(v, il)), ml), 13), 0x7FF);
        avb_v32 b = avb_and32(avb_shr32(avb_mul32(avb_as32(avb_tbl8(v, ih)), mh), 13), 0x7FF);
        avb_st16_from32(out, a, b);
    }
    unpack_groups_scalar(in, out, GROUPS - g);
}
#else
static void unpack_row(const uint8_t *in, uint16_t *out) { unpack_groups_scalar(in, out, GROUPS); }
#endif

static int depth_args(const struct kin_reg *r, size_t bytes, const uint16_t *mm, const uint16_t *reg_mm)
{
    if (bytes < (size_t)KIN_DEPTH11_ROW_BYTES * H) {
        LOG_E("kinect", "depth_decode: frame %zu bytes < %u", bytes, KIN_DEPTH11_ROW_BYTES * H);
        return -EINVAL;
    }
    if (!r && (mm || reg_mm)) {
        LOG_E("kinect", "depth_decode: mm or registered output without registration tables");
        return -EINVAL;
    }
    return 0;
}

/* One row of raw values -> mm row and the registered scatter (kin_depth_to_mm / kin_depth_register
 * rules). raw_shift_q8 is KIN_SHIFT_NONE exactly where the reference skips for mm == 0 or >= 10000. */
static inline void depth_row(const struct kin_reg *r, int y, const uint16_t *row, uint16_t *mm, uint16_t *reg_mm)
{
    const uint16_t *tab = r->raw_to_mm;
    if (mm)
        for (int x = 0; x < W; x++) {
            uint16_t v = tab[row[x]];
            mm[x] = v < KIN_MM_MAX ? v : KIN_MM_MAX;
        }
    if (!reg_mm) return;
    const int32_t *xq = r->x_q8 + (size_t)y * W, *rs = r->raw_shift_q8;
    const int16_t *ty = r->y + (size_t)y * W;
    const uint32_t n = W * H, off = r->target_offset;
    uint16_t sink = 0;
    for (int x = 0; x < W; x++) {
        const unsigned v = row[x];
        const uint32_t nx = (uint32_t)((xq[x] + rs[v]) / 256);
        const uint32_t t = (uint32_t)(int32_t)ty[x] * W + nx - off;
        /* branch-free: pixels that do not land write a local sink; "nearest wins" with 0 = empty
         * is min(o - 1, m - 1) + 1 in uint16 arithmetic (0 - 1 wraps to 0xFFFF; m >= 1 here) */
        uint16_t *dst = (nx < W && t < n) ? &reg_mm[t] : &sink;
        const uint16_t o = (uint16_t)(*dst - 1), m = (uint16_t)(tab[v] - 1);
        *dst = (uint16_t)((o < m ? o : m) + 1);
    }
}

static int depth_decode(const struct kin_reg *r, const uint8_t *packed, size_t bytes, const struct kin_frame_info *info,
                        uint16_t *raw, uint16_t *mm, uint16_t *reg_mm, int vec)
{
    int e = depth_args(r, bytes, mm, reg_mm);
    if (e) return e;
    uint16_t row_buf[W];
    const int damaged = info && info->damaged;
    if (reg_mm) memset(reg_mm, 0, sizeof(uint16_t) * W * H);
    for (int y = 0; y < H; y++) {
        uint16_t *row = raw ? raw + (size_t)y * W : row_buf;
        uint16_t *mrow = mm ? mm + (size_t)y * W : NULL;
        if (damaged && kin_row_damaged(info, (unsigned)y)) {
            if (raw) for (int x = 0; x < W; x++) row[x] = KIN_RAW_NONE;
            if (mrow) memset(mrow, 0, sizeof(uint16_t) * W);
            continue; /* raw 2047 maps to 0 mm: nothing to register */
        }
        const uint8_t *in = packed + (size_t)y * KIN_DEPTH11_ROW_BYTES;
        if (vec) unpack_row(in, row);
        else unpack_groups_scalar(in, row, GROUPS);
        if (r) depth_row(r, y, row, mrow, reg_mm);
    }
    return 0;
}

int kin_depth_decode(const struct kin_reg *r, const uint8_t *packed, size_t bytes, const struct kin_frame_info *info,
                     uint16_t *raw, uint16_t *mm, uint16_t *reg_mm)
{
    return depth_decode(r, packed, bytes, info, raw, mm, reg_mm, 1);
}

int kin_depth_decode_scalar(const struct kin_reg *r, const uint8_t *packed, size_t bytes,
                            const struct kin_frame_info *info, uint16_t *raw, uint16_t *mm, uint16_t *reg_mm)
{
    return depth_decode(r, packed, bytes, info, raw, mm, reg_mm, 0);
}

/* ---- Bayer ---- */

static inline unsigned avgt(unsigned a, unsigned b) { return (a + b) >> 1; }

/* Pixel x of row y (cur, up, dn already mirrored), libfreenect's bilinear rules (kin_bayer_to_rgb). */
static inline void bayer_px(const uint8_t *up, const uint8_t *cur, const uint8_t *dn, int x, int w, int odd_row,
                            unsigned *r, unsigned *g, unsigned *b)
{
    int xl = x > 0 ? x - 1 : 1, xr = x < w - 1 ? x + 1 : w - 2;
    unsigned c = cur[x], hs = avgt(cur[xl], cur[xr]), vs = avgt(up[x], dn[x]);
    unsigned ds = avgt(avgt(up[xl], dn[xl]), avgt(up[xr], dn[xr])), cross = avgt(hs, vs);
    if (!odd_row) {
        if (!(x & 1)) { *r = hs; *g = c; *b = vs; }      /* G on an R row */
        else { *r = c; *g = cross; *b = ds; }           /* R */
    } else {
        if (!(x & 1)) { *r = ds; *g = cross; *b = c; }  /* B */
        else { *r = vs; *g = c; *b = hs; }              /* G on a B row */
    }
}

static inline void put_px(int x, unsigned r, unsigned g, unsigned b, uint8_t *rgb, uint8_t *luma, uint8_t *avg)
{
    if (rgb) { rgb[3 * x] = (uint8_t)r; rgb[3 * x + 1] = (uint8_t)g; rgb[3 * x + 2] = (uint8_t)b; }
    if (luma) luma[x] = (uint8_t)((77 * r + 150 * g + 29 * b + 128) >> 8);
    if (avg) avg[x] = (uint8_t)((r + g + b) / 3);
}

static void bayer_span_scalar(const uint8_t *up, const uint8_t *cur, const uint8_t *dn, int x0, int x1, int w,
                              int odd_row, uint8_t *rgb, uint8_t *luma, uint8_t *avg)
{
    for (int x = x0; x < x1; x++) {
        unsigned r, g, b;
        bayer_px(up, cur, dn, x, w, odd_row, &r, &g, &b);
        put_px(x, r, g, b, rgb, luma, avg);
    }
}

#if AVB_SIMD
/* 16 pixels from even x (x >= 2, x + 17 <= w): the same averages for every lane, then the site's
 * colour picked by lane parity. Returns the first x not done. */
static int bayer_span_vec(const uint8_t *up, const uint8_t *cur, const uint8_t *dn, int w, int odd_row,
                          uint8_t *rgb, uint8_t *luma, uint8_t *avg)
{
    static const uint8_t even_lanes[16] = { 255, 0, 255, 0, 255, 0, 255, 0, 255, 0, 255, 0, 255, 0, 255, 0 };
    const avb_v8 m = avb_ld8(even_lanes);
    int x = 2;
    for (; x + 17 <= w; x += 16) {
        avb_v8 c = avb_ld8(cur + x);
        avb_v8 hs = avb_avgt8(avb_ld8(cur + x - 1), avb_ld8(cur + x + 1));
        avb_v8 vs = avb_avgt8(avb_ld8(up + x), avb_ld8(dn + x));
        avb_v8 dl = avb_avgt8(avb_ld8(up + x - 1), avb_ld8(dn + x - 1));
        avb_v8 dr = avb_avgt8(avb_ld8(up + x + 1), avb_ld8(dn + x + 1));
        avb_v8 ds = avb_avgt8(dl, dr), cross = avb_avgt8(hs, vs);
        avb_v8 r, g, b;
        if (!odd_row) { r = avb_sel8(m, hs, c); g = avb_sel8(m, c, cross); b = avb_sel8(m, vs, ds); }
        else { r = avb_sel8(m, ds, vs); g = avb_sel8(m, cross, c); b = avb_sel8(m, c, hs); }
        if (rgb) avb_st3_8(rgb + 3 * x, r, g, b);
        avb_v16 rl = avb_lo16(r), rh = avb_hi16(r), gl = avb_lo16(g), gh = avb_hi16(g);
        avb_v16 bl = avb_lo16(b), bh = avb_hi16(b);
        if (luma) {
            const avb_v16 half = avb_dup16(128);
            avb_v16 lo = avb_add16(avb_add16(avb_mul16(rl, 77), avb_mul16(gl, 150)), avb_add16(avb_mul16(bl, 29), half));
            avb_v16 hi = avb_add16(avb_add16(avb_mul16(rh, 77), avb_mul16(gh, 150)), avb_add16(avb_mul16(bh, 29), half));
            avb_st8(luma + x, avb_pack16(avb_shr16(lo, 8), avb_shr16(hi, 8)));
        }
        if (avg) { /* (s * 21846) >> 16 == s / 3 for every s <= 765 */
            avb_v16 lo = avb_mulhi16(avb_add16(avb_add16(rl, gl), bl), 21846);
            avb_v16 hi = avb_mulhi16(avb_add16(avb_add16(rh, gh), bh), 21846);
            avb_st8(avg + x, avb_pack16(lo, hi));
        }
    }
    return x;
}
#endif

static int bayer_decode(const uint8_t *in, int w, int h, uint8_t *rgb, uint8_t *luma, uint8_t *avg, int vec)
{
    if (w < 2 || h < 2 || (w & 1) || (h & 1)) {
        LOG_E("kinect", "bayer_decode: bad size %dx%d (even, >= 2 needed)", w, h);
        return -EINVAL;
    }
    (void)vec;
    for (int y = 0; y < h; y++) {
        const uint8_t *cur = in + (size_t)y * w;
        const uint8_t *up = in + (size_t)(y > 0 ? y - 1 : 1) * w;
        const uint8_t *dn = in + (size_t)(y < h - 1 ? y + 1 : h - 2) * w;
        uint8_t *orgb = rgb ? rgb + (size_t)y * w * 3 : NULL;
        uint8_t *ol = luma ? luma + (size_t)y * w : NULL, *oa = avg ? avg + (size_t)y * w : NULL;
        int x = 0;
#if AVB_SIMD
        if (vec && w >= 19) {
            bayer_span_scalar(up, cur, dn, 0, 2, w, y & 1, orgb, ol, oa);
            x = bayer_span_vec(up, cur, dn, w, y & 1, orgb, ol, oa);
        }
#endif
        bayer_span_scalar(up, cur, dn, x, w, w, y & 1, orgb, ol, oa);
    }
    return 0;
}

int kin_bayer_decode(const uint8_t *in, int w, int h, uint8_t *rgb, uint8_t *luma, uint8_t *avg)
{
    return bayer_decode(in, w, h, rgb, luma, avg, 1);
}

int kin_bayer_decode_scalar(const uint8_t *in, int w, int h, uint8_t *rgb, uint8_t *luma, uint8_t *avg)
{
    return bayer_decode(in, w, h, rgb, luma, avg, 0);
}

/* SPDX-License-Identifier: Apache-2.0 */
/* kin_decode.c — one-pass depth and Bayer decoders (see kin_decode.h). */
#include "kinect/kin_decode.h"

#include <errno.h>
#include <string.h>

#include "core/log.h"
#include "kinect/kin_decode_vec.h"

#define W KIN_DEPTH_W
#define H KIN_DEPTH_H
#define GROUPS KIN_VEC_GROUPS

/* The kernels compiled with the build's flags, and the one in use (kin_decode_select). */
static const struct kin_vec_ops build_ops = KIN_VEC_OPS_HERE;
static const struct kin_vec_ops *_Atomic chosen;

/* The AVX2 set when the build's own has no byte shuffle and the CPU has AVX2. */
static const struct kin_vec_ops *auto_ops(void)
{
#if KIN_VEC_AVX2_TU && !AVB_SIMD_TBL
    if (__builtin_cpu_supports("avx2")) return &kin_vec_avx2;
#endif
    return &build_ops;
}

static const struct kin_vec_ops *ops(void)
{
    const struct kin_vec_ops *o = chosen;
    return o ? o : auto_ops();
}

const char *kin_decode_simd_name(void) { return ops()->name; }

int kin_decode_select(const char *name)
{
    if (!name || !strcmp(name, "auto")) { chosen = NULL; return 0; }
    if (!strcmp(name, build_ops.name)) { chosen = &build_ops; return 0; }
#if KIN_VEC_AVX2_TU && !AVB_SIMD_TBL
    if (!strcmp(name, kin_vec_avx2.name) && __builtin_cpu_supports("avx2")) { chosen = &kin_vec_avx2; return 0; }
#endif
    return -ENOTSUP;
}

/* ---- depth ---- */

/* The scalar path is the reference unpacker itself (kin_unpack.h). */
static void unpack_groups_scalar(const uint8_t *in, uint16_t *out, int groups)
{
    kin_unpack11_groups(in, out, (size_t)groups);
}

void kin_depth_unpack_groups(const uint8_t *in, uint16_t *out, int groups)
{
    void (*unpack)(const uint8_t *, uint16_t *, int) = ops()->unpack_groups;
    if (groups <= 0) return;
    if (unpack) unpack(in, out, groups);
    else unpack_groups_scalar(in, out, groups);
}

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
    const int32_t *xq = r->x_q8 + (size_t)y * W, *rs = r->raw_shift_q8, *rb = r->row_base + (size_t)y * W;
    const uint32_t n = W * H;
    uint16_t sink = 0;
    for (int x = 0; x < W; x++) {
        const unsigned v = row[x];
        const uint32_t nx = (uint32_t)((xq[x] + rs[v]) / 256);
        const uint32_t t = (uint32_t)rb[x] + nx; /* y * 640 + nx - target_offset */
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
    void (*unpack_row)(const uint8_t *, uint16_t *) = vec ? ops()->unpack_row : NULL;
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
        if (unpack_row) unpack_row(in, row);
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


static int bayer_decode(const uint8_t *in, int w, int h, uint8_t *rgb, uint8_t *luma, uint8_t *avg, int vec)
{
    if (w < 2 || h < 2 || (w & 1) || (h & 1)) {
        LOG_E("kinect", "bayer_decode: bad size %dx%d (even, >= 2 needed)", w, h);
        return -EINVAL;
    }
    int (*span)(const uint8_t *, const uint8_t *, const uint8_t *, int, int, uint8_t *, uint8_t *, uint8_t *) =
        vec && w >= 19 ? ops()->bayer_span : NULL;
    for (int y = 0; y < h; y++) {
        const uint8_t *cur = in + (size_t)y * w;
        const uint8_t *up = in + (size_t)(y > 0 ? y - 1 : 1) * w;
        const uint8_t *dn = in + (size_t)(y < h - 1 ? y + 1 : h - 2) * w;
        uint8_t *orgb = rgb ? rgb + (size_t)y * w * 3 : NULL;
        uint8_t *ol = luma ? luma + (size_t)y * w : NULL, *oa = avg ? avg + (size_t)y * w : NULL;
        int x = 0;
        if (span) {
            bayer_span_scalar(up, cur, dn, 0, 2, w, y & 1, orgb, ol, oa);
            x = span(up, cur, dn, w, y & 1, orgb, ol, oa);
        }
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

/* SPDX-License-Identifier: Apache-2.0 */
/* det_detect.c — the per-frame sweep over the pyramid: budget, depth gating, candidates. */
#include "detect/det_internal.h"
#include "core/log.h"
#include <errno.h>
#include <string.h>

#define MOD "detect"
#define ZBIN_SHIFT 6 /* depth histogram bins of 64 mm */
#define ZBINS 160    /* 160 * 64 mm = 10240 mm > Kinect's 10000 mm clamp */

void det_params_default(struct det_params *p, const struct det_model *m)
{
    memset(p, 0, sizeof *p);
    p->scale_q24 = 18454938; /* 1.1 * 2^24, OpenCV's usual scaleFactor */
    p->min_neighbors = 3;  /* OpenCV's default minNeighbors */
    p->window_budget = 0;
    p->z_min_mm = AVB_DEPTH_MIN_MM; /* the trusted depth range (core/view.h) */
    p->z_max_mm = AVB_DEPTH_MAX_MM;
    p->fx_q4 = 8400;       /* 525 px, the Kinect v1 RGB camera at 640x480 (pose_camera_kinect) */
    /* Detector box width for jaw widths of ~100..220 mm: the alt2 box is 1.19 jaw widths, the
     * LBP box 0.88 (measured on the synthetic scene, docs/detect.md). */
    p->face_min_mm = m && m->lbp ? 90 : 120;
    p->face_max_mm = m && m->lbp ? 200 : 260;
}

/* The depth map as the sweep reads it: registered to the grey image, its stride, the focal length. */
struct det_depth {
    const uint16_t *mm;
    int stride;      /* in uint16 elements */
    uint32_t fx_q4;  /* focal length in px, Q4 */
};

/* Foreground depth per 8x8 block: the nearest reading inside [z_min, z_max], 0 if none. */
static void build_blocks(struct det *d, const struct det_depth *dp, int w, int h,
                         const struct det_params *p)
{
    int bw = (w + DET_BLOCK - 1) / DET_BLOCK, bh = (h + DET_BLOCK - 1) / DET_BLOCK;
    memset(d->zhist, 0, sizeof(uint32_t) * ZBINS);
    for (int by = 0; by < bh; by++)
        for (int bx = 0; bx < bw; bx++) {
            uint16_t best = 0xffff;
            int y1 = by * DET_BLOCK + DET_BLOCK, x1 = bx * DET_BLOCK + DET_BLOCK;
            if (y1 > h) y1 = h;
            if (x1 > w) x1 = w;
            for (int y = by * DET_BLOCK; y < y1; y++) {
                const uint16_t *r = dp->mm + (size_t)y * dp->stride;
                for (int x = bx * DET_BLOCK; x < x1; x++) {
                    uint16_t z = r[x];
                    if (z >= p->z_min_mm && z <= p->z_max_mm && z < best) best = z;
                }
            }
            uint16_t z = best == 0xffff ? 0 : best;
            d->blk[by * bw + bx] = z;
            if (z) d->zhist[z >> ZBIN_SHIFT < ZBINS ? z >> ZBIN_SHIFT : ZBINS - 1]++;
        }
}

/* Depth range [zlo, zhi] mm in which a box of side px is face_min..face_max mm wide. */
static void z_range(const struct det_depth *dp, const struct det_params *p, int side,
                    uint32_t *zlo, uint32_t *zhi)
{
    /* width_mm = side * z / fx  =>  z = width_mm * fx / side; fx_q4 / 16 = fx */
    *zlo = (uint32_t)(((uint64_t)p->face_min_mm * dp->fx_q4 + 16u * (uint32_t)side - 1) / (16u * (uint32_t)side));
    *zhi = (uint32_t)(((uint64_t)p->face_max_mm * dp->fx_q4) / (16u * (uint32_t)side));
}

static int level_has_depth(const struct det *d, uint32_t zlo, uint32_t zhi)
{
    uint32_t b0 = zlo >> ZBIN_SHIFT, b1 = zhi >> ZBIN_SHIFT;
    if (b1 >= ZBINS) b1 = ZBINS - 1;
    for (uint32_t b = b0; b <= b1 && b < ZBINS; b++)
        if (d->zhist[b]) return 1;
    return 0;
}

/* Median of the valid depths on a 7x7 grid over the central half of a box; 0 if none. */
static int box_depth(const struct det_depth *dp, const struct det_params *p, int w, int h,
                     const struct det_box *b)
{
    uint16_t v[49];
    int n = 0;
    for (int j = 0; j < 7; j++)
        for (int i = 0; i < 7; i++) {
            int x = b->x + b->w / 4 + (b->w / 2) * i / 6, y = b->y + b->h / 4 + (b->h / 2) * j / 6;
            if (x < 0 || y < 0 || x >= w || y >= h) continue;
            uint16_t z = dp->mm[(size_t)y * dp->stride + x];
            if (z < p->z_min_mm || z > p->z_max_mm) continue;
            int k = n++;
            while (k > 0 && v[k - 1] > z) { v[k] = v[k - 1]; k--; } /* insertion sort, <= 49 values */
            v[k] = z;
        }
    return n ? v[n / 2] : 0;
}

static uint32_t round_mul_q32(int v, uint64_t f_q32) { return (uint32_t)(((uint64_t)v * f_q32 + (1ull << 31)) >> 32); }

static int detect(struct det *d, const uint8_t *grey, int w, int h, int stride, const struct det_depth *depth,
                  const struct det_params *p, struct det_box *out, int max_out, struct det_stats *stats);

int det_detect(struct det *d, const struct avb_grey *img, const struct avb_depth *depth, const struct det_params *p,
               struct det_box *out, int max_out, struct det_stats *stats)
{
    if (!img || !p) return detect(d, NULL, 0, 0, 0, NULL, p, out, max_out, stats);
    struct det_depth z = { avb_depth_present(depth) ? depth->mm : NULL, depth ? depth->stride : 0, p->fx_q4 };
    if (depth && !avb_depth_present(depth)) depth = NULL;
    return detect(d, img->px, img->w, img->h, img->stride, depth ? &z : NULL, p, out, max_out, stats);
}

static int detect(struct det *d, const uint8_t *grey, int w, int h, int stride, const struct det_depth *depth,
                  const struct det_params *p, struct det_box *out, int max_out, struct det_stats *stats)
{
    struct det_stats st;
    memset(&st, 0, sizeof st);
    if (stats) memset(stats, 0, sizeof *stats);
    if (!d || !grey || !p || (!out && max_out > 0) || w < d->m->win_w || h < d->m->win_h ||
        w > d->max_w || h > d->max_h || stride < w || p->scale_q24 <= (1u << 24) + (1u << 24) / 100 || p->scale_q24 > 4u << 24) {
        LOG_E(MOD, "detect: bad arguments (image %dx%d stride %d, limit %dx%d, scale_q24 %u)", w, h, stride,
              d ? d->max_w : 0, d ? d->max_h : 0, p ? p->scale_q24 : 0);
        return -EINVAL;
    }
    if (depth && (!depth->mm || depth->stride < w || depth->fx_q4 == 0)) {
        LOG_E(MOD, "detect: bad depth map (stride %d, fx_q4 %u)", depth->stride, depth->fx_q4);
        return -EINVAL;
    }
    if (d->sweep_w != w || d->sweep_h != h) { /* a new image size restarts the sweep */
        det_reset_sweep(d);
        d->sweep_w = w;
        d->sweep_h = h;
    }
    const int ww = d->m->win_w, wh = d->m->win_h;
    const int bw = (w + DET_BLOCK - 1) / DET_BLOCK;
    int max_side = p->max_size > 0 ? p->max_size : 1 << 30;
    if (depth) build_blocks(d, depth, w, h, p);
    int done = 0;
    while (!done) {
        uint64_t f = d->factor_q32;
        int side_w = (int)round_mul_q32(ww, f), side_h = (int)round_mul_q32(wh, f);
        if (side_w > max_side || side_h > max_side || side_w > w || side_h > h) { done = 1; break; }
        int lw = (int)((((uint64_t)w << 33) / f + 1) >> 1); /* round(w / factor) */
        int lh = (int)((((uint64_t)h << 33) / f + 1) >> 1);
        int skip = side_w < p->min_size || side_h < p->min_size;
        uint32_t zlo = 0, zhi = 0;
        if (!skip && depth) {
            z_range(depth, p, side_w, &zlo, &zhi);
            if (!level_has_depth(d, zlo, zhi)) { skip = 1; st.scales_gated++; }
        }
        int szw = lw + 1 - ww, szh = lh + 1 - wh; /* OpenCV working size: layer+1 - window */
        if (!skip && szw > 0 && szh > 0) {
            if (d->next_y < 0) d->next_y = 0;
            if (det_build_layer(d, grey, w, h, stride, lw, lh)) return -EINVAL;
            st.scales++;
            const int step = f >= 2ull << 32 ? 1 : 2; /* OpenCV: ystep 1 from factor 2 on */
            for (int y = d->next_y; y < szh; y += step) {
                for (int x = 0; x < szw; x += step) {
                    if (depth) {
                        int cx = (int)(((uint64_t)(2 * x + ww) * f) >> 33);
                        int cy = (int)(((uint64_t)(2 * y + wh) * f) >> 33);
                        uint16_t z = d->blk[(cy / DET_BLOCK) * bw + cx / DET_BLOCK];
                        if (z < zlo || z > zhi || z == 0) { st.windows_gated++; continue; }
                    }
                    st.windows++;
                    int r = det_run_window(d, x, y);
                    if (r > 0) {
                        if (d->n_cand < DET_MAX_CANDIDATES) {
                            struct det_cand *c = &d->cand[d->n_cand++];
                            c->x = (int32_t)round_mul_q32(x, f);
                            c->y = (int32_t)round_mul_q32(y, f);
                            c->w = side_w;
                            c->h = side_h;
                        } else {
                            d->n_dropped++;
                        }
                    } else if (r == 0) {
                        x += step;
                    }
                }
                d->next_y = y + step;
                if (p->window_budget && st.windows >= p->window_budget && d->next_y < szh) goto out_of_budget;
            }
        }
        /* next level */
        d->level++;
        d->factor_q32 = (f >> 24) * p->scale_q24 + (((f & 0xffffff) * p->scale_q24 + (1u << 23)) >> 24); /* f * s, no overflow */
        d->next_y = -1;
        if (p->window_budget && st.windows >= p->window_budget) goto out_of_budget;
    }
    /* Sweep complete: group, depth-check, publish. */
    st.candidates = d->n_cand;
    st.dropped = d->n_dropped;
    if (d->n_dropped) LOG_W(MOD, "detect: %u raw hits dropped (buffer of %d)", d->n_dropped, DET_MAX_CANDIDATES);
    /* Group into our own buffer first, so the depth check cannot be starved by a small max_out. */
    const int raw = p->min_neighbors <= 0; /* OpenCV returns the raw hits ungrouped */
    int ng = raw ? (int)d->n_cand : det_group(d, p->min_neighbors, d->groups, DET_MAX_GROUPS), n = 0;
    for (int i = 0; i < ng && n < max_out; i++) {
        const struct det_cand *c = &d->cand[i];
        struct det_box b = raw ? (struct det_box){ c->x, c->y, c->w, c->h, 1, 0 } : d->groups[i];
        if (depth) {
            int z = box_depth(depth, p, w, h, &b);
            uint64_t width_q4 = (uint64_t)b.w * (uint64_t)z * 16u; /* width_mm * fx_q4 */
            if (z == 0 || width_q4 < (uint64_t)p->face_min_mm * depth->fx_q4 ||
                width_q4 > (uint64_t)p->face_max_mm * depth->fx_q4) {
                st.rejected_depth++;
                continue;
            }
            b.z_mm = z;
        }
        out[n++] = b;
    }
    st.sweep_done = 1;
    det_reset_sweep(d);
    d->sweep_w = w;
    d->sweep_h = h;
    if (stats) *stats = st;
    return n;
out_of_budget:
    st.candidates = d->n_cand;
    st.dropped = d->n_dropped;
    if (stats) *stats = st;
    return 0;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* det_propose.c — head-sized foreground blobs in the registered depth (det_propose.h). */
#pragma GCC optimize("tree-vectorize")
#include "detect/det_propose.h"
#include <errno.h>
#include <string.h>
#include "core/log.h"
#include "detect/detect.h"

#define MOD "detect"
#define PCT_SOLID 60
#define PCT_FREE 60

struct det_prop {
    int max_w, max_h, bw, bh;
    uint16_t *blk;     /* nearest valid reading per block, 0 = none */
    uint8_t *head;     /* 1 = head block, 2 = grouped */
    int32_t *stack;    /* grouping */
    uint16_t *colmin;  /* one block row's column minima */
};

static const struct det_prop_params prop_defaults = {
    .z_min_mm = AVB_DEPTH_MIN_MM, .z_max_mm = AVB_DEPTH_MAX_MM,
    .fx_q4 = 8400,
    .face_mm = 150,
    .near_mm = 120,
    .sep_mm = 250,
};

void det_prop_params_default(struct det_prop_params *p)
{
    *p = prop_defaults;
}

int det_propose_init(struct avb_arena *a, int max_w, int max_h, struct det_prop **out)
{
    *out = NULL;
    if (max_w < DET_BLOCK || max_h < DET_BLOCK || max_w > AVB_DET_MAX_SIDE || max_h > AVB_DET_MAX_SIDE) {
        LOG_E(MOD, "propose: bad limits %dx%d (%d..%d px)", max_w, max_h, DET_BLOCK, AVB_DET_MAX_SIDE);
        return -EINVAL;
    }
    struct det_prop *pp = AVB_ARENA_NEW(a, struct det_prop, 1, "det proposals");
    if (!pp) return -ENOMEM;
    pp->max_w = max_w;
    pp->max_h = max_h;
    pp->bw = (max_w + DET_BLOCK - 1) / DET_BLOCK;
    pp->bh = (max_h + DET_BLOCK - 1) / DET_BLOCK;
    size_t nb = (size_t)pp->bw * (size_t)pp->bh;
    pp->blk = AVB_ARENA_NEW(a, uint16_t, nb, "det proposal blocks");
    pp->head = AVB_ARENA_NEW(a, uint8_t, nb, "det proposal heads");
    pp->stack = AVB_ARENA_NEW(a, int32_t, nb, "det proposal stack");
    pp->colmin = AVB_ARENA_NEW(a, uint16_t, (size_t)max_w, "det proposal columns");
    if (!pp->blk || !pp->head || !pp->stack || !pp->colmin) return -ENOMEM;
    *out = pp;
    return 0;
}

/* Column minima over a block row's 8 image rows (a loop over contiguous pixels the compiler
 * vectorises), then the minimum of each block's 8 columns. */
static void block_minima(struct det_prop *pp, const struct avb_depth *d, const struct det_prop_params *p, int bw, int bh)
{
    const uint16_t zmin = p->z_min_mm, range = (uint16_t)(p->z_max_mm - p->z_min_mm);
    uint16_t *cm = pp->colmin;
    const int w = d->w;
    for (int by = 0; by < bh; by++) {
        uint16_t *row = pp->blk + (size_t)by * (size_t)bw;
        for (int x = 0; x < w; x++) cm[x] = 0xffff;
        int y1 = by * DET_BLOCK + DET_BLOCK < d->h ? by * DET_BLOCK + DET_BLOCK : d->h;
        for (int y = by * DET_BLOCK; y < y1; y++) {
            const uint16_t *r = d->mm + (size_t)y * (size_t)d->stride;
            for (int x = 0; x < w; x++) { /* valid: z_min <= z <= z_max, as one unsigned compare */
                uint16_t z = r[x], v = (uint16_t)(z - zmin) <= range ? z : 0xffff;
                cm[x] = v < cm[x] ? v : cm[x];
            }
        }
        for (int bx = 0; bx < bw; bx++) {
            uint16_t m = 0xffff;
            int x1 = bx * DET_BLOCK + DET_BLOCK < w ? bx * DET_BLOCK + DET_BLOCK : w;
            for (int x = bx * DET_BLOCK; x < x1; x++) m = cm[x] < m ? cm[x] : m;
            row[bx] = m == 0xffff ? 0 : m;
        }
    }
}

/* Face width in blocks at z, Q8: fx * face_mm / z / DET_BLOCK. */
static int32_t face_blocks_q8(const struct det_prop_params *p, uint32_t z)
{
    return (int32_t)(((uint64_t)p->fx_q4 * p->face_mm * 256u / 16u / DET_BLOCK) / z);
}

static int rnd_q8(int64_t v_q8, int num, int den) { return (int)((v_q8 * num / den + 128) >> 8); }

/* Samples of the rectangle [x0, x1] x [y0, y1] (blocks, step s): in-image count and matches. */
struct tally { int n, hit; };

static int far_or_empty(uint16_t v, uint32_t z, const struct det_prop_params *p) { return v == 0 || v > z + p->sep_mm; }

static void count_free(const struct det_prop *pp, int bw, int bh, int x0, int x1, int y0, int y1, int s, uint32_t z,
                       const struct det_prop_params *p, struct tally *t)
{
    for (int y = y0; y <= y1; y += s)
        for (int x = x0; x <= x1; x += s) {
            t->n++;
            if (x < 0 || y < 0 || x >= bw || y >= bh) { t->hit++; continue; } /* outside the image: nothing there */
            t->hit += far_or_empty(pp->blk[(size_t)y * (size_t)bw + (size_t)x], z, p);
        }
}

static int is_head(const struct det_prop *pp, int bw, int bh, int bx, int by, const struct det_prop_params *p)
{
    uint32_t z = pp->blk[(size_t)by * (size_t)bw + (size_t)bx];
    if (!z) return 0;
    int32_t hq = face_blocks_q8(p, z);
    int r = rnd_q8(hq, 3, 10);
    if (r < 1) r = 1;
    const int s = (r + 3) / 4; /* at most 9 samples a side */
    int s0 = rnd_q8(hq, 100, 100), s1 = rnd_q8(hq, 130, 100);
    if (s1 <= s0) s1 = s0 + 1;
    struct tally left = { 0, 0 }, right = { 0, 0 };
    count_free(pp, bw, bh, bx - s1, bx - s0, by, by, 1, z, p, &left);
    if (left.hit * 100 < PCT_FREE * left.n) return 0; /* the cheap tests first: most blocks fail them */
    count_free(pp, bw, bh, bx + s0, bx + s1, by, by, 1, z, p, &right);
    if (right.hit * 100 < PCT_FREE * right.n) return 0;
    struct tally above = { 0, 0 };
    int a0 = rnd_q8(hq, 105, 100), a1 = rnd_q8(hq, 140, 100);
    if (a1 <= a0) a1 = a0 + 1;
    count_free(pp, bw, bh, bx - r, bx + r, by - a1, by - a0, s, z, p, &above);
    if (above.hit * 100 < PCT_FREE * above.n) return 0;
    struct tally solid = { 0, 0 };
    for (int y = by - r; y <= by + r; y += s)
        for (int x = bx - r; x <= bx + r; x += s) {
            if (x < 0 || y < 0 || x >= bw || y >= bh) continue;
            uint16_t v = pp->blk[(size_t)y * (size_t)bw + (size_t)x];
            solid.n++;
            solid.hit += v && (v > z ? v - z : z - v) <= p->near_mm;
        }
    return solid.n > 0 && solid.hit * 100 >= PCT_SOLID * solid.n;
}

int det_propose(struct det_prop *pp, const struct avb_depth *d, const struct det_prop_params *p,
                struct det_proposal *out, int max_out, struct det_prop_stats *stats)
{
    struct det_prop_stats st = { 0, 0 };
    if (stats) *stats = st;
    if (!pp || !p || !avb_depth_present(d) || d->w > pp->max_w || d->h > pp->max_h || d->w < DET_BLOCK ||
        d->h < DET_BLOCK || d->stride < d->w || !p->fx_q4 || !p->face_mm || (max_out > 0 && !out)) {
        LOG_E(MOD, "propose: bad arguments (depth %dx%d, limit %dx%d, fx_q4 %u)", d ? d->w : 0, d ? d->h : 0,
              pp ? pp->max_w : 0, pp ? pp->max_h : 0, p ? p->fx_q4 : 0);
        return -EINVAL;
    }
    const int bw = (d->w + DET_BLOCK - 1) / DET_BLOCK, bh = (d->h + DET_BLOCK - 1) / DET_BLOCK;
    block_minima(pp, d, p, bw, bh);
    for (int by = 0; by < bh; by++)
        for (int bx = 0; bx < bw; bx++) {
            uint8_t h = (uint8_t)is_head(pp, bw, bh, bx, by, p);
            pp->head[(size_t)by * (size_t)bw + (size_t)bx] = h;
            st.head_blocks += h;
        }
    int n = 0;
    for (int i0 = 0; i0 < bw * bh; i0++) {
        if (pp->head[i0] != 1) continue;
        /* one group: 8-connected head blocks on one surface */
        int sp = 0, cnt = 0, top_row = bh;
        int64_t sx = 0, sz = 0;
        pp->stack[sp++] = i0;
        pp->head[i0] = 2;
        while (sp > 0) {
            int i = pp->stack[--sp], x = i % bw, y = i / bw;
            uint16_t z = pp->blk[i];
            cnt++;
            sx += x;
            sz += z;
            if (y < top_row) top_row = y;
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    int xx = x + dx, yy = y + dy;
                    if (xx < 0 || yy < 0 || xx >= bw || yy >= bh) continue;
                    int j = yy * bw + xx;
                    uint16_t zj = pp->blk[j];
                    if (pp->head[j] != 1 || (zj > z ? zj - z : z - zj) > p->near_mm) continue;
                    pp->head[j] = 2;
                    pp->stack[sp++] = j;
                }
        }
        int32_t z = (int32_t)(sz / cnt);
        int32_t hq = face_blocks_q8(p, (uint32_t)z);
        if (cnt < (hq < 3 * 256 ? 1 : 2)) continue;
        st.groups++;
        int cx_blk = (int)((sx + cnt / 2) / cnt);
        /* the head top: up the centre column from the group's top row while the head continues */
        int row = top_row;
        while (row > 0) {
            uint16_t v = pp->blk[(size_t)(row - 1) * (size_t)bw + (size_t)cx_blk];
            if (far_or_empty(v, (uint32_t)z, p)) break;
            row--;
        }
        struct det_proposal pr = { cx_blk * DET_BLOCK + DET_BLOCK / 2, row * DET_BLOCK, z,
                                   (int32_t)(((uint64_t)p->fx_q4 * p->face_mm / 16u + (uint32_t)z / 2) / (uint32_t)z), cnt };
        /* insertion by decreasing face size; the smallest drops out of a full list */
        int k = n < max_out ? n++ : max_out;
        if (k == max_out && (max_out == 0 || out[max_out - 1].face_px >= pr.face_px)) continue;
        if (k == max_out) k = max_out - 1;
        while (k > 0 && out[k - 1].face_px < pr.face_px) { out[k] = out[k - 1]; k--; }
        out[k] = pr;
    }
    if (stats) *stats = st;
    return n;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* det_scan.c — detector init, pyramid layer (bilinear resize + integrals) and the cascade at one
 * window (Haar with variance normalisation, or multi-block LBP), all in integers. */
#include "detect/det_internal.h"
#include "core/fixed.h"
#include "core/log.h"
#include <errno.h>
#include <math.h>
#include <string.h>

#define MOD "detect"
#define RS_BITS 8 /* bilinear weight fraction bits (OpenCV ufixedpoint16 of INTER_LINEAR_EXACT) */

static void rect_ofs(int32_t o[4], int x, int y, int w, int h, int stride)
{
    o[0] = y * stride + x;
    o[1] = y * stride + x + w;
    o[2] = (y + h) * stride + x;
    o[3] = (y + h) * stride + x + w;
}

int det_init(const struct det_model *m, struct avb_arena *a, int max_w, int max_h, struct det **out)
{
    *out = NULL;
    if (!m || max_w < m->win_w || max_h < m->win_h || max_w > AVB_DET_MAX_SIDE || max_h > AVB_DET_MAX_SIDE) {
        LOG_E(MOD, "init: max image %dx%d must be window size..%d", max_w, max_h, AVB_DET_MAX_SIDE);
        return -EINVAL;
    }
    struct det *d = AVB_ARENA_NEW(a, struct det, 1, "det state");
    if (!d) return -ENOMEM;
    d->m = m;
    d->max_w = max_w;
    d->max_h = max_h;
    d->stride = max_w + 1;
    size_t isz = (size_t)d->stride * (size_t)(max_h + 1);
    int bw = (max_w + DET_BLOCK - 1) / DET_BLOCK, bh = (max_h + DET_BLOCK - 1) / DET_BLOCK;
    if (m->lbp) d->lnodes = avb_arena_alloc(a, sizeof(struct det_lbp_node) * m->n_nodes, 64, "det lbp nodes");
    else d->nodes = avb_arena_alloc(a, sizeof(struct det_node) * m->n_nodes, 64, "det opt nodes");
    d->sum = AVB_ARENA_NEW(a, int32_t, isz, "det integral");
    d->sq = AVB_ARENA_NEW(a, uint32_t, isz, "det sq integral");
    d->hrow[0] = AVB_ARENA_NEW(a, int32_t, max_w, "det resize row");
    d->hrow[1] = AVB_ARENA_NEW(a, int32_t, max_w, "det resize row");
    d->xofs = AVB_ARENA_NEW(a, int32_t, max_w, "det resize xofs");
    d->xalpha = AVB_ARENA_NEW(a, int32_t, max_w, "det resize weights");
    d->blk = AVB_ARENA_NEW(a, uint16_t, (size_t)bw * bh, "det depth blocks");
    d->zhist = AVB_ARENA_NEW(a, uint32_t, 160, "det depth histogram");
    d->cand = AVB_ARENA_NEW(a, struct det_cand, DET_MAX_CANDIDATES, "det candidates");
    d->label = AVB_ARENA_NEW(a, int32_t, DET_MAX_CANDIDATES, "det labels");
    d->acc = AVB_ARENA_NEW(a, int64_t, 4 * DET_MAX_CANDIDATES, "det group sums");
    d->count = AVB_ARENA_NEW(a, int32_t, DET_MAX_CANDIDATES, "det group counts");
    d->groups = AVB_ARENA_NEW(a, struct det_box, DET_MAX_GROUPS, "det groups");
    if (!(d->nodes || d->lnodes) || !d->sum || !d->sq || !d->hrow[1] || !d->xalpha || !d->blk || !d->zhist || !d->cand ||
        !d->label || !d->acc || !d->count || !d->groups)
        return -ENOMEM;
    for (uint32_t i = 0; m->lbp && i < m->n_nodes; i++) {
        const struct det_src_node *s = &m->nodes[i];
        const struct det_rect *c = &m->features[s->feature].r[0];
        struct det_lbp_node *n = &d->lnodes[i];
        for (int j = 0; j < 4; j++)
            for (int k = 0; k < 4; k++) n->ofs[4 * j + k] = (c->y + j * c->h) * d->stride + c->x + k * c->w;
        memcpy(n->subset, &m->subsets[(size_t)i * DET_BLOB_LBP_WORDS], sizeof n->subset);
        n->left = (int8_t)s->left;
        n->right = (int8_t)s->right;
    }
    for (uint32_t i = 0; !m->lbp && i < m->n_nodes; i++) {
        const struct det_src_node *s = &m->nodes[i];
        const struct det_feature *f = &m->features[s->feature];
        struct det_node *n = &d->nodes[i];
        for (int r = 0; r < 3; r++) {
            if (r < f->n_rects) {
                rect_ofs(n->ofs[r], f->r[r].x, f->r[r].y, f->r[r].w, f->r[r].h, d->stride);
                n->w[r] = (int16_t)f->r[r].weight;
            }
        }
        n->left = (int8_t)s->left;
        n->right = (int8_t)s->right;
        n->thr_q28 = s->thr_q28;
    }
    rect_ofs(d->nofs, 1, 1, m->win_w - 2, m->win_h - 2, d->stride);
    d->norm_area = (m->win_w - 2) * (m->win_h - 2);
    int all2 = 1;
    for (uint32_t i = 0; i < m->n_trees; i++) all2 &= m->tree_nodes[i] == 2;
    d->run = m->lbp ? det_run_window_lbp : all2 ? det_run_window_haar2 : det_run_window_haar;
    det_reset_sweep(d);
    *out = d;
    return 0;
}

void det_reset_sweep(struct det *d)
{
    d->level = 0;
    d->factor_q32 = 1ull << 32;
    d->next_y = -1;
    d->n_cand = 0;
    d->n_dropped = 0;
    d->sweep_w = d->sweep_h = 0;
}

/* One axis of OpenCV's bit-exact bilinear resize (INTER_LINEAR_EXACT, which CascadeClassifier uses
 * for its pyramid): source position (i + 0.5) * (1 / (dst / src)) - 0.5 in double, weights in Q8
 * with w0 = 256 - w1. Returns the tap's kind: -1 left of the image (use pixel 0 unblended),
 * 1 right of it (use the last pixel), 0 blend ofs and ofs + 1 with w1. The tables are built per
 * level and per frame (O(w + h) doubles); the per-pixel work is integer. */
static int tap(int i, double scale, int src_n, int32_t *ofs, int32_t *w1)
{
    double f = scale * ((double)i + 0.5) - 0.5;
    int s = (int)floor(f);
    *w1 = 0;
    if (s < 0 || src_n <= 1) { *ofs = 0; return -1; }
    if (s >= src_n - 1) { *ofs = src_n - 1; return 1; }
    *ofs = s;
    *w1 = (int32_t)lrint((f - s) * (1 << RS_BITS));
    return 0;
}

/* Horizontal pass of one source row into Q8 values (pixel * 256 at the borders). */
static void hresize_row(const struct det *d, const uint8_t *src, int lw, int32_t *dst)
{
    for (int x = 0; x < lw; x++) {
        int s = d->xofs[x], w1 = d->xalpha[x];
        dst[x] = w1 >= 0 ? src[s] * ((1 << RS_BITS) - w1) + src[s + 1] * w1 : src[s] << RS_BITS;
    }
}

int det_build_layer(struct det *d, const uint8_t *grey, int w, int h, int stride, int lw, int lh)
{
    if (lw > d->max_w || lh > d->max_h || lw < 1 || lh < 1) return -EINVAL;
    const double sx = 1.0 / ((double)lw / w), sy_scale = 1.0 / ((double)lh / h); /* OpenCV: 1 / (dst / src) */
    for (int x = 0; x < lw; x++) {
        int32_t w1;
        int k = tap(x, sx, w, &d->xofs[x], &w1);
        d->xalpha[x] = k ? -1 : w1; /* -1: copy the border pixel */
    }
    int have[2] = { -1, -1 };
    const int S = d->stride;
    memset(d->sum, 0, sizeof(int32_t) * (size_t)(lw + 1));
    memset(d->sq, 0, sizeof(uint32_t) * (size_t)(lw + 1));
    for (int y = 0; y < lh; y++) {
        int32_t sy, b1;
        int kind = tap(y, sy_scale, h, &sy, &b1);
        int sy1 = kind ? sy : sy + 1;
        /* Keep two horizontally resized source rows; reuse them when the next row needs them. */
        int32_t *r0, *r1;
        if (have[0] == sy) r0 = d->hrow[0];
        else if (have[1] == sy) r0 = d->hrow[1];
        else {
            int slot = have[0] == sy1 ? 1 : 0;
            hresize_row(d, grey + (size_t)sy * stride, lw, d->hrow[slot]);
            have[slot] = sy;
            r0 = d->hrow[slot];
        }
        if (have[0] == sy1) r1 = d->hrow[0];
        else if (have[1] == sy1) r1 = d->hrow[1];
        else {
            int slot = r0 == d->hrow[0] ? 1 : 0;
            hresize_row(d, grey + (size_t)sy1 * stride, lw, d->hrow[slot]);
            have[slot] = sy1;
            r1 = d->hrow[slot];
        }
        int32_t *srow = d->sum + (size_t)(y + 1) * S, *sprev = srow - S;
        uint32_t *qrow = d->sq + (size_t)(y + 1) * S, *qprev = qrow - S;
        int32_t rs = 0;
        uint32_t rq = 0;
        srow[0] = 0;
        qrow[0] = 0;
        const int32_t b0 = (1 << RS_BITS) - b1;
        for (int x = 0; x < lw; x++) {
            /* Q8 x Q8 -> Q16, rounded; border rows are the Q8 row rounded */
            int32_t v = kind ? (r0[x] + (1 << (RS_BITS - 1))) >> RS_BITS
                             : (r0[x] * b0 + r1[x] * b1 + (1 << (2 * RS_BITS - 1))) >> (2 * RS_BITS);
            rs += v;
            rq += (uint32_t)(v * v);
            srow[x + 1] = sprev[x + 1] + rs;
            qrow[x + 1] = qprev[x + 1] + rq; /* may wrap: only window differences are used */
        }
    }
    return 0;
}

static inline int32_t rect_sum(const int32_t *p, const int32_t o[4])
{
    return p[o[0]] - p[o[1]] - p[o[2]] + p[o[3]];
}

/* 256 * sqrt(v) to within one unit: a 16-step integer square root, then the fraction from
 * sqrt(r^2 + d) ~ r + d / 2r (error < 0.5 / r, i.e. < 0.01 unit here since r >= 10 * area).
 * Example: v = 10^8 -> r = 10000, d = 0 -> 2560000. */
static uint32_t sqrt_q8_u32(uint32_t v)
{
    uint32_t r = avb_isqrt32(v);
    if (r == 0) return 0;
    uint32_t d = v - r * r; /* 0 .. 2r */
    return (r << 8) + ((d << 7) + r / 2) / r;
}

/* Sum of cell (i, j) of an LBP grid: corners g[j][i], g[j][i+1], g[j+1][i], g[j+1][i+1]. */
#define LBP_CELL(p, o, i, j) ((p)[(o)[4 * (j) + (i)]] - (p)[(o)[4 * (j) + (i) + 1]] - (p)[(o)[4 * (j) + 4 + (i)]] + \
                              (p)[(o)[4 * (j) + 5 + (i)]])

/* The 8-bit multi-block LBP code: each outer cell >= the centre cell sets one bit, clockwise
 * from the top-left cell (128) to the left cell (1), as OpenCV's LBPEvaluator. (Loading the 16
 * corners into a local array first costs 35% more instructions at -O2: left to the compiler.) */
static inline unsigned lbp_code(const int32_t *p, const int32_t *o)
{
    int32_t c = LBP_CELL(p, o, 1, 1);
    return (LBP_CELL(p, o, 0, 0) >= c ? 128u : 0u) | (LBP_CELL(p, o, 1, 0) >= c ? 64u : 0u) |
           (LBP_CELL(p, o, 2, 0) >= c ? 32u : 0u) | (LBP_CELL(p, o, 2, 1) >= c ? 16u : 0u) |
           (LBP_CELL(p, o, 2, 2) >= c ? 8u : 0u) | (LBP_CELL(p, o, 1, 2) >= c ? 4u : 0u) |
           (LBP_CELL(p, o, 0, 2) >= c ? 2u : 0u) | (LBP_CELL(p, o, 0, 1) >= c ? 1u : 0u);
}

/* One LBP node: its child (left when the code's bit is set in the node's subset). */
static inline int lbp_node(const struct det_lbp_node *n, const int32_t *p)
{
    unsigned c = lbp_code(p, n->ofs);
    return (n->subset[c >> 5] >> (c & 31)) & 1u ? n->left : n->right;
}

/* The stage loop of the general LBP and Haar walks, as the body of a window function: each tree is
 * walked from its first node by CHILD (an expression of `nodes` and `idx`: > 0 a node, <= 0 leaf
 * -idx), the stage sums its trees' leaves; returns -si when stage si rejects, 1 when every stage
 * accepts. `nodes` advances over each tree's tree_nodes[t] nodes, the leaves over one more. */
#define DET_CASCADE(m, nodes, CHILD)                                          \
    do {                                                                      \
        const int32_t *leaves = (m)->leaves_q22;                              \
        const uint8_t *tn = (m)->tree_nodes;                                  \
        uint32_t t = 0;                                                       \
        for (uint32_t si = 0; si < (m)->n_stages; si++) {                     \
            const struct det_stage *st = &(m)->stages[si];                    \
            int32_t acc = 0;                                                  \
            for (uint32_t k = 0; k < st->n_trees; k++, t++) {                 \
                int idx = 0;                                                  \
                do idx = (CHILD); while (idx > 0);                            \
                acc += leaves[-idx];                                          \
                (nodes) += tn[t];                                             \
                leaves += tn[t] + 1;                                          \
            }                                                                 \
            if (acc < st->thr_q22) return -(int)si;                           \
        }                                                                     \
        return 1;                                                             \
    } while (0)

/* LBP cascade at one window: no variance normalisation (OpenCV's LBP setWindow accepts every
 * window inside the layer), categorical split: left when the code's bit is set in the subset. */
int det_run_window_lbp(const struct det *d, int x, int y)
{
    const int32_t *p = d->sum + (size_t)y * d->stride + (size_t)x;
    const struct det_lbp_node *nodes = d->lnodes;
    DET_CASCADE(d->m, nodes, lbp_node(nodes + idx, p));
}

/* One Haar node: its child (left when f / nf < threshold, as OpenCV's val < threshold). */
static inline int haar_node(const struct det_node *n, const int32_t *p, int64_t nf_q8)
{
    int32_t f = n->w[0] * rect_sum(p, n->ofs[0]) + n->w[1] * rect_sum(p, n->ofs[1]);
    if (n->w[2]) f += n->w[2] * rect_sum(p, n->ofs[2]);
    return ((int64_t)f * (1ll << 36)) < (int64_t)n->thr_q28 * nf_q8 ? n->left : n->right;
}

/* Window normalisation: nf_q8 = 256 * sqrt(area * sqsum - sum^2), or -1 for a refused window. */
static inline int64_t haar_norm(const struct det *d, const int32_t *p, const uint32_t *q)
{
    int32_t vsum = rect_sum(p, d->nofs);
    uint32_t vsq = q[d->nofs[0]] - q[d->nofs[1]] - q[d->nofs[2]] + q[d->nofs[3]];
    int64_t area = d->norm_area;
    int64_t nf2 = area * (int64_t)vsq - (int64_t)vsum * vsum; /* area^2 * variance */
    if (nf2 <= 100 * area * area) return -1; /* OpenCV: area / sqrt(nf2) < 0.1 required */
    return nf2 < (1ll << 32) ? sqrt_q8_u32((uint32_t)nf2) : avb_isqrt64((uint64_t)nf2 << 16);
}

/* Haar cascades whose trees all have two nodes (alt2): the tree walk unrolled. */
int det_run_window_haar2(const struct det *d, int x, int y)
{
    const struct det_model *m = d->m;
    const size_t base = (size_t)y * d->stride + (size_t)x;
    const int32_t *p = d->sum + base;
    int64_t nf_q8 = haar_norm(d, p, d->sq + base);
    if (nf_q8 < 0) return -1;
    const struct det_node *nodes = d->nodes;
    const int32_t *leaves = m->leaves_q22;
    for (uint32_t si = 0; si < m->n_stages; si++) {
        const struct det_stage *st = &m->stages[si];
        int32_t acc = 0;
        for (uint32_t k = 0; k < st->n_trees; k++, nodes += 2, leaves += 3) {
            int idx = haar_node(nodes, p, nf_q8);
            if (idx > 0) idx = haar_node(nodes + idx, p, nf_q8);
            acc += leaves[-idx];
        }
        if (acc < st->thr_q22) return -(int)si;
    }
    return 1;
}

/* OpenCV runAt semantics: -1 = window refused (flat: stddev <= 10 or zero variance),
 * 0 = rejected by stage 0 (the caller then skips one extra step), -k = rejected by stage k,
 * 1 = accepted by every stage. */
int det_run_window_haar(const struct det *d, int x, int y)
{
    const size_t base = (size_t)y * d->stride + (size_t)x;
    const int32_t *p = d->sum + base;
    /* nf = sqrt(nf2) in Q8: node test f / nf < thr  <=>  f * 2^36 < thr_q28 * nf_q8 */
    int64_t nf_q8 = haar_norm(d, p, d->sq + base);
    if (nf_q8 < 0) return -1;
    const struct det_node *nodes = d->nodes;
    DET_CASCADE(d->m, nodes, haar_node(nodes + idx, p, nf_q8));
}

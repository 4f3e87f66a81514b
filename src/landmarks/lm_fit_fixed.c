/* SPDX-License-Identifier: Apache-2.0 */
/* lm_fit_fixed.c — the product ERT path: integers only, no allocation, fixed work per face.
 *
 * Per cascade c (15 for the dlib model):
 *  1. Similarity from the mean shape to the current one, closed form (centred least squares):
 *     a = sum(fx*x + fy*y) / sum(fx^2 + fy^2), b = sum(fx*y - fy*x) / sum(...), sR = [a -b; b a],
 *     in int64 with the centred mean shape and the shape in Q24: a_q24, b_q24 (2 divisions).
 *  2. Pool pixels: p = box(sR*delta + cur[anchor]) in pixel Q16, rounded like dlib (floor(v + 0.5));
 *     outside the image reads 0. The box map is folded into sR (M = diag(bw, bh) * sR) and into the
 *     68 anchor positions, so each feature costs 4 multiplies and no division.
 *  3. Trees: all leaf indices first, LM_WALK_GROUP (8) trees stepped together level by level so that
 *     their chains of dependent loads overlap (each tree is one 64-byte TREE line holding its 15
 *     nodes and its 16 leaf shifts, prefetched 16 trees ahead: in the loop they are cold); each
 *     tree's selected leaf row prefetched towards L2 the moment its index is known; then the leaves
 *     (int16 at their own Q s_l) are summed into an int32 accumulator at the cascade's Q q_c
 *     (leaf * 2^d_l, d_l = q_c - s_l from the tree line), four rows per pass (lm_rows4: SSE2
 *     pmaddwd / NEON vmlal), with a second prefetch (to L1) a few trees ahead: the leaves are the
 *     only large stream (2 MB per face, 7,500 rows of 272 bytes, 5 cache lines each) and each is
 *     read once. Measured (bench_landmarks, "cold + idle": caches evicted and the thread asleep
 *     30 ms before each fit, as in the loop): the early row prefetch takes ~18% off; a pipelined
 *     variant (walk tree t, add the row of tree t - 12 or t - 64) was 25% slower, prefetching the
 *     next cascade's splits/offsets during the sums 10% slower (both with the one-tree walk).
 *     The grouped walk and the 4-row sum: pass 257 -> 162 us, cold 309 -> 220, idle 590 -> 370
 *     (docs/landmarks.md, "Speed").
 *  4. cur += acc rescaled from Q q_c to Q24 (rounded), saturated at +-32 box units (a diverged
 *     shape only; real faces stay within -0.5..1.5), which bounds every int64 product above.
 * Output: pixel Q24 = (left << 24) + bw * x_q24, then Q8 (>> 16) and the integer view (>> 24), both
 * rounded half up from Q24 (so the integer view is not double-rounded through Q8).
 * Right shifts of negative values are arithmetic (GCC/Clang guarantee it). */
#include "landmarks/lm_internal.h"
#include <string.h>

#define LM_PREFETCH_AHEAD 12   /* trees ahead: 12 x 272-byte leaves in flight (no prefetch: 440-500 us/face,
                                  4: ~300-350, 8-24: ~270 on the 2-core EPYC host) */

#define LM_WALK_GROUP 8        /* trees walked side by side, level by level */
#define LM_TREE_AHEAD 16       /* trees ahead for the tree-line prefetch */

static inline int64_t clamp64(int64_t v, int64_t lim) { return v > lim ? lim : v < -lim ? -lim : v; }

/* Walks the cascade's trees: leaf[t] = the leaf tree t ends in, dsh[t] = its shift d_l. One tree
 * alone is a chain of dependent loads (node word, two pool values, compare: ~6 ns per level);
 * LM_WALK_GROUP trees stepped together level by level overlap their chains (the walk of the 7,500
 * trees of a fit: 175 -> 40 us). */
static void leaves_of_cascade(const struct lm_model *m, int c, const uint8_t *feat, uint8_t *leaf, uint8_t *dsh)
{
    const int depth = m->depth, nodes = m->nodes, P2 = 2 * LM_POINTS, L = m->leaves, T = m->trees;
    const uint32_t *tw = m->tree + (size_t)c * T * L;
    const size_t ntrees = (size_t)m->cascades * T;
    const char *rows = (const char *)(m->leaf_q + (size_t)c * T * L * P2);
    int t = 0;
    for (; t + LM_WALK_GROUP <= T; t += LM_WALK_GROUP) {
        const uint32_t *g = tw + (size_t)t * L;
        /* the tree lines are read once per frame and are cold in the loop (the other stages evict
         * them between frames): the group LM_TREE_AHEAD trees ahead, into the next cascade too */
        for (int k = 0; k < LM_WALK_GROUP; k++)
            if ((size_t)c * T + t + LM_TREE_AHEAD + k < ntrees)
                for (int o = 0; o < L; o += 16)
                    __builtin_prefetch(g + (size_t)(LM_TREE_AHEAD + k) * L + o, 0, 3);
        int idx[LM_WALK_GROUP];
        for (int k = 0; k < LM_WALK_GROUP; k++)
            idx[k] = 0;
        for (int d = 0; d < depth; d++)
            for (int k = 0; k < LM_WALK_GROUP; k++) {
                const uint32_t w = g[k * L + idx[k]];
                idx[k] = 2 * idx[k] + 2 - ((int)feat[LM_NODE_I1(w)] - (int)feat[LM_NODE_I2(w)] > LM_NODE_THR(w));
            }
        for (int k = 0; k < LM_WALK_GROUP; k++) {
            const int l = idx[k] - nodes;
            leaf[t + k] = (uint8_t)l;
            dsh[t + k] = (uint8_t)LM_LEAF_D(g[k * L + l]);
            /* the leaf row this tree selects, towards L2 as soon as its index is known: the walk of
             * the remaining trees hides its DRAM latency, and sum_leaves then finds the 500 rows in
             * flight or arrived instead of fetching them LM_PREFETCH_AHEAD at a time */
            const char *row = rows + ((size_t)(t + k) * L + l) * P2 * 2;
            for (int o = 0; o < P2 * 2; o += 64)
                __builtin_prefetch(row + o, 0, 2);
            __builtin_prefetch(row + P2 * 2 - 1, 0, 2);
        }
    }
    for (; t < T; t++) {                         /* the rest (500 = 62 groups + 4) */
        const uint32_t *g = tw + (size_t)t * L;
        int i = 0;
        for (int d = 0; d < depth; d++) {
            const uint32_t w = g[i];
            i = 2 * i + 2 - ((int)feat[LM_NODE_I1(w)] - (int)feat[LM_NODE_I2(w)] > LM_NODE_THR(w));
        }
        const int l = i - nodes;
        leaf[t] = (uint8_t)l;
        dsh[t] = (uint8_t)LM_LEAF_D(g[l]);
    }
}

/* acc = sum over trees of leaf_q * 2^d_l, four rows per pass over acc (lm_rows4). */
static void sum_leaves(const struct lm_model *m, int c, const uint8_t *leaf, const uint8_t *dsh, int32_t *acc)
{
    const int P2 = 2 * LM_POINTS, L = m->leaves, T = m->trees;
    const int16_t *base = m->leaf_q + (size_t)c * T * L * P2;
    memset(acc, 0, sizeof(int32_t) * P2);
    int t = 0;
    for (; t + 4 <= T; t += 4) {
        for (int k = 0; k < 4 && t + k + LM_PREFETCH_AHEAD < T; k++) {
            const char *pf = (const char *)(base + ((size_t)(t + k + LM_PREFETCH_AHEAD) * L +
                                                    leaf[t + k + LM_PREFETCH_AHEAD]) * P2);
            for (int o = 0; o < P2 * 2; o += 64)
                __builtin_prefetch(pf + o, 0, 0);
            __builtin_prefetch(pf + P2 * 2 - 1, 0, 0);
        }
        const int16_t *const r[4] = {
            base + ((size_t)t * L + leaf[t]) * P2, base + ((size_t)(t + 1) * L + leaf[t + 1]) * P2,
            base + ((size_t)(t + 2) * L + leaf[t + 2]) * P2, base + ((size_t)(t + 3) * L + leaf[t + 3]) * P2 };
        lm_rows4(acc, r, dsh + t, P2);           /* T >= 4 here: its bounds hold (lm_internal.h) */
    }
    for (; t < T; t++) {
        const int16_t *lv = base + ((size_t)t * L + leaf[t]) * P2;
        const int32_t mul = (int32_t)1 << dsh[t];     /* d_l <= q_c, T * 2^15 * 2^d_l < 2^31: checked at load */
        for (int e = 0; e < P2; e++)
            acc[e] += lv[e] * mul;
    }
}

void lm_fixed_shape(const struct lm_model *m, const struct avb_grey *g, const struct lm_box *box, struct lm_shape *out)
{
    const uint8_t *img = g->px;
    const int w = g->w, h = g->h, stride = g->stride;
    const int P = LM_POINTS, P2 = 2 * LM_POINTS;
    int32_t cur[2 * LM_POINTS], acc[2 * LM_POINTS];
    int64_t ax[LM_POINTS], ay[LM_POINTS];
    uint8_t feat[LM_MAX_POOL], leaf[LM_MAX_TREES], dsh[LM_MAX_TREES];
    const int64_t bw = (int64_t)box->right - box->left, bh = (int64_t)box->bottom - box->top;
    const int64_t left_q16 = (int64_t)box->left * 65536, top_q16 = (int64_t)box->top * 65536;
    memcpy(cur, m->mean_q24, sizeof cur);

    for (int c = 0; c < m->cascades; c++) {
        /* 1. similarity. Q48 sums of Q24 * Q24: |from| < 2^26 (|mean| < 2 box, checked at load),
         *    |cur| <= 2^29 (saturated below), 136 terms: < 2^62.1. Then m.. < 2^36, m.. * d < 2^60. */
        int64_t s1 = 0, s2 = 0;
        for (int i = 0; i < P; i++) {
            int64_t fx = m->from_c_q24[2 * i], fy = m->from_c_q24[2 * i + 1];
            int64_t x = cur[2 * i], y = cur[2 * i + 1];
            s1 += fx * x + fy * y;
            s2 += fx * y - fy * x;
        }
        /* |a|, |b| <= 16 (a similarity scale no real face reaches) keeps every product below */
        const int64_t a_q24 = clamp64(s1 / m->d_q24, 1ll << 28), b_q24 = clamp64(s2 / m->d_q24, 1ll << 28);
        /* 2. box map folded in: M in pixel Q16 per box unit, anchors in pixel Q16 */
        const int64_t m00 = (bw * a_q24) >> 8, m01 = -((bw * b_q24) >> 8);
        const int64_t m10 = (bh * b_q24) >> 8, m11 = (bh * a_q24) >> 8;
        for (int j = 0; j < P; j++) {
            ax[j] = left_q16 + ((bw * cur[2 * j]) >> 8);
            ay[j] = top_q16 + ((bh * cur[2 * j + 1]) >> 8);
        }
        const uint8_t *anc = m->anchor + (size_t)c * m->pool;
        const int32_t *dq = m->delta_q24 + (size_t)c * m->pool * 2;
        for (int k = 0; k < m->pool; k++) {
            const int64_t dx = dq[2 * k], dy = dq[2 * k + 1];
            const int j = anc[k];
            const int64_t px = (ax[j] + ((m00 * dx + m01 * dy) >> 24) + 32768) >> 16;
            const int64_t py = (ay[j] + ((m10 * dx + m11 * dy) >> 24) + 32768) >> 16;
            feat[k] = ((uint64_t)px < (uint64_t)w && (uint64_t)py < (uint64_t)h)
                          ? img[(size_t)py * (size_t)stride + (size_t)px] : 0;
        }
        /* 3. trees, 4. update */
        leaves_of_cascade(m, c, feat, leaf, dsh);
        sum_leaves(m, c, leaf, dsh, acc);
        const int sh = m->acc_shift[c];
        if (sh >= LM_SHAPE_Q) {
            const int r = sh - LM_SHAPE_Q;
            const int64_t half = r ? (int64_t)1 << (r - 1) : 0;
            for (int e = 0; e < P2; e++)
                cur[e] = (int32_t)clamp64((int64_t)cur[e] + (((int64_t)acc[e] + half) >> r), 1 << 29);
        } else {
            const int32_t mul = 1 << (LM_SHAPE_Q - sh);
            for (int e = 0; e < P2; e++)
                cur[e] = (int32_t)clamp64((int64_t)cur[e] + (int64_t)acc[e] * mul, 1 << 29);
        }                               /* +-32 box units (2^29 in Q24): only a diverged shape */
    }
    for (int j = 0; j < P; j++) {
        /* pixel Q24 (bw * Q24 box units: < 2^46), then Q8 and the integer view, rounded from Q24 */
        const int64_t x24 = (int64_t)box->left * (1 << 24) + bw * cur[2 * j]; /* left/top may be < 0: multiply */
        const int64_t y24 = (int64_t)box->top * (1 << 24) + bh * cur[2 * j + 1];
        out->q8[j].x = (int32_t)((x24 + 32768) >> 16);
        out->q8[j].y = (int32_t)((y24 + 32768) >> 16);
        out->px[j].x = (int32_t)((x24 + 8388608) >> 24);
        out->px[j].y = (int32_t)((y24 + 8388608) >> 24);
    }
}

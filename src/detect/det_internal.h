/* SPDX-License-Identifier: Apache-2.0 */
/* det_internal.h — structures shared by the detector's files (not part of the contract). */
#ifndef AVB_DET_INTERNAL_H
#define AVB_DET_INTERNAL_H
#include "detect/detect.h"
#include "detect/det_blob.h"

struct det_rect { uint8_t x, y, w, h; int32_t weight; };
struct det_feature { int n_rects; struct det_rect r[3]; };
struct det_stage { int32_t thr_q22; uint32_t n_trees; };
struct det_src_node { int32_t left, right; uint32_t feature; int32_t thr_q28; };

struct det_model {
    int win_w, win_h;
    uint32_t n_stages, n_trees, n_nodes, n_leaves, n_features;
    struct det_stage *stages;
    uint8_t *tree_nodes;      /* nodes per tree */
    struct det_src_node *nodes;
    int32_t *leaves_q22;
    struct det_feature *features;
    int lbp;                  /* LBP features with categorical splits (else Haar, ordered) */
    uint32_t *subsets;        /* LBP: 8 words per node */
};

/* An LBP node: the 4x4 corner grid of its 3x3 cells (row-major) and its 256-bit subset. */
struct det_lbp_node {
    int32_t ofs[16];
    uint32_t subset[8];
    int8_t left, right;
    int8_t pad[30];
};

/* A node with its rectangles resolved to integral-image offsets for one stride: one cache line,
 * laid out in evaluation order (stage, tree, node). */
struct det_node {
    int32_t ofs[3][4];  /* corner offsets: sum = p[o0] - p[o1] - p[o2] + p[o3] */
    int16_t w[3];       /* integer weights, w[2] == 0 for two-rectangle features */
    int8_t left, right; /* > 0: node in the tree, <= 0: leaf -v */
    int32_t thr_q28;
    int32_t pad;
};

struct det_cand { int32_t x, y, w, h; };

#define DET_MAX_GROUPS 256 /* grouped boxes per sweep (the 24-face photo has 23) */

struct det {
    const struct det_model *m;
    int max_w, max_h, stride;   /* integral stride = max_w + 1 */
    struct det_node *nodes;     /* Haar */
    struct det_lbp_node *lnodes; /* LBP */
    int32_t *sum;               /* (max_h+1) x stride */
    uint32_t *sq;               /* (max_h+1) x stride */
    int32_t *hrow[2];           /* horizontal resize rows, Q11 */
    int32_t *xofs, *xalpha;     /* resize column table: source x, Q8 weight of x+1 (-1: border copy) */
    int32_t nofs[4];            /* normalisation rectangle (1,1,W-2,H-2) corners */
    int32_t norm_area;
    /* depth blocks */
    uint16_t *blk;              /* ceil(max_w/8) x ceil(max_h/8) */
    uint32_t *zhist;            /* block count per 64 mm bin */
    /* sweep state */
    int sweep_w, sweep_h;
    int level;                  /* pyramid level index of the next row */
    uint64_t factor_q32;        /* factor of that level, Q32 (1.1^k exact to ~1e-9) */
    int next_y;                 /* next layer row, -1 = level not started */
    struct det_cand *cand;
    uint32_t n_cand, n_dropped;
    /* grouping scratch */
    int32_t *label;
    int64_t *acc;               /* 4 sums per class */
    int32_t *count;
    struct det_box *groups; /* DET_MAX_GROUPS grouped boxes before the depth check */
    int (*run)(const struct det *d, int x, int y); /* Haar or LBP window evaluator */
};

/* det_scan.c */
int det_build_layer(struct det *d, const uint8_t *grey, int w, int h, int stride, int lw, int lh);
int det_run_window_haar(const struct det *d, int x, int y);
int det_run_window_haar2(const struct det *d, int x, int y); /* every tree has 2 nodes */
int det_run_window_lbp(const struct det *d, int x, int y);
/* The cascade at layer window (x, y), through the model's evaluator. */
static inline int det_run_window(const struct det *d, int x, int y) { return d->run(d, x, y); }
/* det_group.c: groups d->cand, writes at most max_out boxes, returns their count. */
int det_group(struct det *d, int min_neighbors, struct det_box *out, int max_out);
#endif

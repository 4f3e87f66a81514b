/* SPDX-License-Identifier: Apache-2.0 */
/* hog_internal.h — structures shared by the HOG detector's files (not part of the contract). */
#ifndef AVB_HOG_INTERNAL_H
#define AVB_HOG_INTERNAL_H
#include "detect/hog.h"
#include "detect/hog_blob.h"

#define HOG_LEN_MAX 130050u /* 2 x 255^2 */

struct hog_term { int plane; const float *col, *row; }; /* value(y, x) = col[y] * row[x] */

struct hog_filter {
    double thresh;
    int n_terms;
    const struct hog_term *terms;   /* ascending plane */
    const int16_t *w_q;             /* rows x cols x HOG_PLANES_PAD, Q(w_frac) */
};

struct hog_model {
    int n_filters, rows, cols, cell, padding, win_w, win_h, pyr_n, min_w, min_h, w_frac;
    uint32_t max_levels;
    double iou_thresh, cov_thresh;
    struct hog_filter f[HOG_MAX_FILTERS];
};

/* One layer's padded feature map: ph x pw cells, the interior at (pad_r, pad_c). */
struct hog_map { int ph, pw, hog_nr, hog_nc; };

struct hog_cand { double conf; float score; int32_t filter, level, r, c; };

struct hog {
    const struct hog_model *m;
    int max_w, max_h, max_up;
    size_t img_bytes, plane_floats, cells;
    uint8_t *up, *lay[2];           /* upsampled image, layer ping-pong */
    float *hist, *norm;             /* (cells_nr+2)(cells_nc+2) x 18, cells_nr x cells_nc */
    float *feat;                    /* 31 planes of plane_floats */
    float *scratch, *sal;           /* separable filtering */
    float *acc;                     /* 3 accumulator rows */
    uint16_t *sqrt_q6;              /* fixed: isqrt(len << 12) for len = gx^2 + gy^2 <= 2 x 255^2 */
    uint8_t *bin_q;                 /* fixed: orientation bin of (gx, gy), [(gy + 255) * 511 + gx + 255] */
    int32_t *hist_q;                /* fixed: as hist, Q14 */
    int64_t *norm_q;                /* fixed: Q28 */
    int64_t *blk_nn;                /* fixed: per 2x2 block of cells, 0.2 x its normaliser, Q14 */
    uint64_t *blk_k;                /* fixed: 0.1 * 2^14 / nn, Q32 */
    int16_t *feat_q;                /* fixed: ph x pw x 32, Q14 */
    int32_t *xl;                    /* fixed resize: source column, Q16 fraction, rounds (1) or truncates (0) */
    uint32_t *xw;
    uint8_t *xr;
    struct hog_cand *cand;
    uint32_t n_cand, n_dropped;
    struct hog_box *kept;
};

/* hog_feat.c */
void hog_resize_float(const struct avb_grey *in, uint8_t *out, int ow, int oh);
void hog_resize_fixed(struct hog *d, const struct avb_grey *in, uint8_t *out, int ow, int oh);
void hog_map_size(const struct hog_model *m, int w, int h, struct hog_map *map);
void hog_fhog_float(struct hog *d, const struct avb_grey *img, const struct hog_map *map);
void hog_fhog_fixed(struct hog *d, const struct avb_grey *img, const struct hog_map *map);
/* The fixed path's orientation bin table (HOG_BIN_TABLE bytes), filled once at init. */
#define HOG_BIN_SIDE 511
#define HOG_BIN_TABLE (HOG_BIN_SIDE * HOG_BIN_SIDE)
void hog_bin_table(uint8_t *tab);
/* hog_scan.c */
void hog_scan_float(struct hog *d, const struct hog_map *map, int level, double adjust, uint32_t *positions);
void hog_scan_fixed(struct hog *d, const struct hog_map *map, int level, double adjust, uint32_t *positions);
#endif

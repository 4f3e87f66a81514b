/* SPDX-License-Identifier: Apache-2.0 */
/* hog.h — dlib's HOG frontal face detector (get_frontal_face_detector: 5 fHOG filters over a
 * pyramid_down<6> image pyramid, greedy non-maximum suppression), our own code, two paths:
 *
 *   float  (HOG_FLOAT): dlib's arithmetic to the bit on the host's float unit — the same
 *          layer pixels (dlib's bilinear resize_image, its SIMD column blocks included), the same
 *          fHOG (dlib's summation orders), the same separable filtering (its three-accumulator
 *          order), the same thresholds, rectangles and NMS: detector(img) gives the same boxes
 *          (tests/detect/test_hog_dlib.cpp; ties in score broken by filter, level, row, column).
 *   fixed  (HOG_FIXED): integer-only per pixel, for the loop. Layers: bilinear blend in
 *          integers (Q16 fractions, Q32 sums) at dlib's source positions (a per-layer column table
 *          made with dlib's float position arithmetic, O(w + h)), so the layers match dlib's to a
 *          few pixels in a million (chained over ~10 levels, anything coarser drifts). Gradient magnitude Q6 (isqrt of (gx^2+gy^2) << 12),
 *          orientation by Q14 direction dot products, cell votes with exact Q4 x Q4 bilinear weights
 *          (cell 8: the fractions are odd sixteenths), histograms Q14 (int32), block energies Q28
 *          (int64), normaliser nn Q14, features Q14 int16 (0.1 -> 1638), 32 per cell (plane 31 0);
 *          filters int16 Q(w_frac) (the blob's, 10 for dlib's model), window scores int32
 *          Q(14 + w_frac) — Q24 for dlib's model: score 1.0 -> 16777216.
 *
 * Model: build/models/face_hog.bin (format detect/hog_blob.h), checked at load (sizes, CRC,
 * counts, every term's plane, finite values) with the field named in the error.
 *
 * Upsampling: upsample 1 first doubles the image with dlib's pyramid_up (pyramid_down<2>:
 * 2w+2 x 2h+1, bilinear) and maps the boxes back with pyramid_down<2>::rect_down, as dlib's Python
 * binding does for detector(img, 1): faces down to ~40 px instead of ~80 px, about 4x the work.
 *
 * Memory: hog_init carves everything from the arena for images up to max_w x max_h (and
 * max_upsample): layer ping-pong buffers, histograms, the padded feature planes (float: 31 planes;
 * fixed: 32 int16 per cell), filter scratch, HOG_MAX_CANDIDATES hits and, for the fixed path, the
 * 511 x 511 orientation bin table (261 KB, filled at init). hog_detect
 * allocates nothing. Work: one whole pyramid per call (no budget); 640x480 numbers in
 * docs/detect.md. Not thread-safe: one struct hog per thread.
 *
 * Boxes are dlib rectangles: inclusive corners (left, top, right, bottom), square for this model
 * (80 px windows: 80, 96, 115, ... px; upsampled 40, 48, ...), possibly partly outside the image. */
#ifndef AVB_HOG_H
#define AVB_HOG_H
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"
#include "core/view.h"

#ifdef __cplusplus
extern "C" {
#endif

#define HOG_MAX_CANDIDATES 8192 /* hits above threshold per call; more are counted in stats.dropped */
#define HOG_MAX_KEPT 256        /* boxes after NMS per call */

enum hog_path { HOG_FLOAT, HOG_FIXED };

struct hog_model;
struct hog;

struct hog_params {
    enum hog_path path;
    int upsample;          /* 0 or 1 (<= the init's max_upsample) */
    double adjust;         /* added to every filter threshold (dlib's adjust_threshold, 0) */
};

struct hog_box {
    int32_t left, top, right, bottom; /* inclusive, image pixels */
    double confidence;                /* score - threshold of its filter (>= adjust) */
    int32_t filter;                   /* 0 front, 1 left, 2 right, 3/4 front rotated */
    int32_t level;                    /* pyramid level it was found on (of the upsampled image) */
};

struct hog_stats {
    uint32_t levels;       /* pyramid levels scanned */
    uint32_t positions;    /* window positions x filters evaluated */
    uint32_t candidates;   /* hits above threshold before NMS */
    uint32_t dropped;      /* hits lost to the full candidate buffer */
};

void hog_params_default(struct hog_params *p); /* fixed path, no upsampling, adjust 0 */

/* Checks and loads a blob held in memory (copied into the arena). name is used in errors.
 * -ENODATA truncated, -EBADMSG CRC, -EINVAL magic/version/counts/values (the field is logged),
 * -ENOTSUP a cell size other than 8 or a pyramid other than pyramid_down<N>, N >= 4, -ENOMEM. */
int hog_model_load(const void *blob, size_t len, const char *name,
                       struct avb_arena *a, struct hog_model **out);
/* Reads the file into the arena, then hog_model_load. -ENOENT etc. from open/read. */
int hog_model_load_file(const char *path, struct avb_arena *a, struct hog_model **out);
int hog_model_filters(const struct hog_model *m);

/* A detector for grey images up to max_w x max_h, upsampled at most max_upsample (0/1) times. */
int hog_init(const struct hog_model *m, struct avb_arena *a, int max_w, int max_h,
                 int max_upsample, struct hog **out);
/* Bytes hog_init will take from the arena for these limits (model not included). */
size_t hog_arena_bytes(const struct hog_model *m, int max_w, int max_h, int max_upsample);

/* Detects faces in img: returns the number of boxes written to out (<= max_out, in decreasing
 * confidence, after NMS), or -EINVAL (bad arguments, image over the init's limits). */
int hog_detect(struct hog *d, const struct avb_grey *img, const struct hog_params *p,
                   struct hog_box *out, int max_out, struct hog_stats *stats);

#ifdef __cplusplus
}
#endif
#endif

/* SPDX-License-Identifier: Apache-2.0 */
/* landmarks.h — the 68-point face landmark stage: dlib's ERT cascade (Kazemi & Sullivan 2014,
 * shape_predictor_68_face_landmarks.dat), converted at build time to build/models/lm68.bin.
 *
 *   size_t need; lm_model_arena_bytes("build/models/lm68.bin", &need);          (init: size the arena)
 *   struct lm_model *m; lm_model_load("build/models/lm68.bin", &arena, &m);      (init only)
 *   struct lm_box box = { .left = 274, .top = 181, .right = 325, .bottom = 233 };  (dlib rectangle)
 *   struct lm_shape s; lm_fit_fixed(m, &grey, &box, &s);   (grey: struct avb_grey; loop: no allocation)
 *   s.q8[36].x == 71040 means x = 277.5 px (71040 / 256); s.px[36].x == 278 (floor(277.5 + 0.5)).
 *
 * Box: dlib's inclusive rectangle as dlib's HOG detector returns it: corners (left, top) and
 * (right, bottom) are both inside, so an XML box "left 274 top 181 width 52 height 53" is
 * right = 325, bottom = 233. The model maps its normalised shape (0,0)-(1,1) onto those two corners
 * (scale right - left = width - 1, separately in x and y). It expects a square box placed like
 * dlib's HOG boxes (chin just below the bottom edge; see docs/landmarks.md for Haar conversions).
 * Image: 8-bit grey, row-major, 1 <= w, h <= 32767, stride >= w. The box may leave the image (pixels
 * outside read 0, as in dlib) but its coordinates must lie within +-32767.
 *
 * lm_fit_fixed: the product path. Integer similarity transforms, int16 leaves with per-leaf scales,
 *   int32 accumulation; fixed work (15 cascades x 500 trees x depth 4 for the dlib model), ~11 KB of
 *   stack, no allocation, no division in the loops, thread-safe on a shared model. Matches dlib's
 *   integer points on 98% of points (mean 0.02 px). Needs only lm68.bin (33.2 MB).
 * lm_fit_float: the reference path, dlib's own float/double arithmetic step by step; reproduces
 *   dlib's integer points exactly (48/48 test faces). Needs lm68_ref.bin (98.8 MB, float section);
 *   returns -ENOTSUP on the compact blob.
 * Output: 68 points in pixel Q8 (q8) plus the integer view (px, dlib's floor(v + 0.5) of the exact
 * value (Q24 / double), not of the Q8 one). Point order: iBUG 300-W (0-16 jaw, 17-26 brows, 27-35 nose, 36-47 eyes,
 * 48-67 mouth; 36 and 45 are the outer eye corners).
 * Every function returns 0 or a negative errno and logs what is wrong (file, field, argument).
 * Loading runs on one thread at init (the CRC table is built on first use); a failed load leaves its
 * arena space used (reset the arena to retry). */
#ifndef AVB_LANDMARKS_H
#define AVB_LANDMARKS_H
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"
#include "core/view.h"

#define LM_POINTS 68          /* iBUG 300-W 68-point markup */

struct lm_box { int32_t left, top, right, bottom; };     /* dlib rectangle, inclusive corners */
struct lm_px_q8 { int32_t x, y; };                      /* pixel Q8: 640 = 2.5 px */
struct lm_ipoint { int32_t x, y; };                     /* integer pixels (dlib::point) */
struct lm_shape {
    struct lm_px_q8 q8[LM_POINTS];
    struct lm_ipoint px[LM_POINTS];
};

struct lm_model;

/* Arena bytes the blob at path needs (from its header, checked): size the arena with it at init. */
int lm_model_arena_bytes(const char *path, size_t *bytes);
/* Reads and checks the blob (magic, version, sizes/truncation, counts, CRC32, index ranges, overflow
 * bounds) into memory carved from arena. Errors: -ENOENT/-EIO (file), -EBADMSG (magic, size, CRC,
 * layout, indices), -EPROTO (version), -ERANGE (counts), -ENOMEM (arena too small). */
int lm_model_load(const char *path, struct avb_arena *arena, struct lm_model **out);
/* 1 if the blob carries the float reference section (lm_fit_float usable), else 0. */
int lm_model_has_float(const struct lm_model *m);

/* -EINVAL on bad arguments (logged). */
int lm_fit_fixed(const struct lm_model *m, const struct avb_grey *img, const struct lm_box *box, struct lm_shape *out);
int lm_fit_float(const struct lm_model *m, const struct avb_grey *img, const struct lm_box *box, struct lm_shape *out);

/* Model facts (tests, logs): points, cascades, trees per cascade, depth, pool size, CRC, bytes. */
struct lm_model_info { int points, cascades, trees, depth, pool; uint32_t crc32; size_t bytes; };
void lm_model_info(const struct lm_model *m, struct lm_model_info *info);
#endif

/* SPDX-License-Identifier: Apache-2.0 */
/* detect.h — fixed-point cascade face detector (OpenCV CascadeClassifier semantics, Haar or LBP)
 * with depth gating.
 *
 * Model: build/models/face_cascade.bin, converted at build time from OpenCV's
 * haarcascade_frontalface_alt2.xml by src/host/tools/cascade_convert (format: detect/det_blob.h), or
 * build/models/face_cascade_lbp.bin from lbpcascade_frontalface_improved.xml (multi-block LBP,
 * categorical splits, no variance normalisation; ~3-4x less work, misses faces below 45 px).
 * Loaded once with a CRC and structural check; every error is logged with the field at fault.
 *
 * Search (what OpenCV's CascadeClassifier::detectMultiScale does, in integers): an image pyramid
 * with factors 1, s, s^2, ... (scale_q24, factors held in Q32); each layer is resized bilinearly
 * (Q8 weights) and turned into an integral image (int32) and a squared integral (uint32, wrap-around is harmless:
 * only differences are used), bit-identical to OpenCV's INTER_LINEAR_EXACT layers; windows step 2
 * layer px below factor 2 and 1 above, and a window rejected by the first stage skips the next
 * one; Haar variance normalisation and the std > 10 test are OpenCV's; raw hits are grouped like
 * groupRectangles(minNeighbors, eps 0.2).
 *
 * Depth gating (optional: a depth view, core/view.h, same size as the image, and the focal
 * length params.fx_q4): a detector box of W px at distance z mm is
 * W * z / fx mm wide. A pyramid level is searched only if some 8x8 depth block holds a
 * foreground depth (z_min..z_max) for which the window would be face_min..face_max mm wide; a
 * window only if the block at its centre does; a grouped box is kept only if the median depth of
 * its central half gives such a width. Without depth every level and window is searched.
 *
 * Bounded work: window_budget caps the windows evaluated per call (checked after each row, so a
 * call may exceed it by one row, at most (max_w / 2) windows). A sweep over the pyramid then spans
 * several calls (each call continues on its own new frame where the last stopped) and the boxes
 * are returned by the call that completes the sweep (stats.sweep_done = 1); other calls return 0.
 * The final depth check of the boxes uses the depth map of that completing call.
 *
 * Memory: det_init carves everything from the arena: two (max_w+1) x (max_h+1) x 4-byte
 * integrals (2.4 MB at 640x480), the per-stride node table (64 B per Haar node, 134 KB for alt2;
 * 128 B per LBP node, 19 KB), the
 * depth block map and DET_MAX_CANDIDATES raw hits. det_detect allocates nothing.
 * Not thread-safe: one struct det per thread.
 *
 * Boxes are OpenCV-style: x, y, w, h in image pixels (w == h for the face cascades).
 * det_box_to_dlib converts one to the square box the dlib 68-point model was trained on. */
#ifndef AVB_DETECT_H
#define AVB_DETECT_H
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"
#include "core/view.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DET_MAX_CANDIDATES 4096 /* raw hits per sweep; more are counted in stats.dropped */
#define DET_BLOCK 8             /* depth block side, px */

struct det_model;
struct det;

struct det_params {
    uint32_t scale_q24;     /* pyramid step, Q24: 1.1 -> 18454938 (OpenCV scaleFactor, 1.01..4) */
    int min_neighbors;      /* OpenCV minNeighbors: a group needs more than this many hits (3) */
    int min_size, max_size; /* detector window side limits, px; 0 = none */
    uint32_t window_budget; /* windows evaluated per call; 0 = a whole sweep per call */
    /* Depth gating, used only when a depth map is given. */
    uint16_t z_min_mm, z_max_mm;       /* foreground: valid readings in this range (400, 4000) */
    uint32_t fx_q4;                    /* focal length in px, Q4: 525 px (Kinect v1 at 640x480) -> 8400 */
    uint16_t face_min_mm, face_max_mm; /* physical width of a detector box: Haar alt2 120..260,
                                          * LBP 90..200 (its box is tighter), see docs/detect.md */
};


struct det_box {
    int32_t x, y, w, h;
    int32_t neighbors; /* raw hits in the group */
    int32_t z_mm;      /* median depth of the box centre, 0 without depth */
};

struct det_stats {
    uint32_t windows;        /* windows evaluated by the cascade in this call */
    uint32_t windows_gated;  /* windows skipped by the depth test in this call */
    uint32_t scales;         /* pyramid levels searched (fully or partly) in this call */
    uint32_t scales_gated;   /* pyramid levels skipped by depth in this call */
    uint32_t candidates;     /* raw hits of the sweep so far */
    uint32_t dropped;        /* raw hits lost to a full candidate buffer in this sweep */
    uint32_t rejected_depth; /* grouped boxes rejected by their depth-implied size */
    int sweep_done;          /* 1 when this call completed a sweep (and returned its boxes) */
};

/* OpenCV's defaults (scale 1.1, minNeighbors 3) and the depth ranges for the cascade of m
 * (NULL: the Haar ranges). */
void det_params_default(struct det_params *p, const struct det_model *m);

/* Checks and loads a blob held in memory (copied into the arena). name is used in errors.
 * -EINVAL: bad magic/version/header/counts/structure, -EBADMSG: CRC mismatch, -ENODATA:
 * truncated, -ENOTSUP: tilted features, -ENOMEM: arena. */
int det_model_load(const void *blob, size_t len, const char *name,
                       struct avb_arena *a, struct det_model **out);
/* Reads the file into the arena, then det_model_load. -ENOENT etc. from open/read. */
int det_model_load_file(const char *path, struct avb_arena *a, struct det_model **out);
void det_model_window(const struct det_model *m, int *win_w, int *win_h);

#define AVB_DET_MAX_SIDE 4096 /* largest image side avb_det_init accepts */
/* Prepares a detector for images up to max_w x max_h (feature offsets for that stride). */
int det_init(const struct det_model *m, struct avb_arena *a,
                 int max_w, int max_h, struct det **out);

/* Runs (part of) a sweep on an 8-bit grey image. depth may be NULL. Returns the number of boxes
 * written to out (<= max_out, in group order), 0 while a budgeted
 * sweep is incomplete, or -EINVAL (bad arguments, image larger than max_w x max_h). */
int det_detect(struct det *d, const struct avb_grey *img, const struct avb_depth *depth, const struct det_params *p,
               struct det_box *out, int max_out, struct det_stats *stats);
/* Drops a partial sweep (e.g. after a scene cut); the next call starts at the first level. */
void det_reset_sweep(struct det *d);

/* Detector box -> the dlib HOG-style square box of the landmark model, for the cascade of m
 * (Haar alt2: left + 0.035 w, top + 0.139 h, side 0.926 w; constants in detect/det_group.c). */
void det_box_to_dlib(const struct det_model *m, const struct det_box *box, struct det_box *dlib);

#ifdef __cplusplus
}
#endif
#endif

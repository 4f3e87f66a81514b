/* SPDX-License-Identifier: Apache-2.0 */
/* det_propose.h — depth proposals for face detection on Kinect frames: head-sized foreground
 * blobs in the registered depth, each with the face size its distance allows, so that a search
 * for new faces scans a few small regions at one or two scales instead of the whole pyramid.
 *
 *   struct det_prop *pp; det_propose_init(&arena, 640, 480, &pp);                    (init)
 *   struct det_prop_params p; det_prop_params_default(&p);
 *   n = det_propose(pp, &depth, &p, props, DET_MAX_PROPOSALS, &st);                  (per frame)
 *   props[k]: head centre column cx, head top row top, distance z_mm, face_px = fx * face_mm / z
 *
 * Method (on the 8x8 block map of the nearest valid reading, DET_BLOCK): a block at depth z is a
 * head block when, with H = fx * face_mm / z / 8 (the face width in blocks at z; 150 mm at 1100 mm
 * is 71.6 px = 8.9 blocks):
 *   solid  at least 60 % of the blocks within 0.3 H of it are within near_mm (120) of z;
 *   above  the band 1.05..1.4 H above it, 0.3 H to either side, is mostly (>= 60 %) farther by
 *          more than sep_mm (250) or without reading (nothing rests on a head);
 *   sides  at 1.0..1.3 H to the left and to the right on its row, mostly farther or empty (a
 *          shoulder has the neck on one side, a wall has more wall).
 * Head blocks are grouped (8-connected, depth within near_mm); a group of at least 2 blocks (1 when
 * H < 3) is one proposal: the mean column of its blocks, the top of the head (the first row above
 * the group's topmost block whose readings at that column are farther by sep_mm or absent) and the
 * mean depth. A torso fails "above" (the neck and head are there), a wall fails "above" and
 * "sides", a raised hand is usually too small for "solid" (or the detector rejects it).
 * Where a face box is expected: centred on cx, its top about 0.3 face widths below `top`
 * (docs/detect.md has the measured offsets).
 *
 * Bounded work: one pass over the depth image (block minima), one over the blocks with fixed-size
 * neighbourhoods (at most 9x9 + 2 bands of a few blocks), one grouping pass (an explicit stack of
 * at most blocks entries). Memory: det_propose_init carves the block maps from the arena
 * (about 5 bytes per block: 24 KB at 640x480); det_propose allocates nothing. Not thread-safe.
 * Errors: -EINVAL (a depth view larger than the init's limits, a zero fx_q4, no depth). */
#ifndef AVB_DET_PROPOSE_H
#define AVB_DET_PROPOSE_H
#include <stdint.h>
#include "core/arena.h"
#include "core/view.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DET_MAX_PROPOSALS 16

struct det_prop;

struct det_prop_params {
    uint16_t z_min_mm, z_max_mm; /* valid readings (400, 4000) */
    uint32_t fx_q4;              /* focal length px Q4: 525 px -> 8400 */
    uint16_t face_mm;            /* face width the sizes assume (150) */
    uint16_t near_mm;            /* same surface: within this depth (120) */
    uint16_t sep_mm;             /* background: farther than this behind the head (250) */
};

struct det_proposal {
    int32_t cx, top;     /* head centre column, head top row (image px) */
    int32_t z_mm;        /* mean depth of the head blocks */
    int32_t face_px;     /* expected face width in px: fx * face_mm / z */
    int32_t blocks;      /* head blocks in the group */
};

struct det_prop_stats {
    uint32_t head_blocks;   /* blocks that passed the three tests */
    uint32_t groups;        /* groups found (before max_out) */
};

void det_prop_params_default(struct det_prop_params *p);
int det_propose_init(struct avb_arena *a, int max_w, int max_h, struct det_prop **out);
/* Proposals in order of decreasing size (nearest first); returns their count (<= max_out). */
int det_propose(struct det_prop *pp, const struct avb_depth *d, const struct det_prop_params *p,
                struct det_proposal *out, int max_out, struct det_prop_stats *stats);

#ifdef __cplusplus
}
#endif
#endif

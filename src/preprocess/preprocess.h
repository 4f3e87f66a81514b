/* SPDX-License-Identifier: Apache-2.0 */
/* preprocess.h — stage 1 of the pipeline: one Kinect frame as the wire delivers it -> the images
 * the face stages read. Depth (11-bit packed) -> millimetres registered onto the colour image (and,
 * when asked for, raw values and unregistered millimetres); Bayer (GRBG) -> the two greys (and,
 * when asked for, RGB).
 *
 * Inputs are the driver's frame (drivers/kinect: packed bytes, mode, damage info) and its
 * registration tables (from the device's own calibration); outputs are plain arrays owned by this
 * stage, carved from the arena at pre_init and overwritten by the next frame of the same stream.
 * Damaged rows (lost packets) arrive zero-filled from the driver; here they become "no reading"
 * (raw 2047, 0 mm) so no later stage mistakes them for a surface at some depth.
 * Work per frame is fixed: one pass over each packed frame (kinect/kin_decode.h: unpack, mm and
 * registration fused; the demosaic writes the greys directly), vectorised where core/simd.h has a
 * vector unit. Only 640x480 depth and Bayer (the modes `avatarbox run` uses); other modes give
 * -ENOTSUP.
 *
 * Outputs (pre_init's `outputs`, PRE_OUT_* bits; the face stages need none of them):
 *   always         depth.reg_mm (with calibration), video.grey, video.grey_avg
 *   PRE_OUT_RAW    depth.raw (`avatarbox dump --depth raw`)
 *   PRE_OUT_MM     depth.mm, the depth camera's own view (`avatarbox dump --depth mm`)
 *   PRE_OUT_RGB    video.rgb on every frame (`avatarbox dump`)
 *   PRE_OUT_RGB_LAZY  the Bayer frame is kept (one 300 KB copy) so pre_video_rgb can demosaic the
 *                  newest frame on demand (the overlay of the last frame: `run --overlay`)
 * A pointer of an output not asked for is NULL. */
#ifndef AVB_PREPROCESS_H
#define AVB_PREPROCESS_H
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"
#include "kinect/kinect.h"
#include "kinect/kin_reg.h"

#define PRE_W 640
#define PRE_H 480

enum { PRE_OUT_RAW = 1, PRE_OUT_MM = 2, PRE_OUT_RGB = 4, PRE_OUT_RGB_LAZY = 8 };

struct pre_depth {
    uint16_t *raw;     /* 640x480 raw 11-bit values, 2047 = no reading (PRE_OUT_RAW, else NULL) */
    uint16_t *mm;      /* depth camera view, mm, 0 = no reading (PRE_OUT_MM with calibration, else NULL) */
    uint16_t *reg_mm;  /* registered onto the RGB image, mm, 0 = nothing maps there (NULL without calibration) */
    uint32_t timestamp;
    uint16_t damaged_rows;
};
struct pre_video {
    uint8_t *grey;     /* 640x480 BT.601 luma (face detection) */
    uint8_t *grey_avg; /* 640x480 (R + G + B) / 3 (landmarks: dlib's grey) */
    uint8_t *rgb;      /* 640x480x3 bilinear demosaic (PRE_OUT_RGB: every frame; _LAZY: by pre_video_rgb) */
    uint32_t timestamp;
    uint16_t damaged_rows;
    /* Rows lost in transfer, widened by one row each side (the demosaic reads its neighbours):
     * bit y = row y of grey and grey_avg is a copy of the nearest good row above (below at the
     * top). All zero for an intact frame; bad_rows_any says whether any bit is set. */
    uint64_t bad_rows[(PRE_H + 63) / 64];
    int bad_rows_any;
};
struct pre_ctx {
    const struct kin_reg *reg;  /* NULL: no mm / registration */
    unsigned outputs;           /* PRE_OUT_* */
    struct pre_depth depth;
    struct pre_video video;
    uint8_t *bayer;             /* PRE_OUT_RGB_LAZY: the newest Bayer frame */
    int have_bayer;             /* p->bayer holds a frame */
    int rgb_fresh;              /* video.rgb holds the newest frame */
};

/* Grey from RGB24 (n pixels): luma, BT.601 (77R + 150G + 29B + 128) >> 8, what the face cascade
 * was trained on and what pre_video.grey holds; and dlib's (R + G + B) / 3 truncated, the grey the
 * 68-point landmark model was trained on (pre_video.grey_avg). */
void pre_rgb_to_luma(const uint8_t *rgb, uint8_t *grey, size_t n);
void pre_rgb_to_avg(const uint8_t *rgb, uint8_t *grey, size_t n);

/* Arena bytes pre_init takes for these outputs (with_reg: calibration present), alignment included. */
size_t pre_arena_bytes(int with_reg, unsigned outputs);
/* reg may be NULL (no calibration: no millimetres). 0 or -ENOMEM. */
int pre_init(struct pre_ctx *p, const struct kin_reg *reg, unsigned outputs, struct avb_arena *a);
/* A depth frame -> p->depth. 0, -ENOTSUP (mode) or -EINVAL (size). */
int pre_depth_frame(struct pre_ctx *p, const struct kin_frame *f);
/* A Bayer frame -> p->video. */
int pre_video_frame(struct pre_ctx *p, const struct kin_frame *f);
/* RGB of the newest video frame: made now from the kept Bayer frame (PRE_OUT_RGB_LAZY) unless it
 * already exists. NULL when neither RGB output was asked for or no frame came yet. */
const uint8_t *pre_video_rgb(struct pre_ctx *p);
#endif

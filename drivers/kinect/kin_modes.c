/* SPDX-License-Identifier: Apache-2.0 */
/* kin_modes.c — the static mode table and start register sequences
 * (docs/reference/kinect-v1-protocol.md#start-and-stop-sequences, #frame-sizes-and-packet-counts). */
#include <string.h>

#include "kinect/kinect.h"

/* Start sequences, reg <- value, in libfreenect's order (its src/cameras.c): one sequence a stream,
 * the modes of a stream differ in format, resolution and rate only. */
#define DEPTH_START(fmt) {                                                                              \
    { KIN_REG_PROJ_CYCLE, KIN_OFF },     /* projector auto-cycle off ("IR-reset" in the kernel driver) */ \
    { KIN_REG_DEPTH_CTL, KIN_DEPTH_CTL_STOP },                                                         \
    { KIN_REG_DEPTH_FMT, fmt },                                                                        \
    { KIN_REG_DEPTH_RES, KIN_RES_640 },                                                                \
    { KIN_REG_DEPTH_FPS, KIN_FPS_30 },                                                                 \
    { KIN_REG_DEPTH_CTL, KIN_DEPTH_CTL_START },                                                        \
    { KIN_REG_DEPTH_MIRROR, KIN_OFF },                                                                 \
}
#define COLOUR_START(fmt, res, fps) {                                                                  \
    { KIN_REG_COLOUR_FMT, fmt },                                                                       \
    { KIN_REG_COLOUR_RES, res },                                                                       \
    { KIN_REG_COLOUR_FPS, fps },                                                                       \
    { KIN_REG_VIDEO_CTL, KIN_VIDEO_CTL_COLOUR },                                                       \
    { KIN_REG_COLOUR_MIRROR, KIN_OFF },                                                                \
}
#define IR_START(res, fps) {                                                                           \
    { KIN_REG_IR_FMT, KIN_IR_FMT_10BIT },                                                              \
    { KIN_REG_IR_RES, res },             /* KIN_RES_640: 640x488 */                                    \
    { KIN_REG_IR_FPS, fps },                                                                           \
    { KIN_REG_PROJ_CYCLE, KIN_OFF },                                                                   \
    { KIN_REG_VIDEO_CTL, KIN_VIDEO_CTL_IR },                                                           \
    { KIN_REG_IR_MIRROR, KIN_OFF },                                                                    \
}
static const struct kin_regval depth11_start[] = DEPTH_START(KIN_DEPTH_FMT_11BIT);
static const struct kin_regval depth10_start[] = DEPTH_START(KIN_DEPTH_FMT_10BIT);
static const struct kin_regval bayer_start[] = COLOUR_START(KIN_COLOUR_FMT_BAYER, KIN_RES_640, KIN_FPS_30);
static const struct kin_regval bayer_hi_start[] = COLOUR_START(KIN_COLOUR_FMT_BAYER, KIN_RES_1280,
                                                               KIN_FPS_15); /* "15" (libfreenect advertises 10 fps) */
static const struct kin_regval uyvy_start[] = COLOUR_START(KIN_COLOUR_FMT_UYVY, KIN_RES_640, KIN_FPS_15);
static const struct kin_regval ir_start[] = IR_START(KIN_RES_640, KIN_FPS_30);
static const struct kin_regval ir_hi_start[] = IR_START(KIN_RES_1280, KIN_FPS_15);
#undef DEPTH_START
#undef COLOUR_START
#undef IR_START
#define N(a) (uint8_t)AVB_COUNTOF(a)
#define FB KIN_FRAME_BYTES
#define DD KIN_DEPTH_PKT_DATA
#define VD KIN_VIDEO_PKT_DATA
/* Frame bytes (w x h x bits / 8), frame bytes per full packet, packed row bytes (w x bits / 8). */
static const struct kin_mode modes[KIN_MODE_COUNT] = {
    [KIN_DEPTH_11BIT] = { KIN_DEPTH_11BIT, "depth11", KIN_STREAM_DEPTH, KIN_EP_DEPTH, 640, 480, 30, FB(640, 480, 11), DD, 640 * 11 / 8, 0, depth11_start, N(depth11_start) },
    [KIN_DEPTH_10BIT] = { KIN_DEPTH_10BIT, "depth10", KIN_STREAM_DEPTH, KIN_EP_DEPTH, 640, 480, 30, FB(640, 480, 10), DD, 640 * 10 / 8, 0, depth10_start, N(depth10_start) },
    [KIN_VIDEO_BAYER] = { KIN_VIDEO_BAYER, "bayer", KIN_STREAM_VIDEO, KIN_EP_VIDEO, 640, 480, 30, FB(640, 480, 8), VD, 640, 0, bayer_start, N(bayer_start) },
    [KIN_VIDEO_IR] = { KIN_VIDEO_IR, "ir", KIN_STREAM_VIDEO, KIN_EP_VIDEO, 640, 488, 30, FB(640, 488, 10), VD, 640 * 10 / 8, 0, ir_start, N(ir_start) },
    [KIN_VIDEO_UYVY] = { KIN_VIDEO_UYVY, "uyvy", KIN_STREAM_VIDEO, KIN_EP_VIDEO, 640, 480, 15, FB(640, 480, 16), VD, 640 * 2, 0, uyvy_start, N(uyvy_start) },
    [KIN_VIDEO_BAYER_HI] = { KIN_VIDEO_BAYER_HI, "bayer_hi", KIN_STREAM_VIDEO, KIN_EP_VIDEO, 1280, 1024, 10, FB(1280, 1024, 8), VD, 1280, 0, bayer_hi_start, N(bayer_hi_start) },
    [KIN_VIDEO_IR_HI] = { KIN_VIDEO_IR_HI, "ir_hi", KIN_STREAM_VIDEO, KIN_EP_VIDEO, 1280, 1024, 10, FB(1280, 1024, 10), VD, 1280 * 10 / 8, 1, ir_hi_start, N(ir_hi_start) },
};
_Static_assert(KIN_FRAME_BYTES(640, 480, 11) == 422400 && KIN_FRAME_BYTES(640, 480, 8) == 307200, "frame sizes");

const struct kin_mode *kin_mode_get(enum kin_mode_id id)
{
    return (id > KIN_MODE_NONE && id < KIN_MODE_COUNT) ? &modes[id] : NULL;
}

const struct kin_mode *kin_mode_by_name(const char *name)
{
    for (int i = 1; i < KIN_MODE_COUNT; i++)
        if (!strcmp(modes[i].name, name)) return &modes[i];
    return NULL;
}


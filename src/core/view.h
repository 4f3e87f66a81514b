/* SPDX-License-Identifier: Apache-2.0 */
/* view.h — borrowed views of the images every stage passes around: 8-bit grey, packed RGB and
 * 16-bit depth in millimetres. A view owns nothing: the pointer stays valid for as long as its
 * owner (a preprocess buffer, a decoded file) says; stages never keep one across frames.
 *
 *   struct avb_grey g = { pre.video.grey, 640, 480, 640 };     (row y starts at g.px + y*g.stride)
 *   struct avb_depth d = { pre.depth.reg_mm, 640, 480, 640 };  (mm; 0 = no reading)
 *
 * Strides are in elements (bytes for grey, uint16 for depth, bytes for RGB: 3*w when packed).
 * A NULL px means "absent" (no depth on RGB-only input); avb_depth_present tells. */
#ifndef AVB_VIEW_H
#define AVB_VIEW_H
#include <stddef.h>
#include <stdint.h>

struct avb_grey { const uint8_t *px; int w, h, stride; };
struct avb_rgb { const uint8_t *px; int w, h, stride; };      /* R,G,B bytes per pixel */
struct avb_depth { const uint16_t *mm; int w, h, stride; };   /* millimetres, 0 = no reading */

/* The depth readings the stages trust by default (mm): the Kinect v1 reports nothing nearer than
 * about 0.5 m, and beyond 4 m a face is < 40 px at 640x480 and the depth is coarse. */
#define AVB_DEPTH_MIN_MM 400
#define AVB_DEPTH_MAX_MM 4000

static inline int avb_depth_present(const struct avb_depth *d) { return d && d->mm; }

/* Depth at (x, y), 0 outside the image or when absent. */
static inline uint16_t avb_depth_at(const struct avb_depth *d, int x, int y)
{
    if (!avb_depth_present(d) || x < 0 || y < 0 || x >= d->w || y >= d->h) return 0;
    return d->mm[(size_t)y * (size_t)d->stride + (size_t)x];
}
#endif

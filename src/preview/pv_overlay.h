/* SPDX-License-Identifier: Apache-2.0 */
/* pv_overlay.h — draws what the face stages found onto a camera image (RGB24): each face's box,
 * its 68 landmarks, its id and its head pose as three axes (x red, y green, z blue, 80 mm long,
 * from the model centroid, projected with the pose camera). For `avatarbox run --overlay FILE`
 * and for looking at results; not in the real-time loop (it runs once, after it). */
#ifndef AVB_PV_OVERLAY_H
#define AVB_PV_OVERLAY_H
#include "faces/faces.h"
#include "preview/pv_raster.h"

void pv_overlay_faces(struct pv_image *im, const struct faces_out *fo, const struct pose_camera *cam);
void pv_draw_line(struct pv_image *im, int x0, int y0, int x1, int y1, uint8_t r, uint8_t g, uint8_t b);
#endif

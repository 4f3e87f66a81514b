/* SPDX-License-Identifier: Apache-2.0 */
/* pv_io.h — image files for the preview and the overlay, plain C (kiosk and host builds).
 *
 * pv_png_write: our own PNG writer (pv_png.c): RGB888, adaptive row filters, one zlib stream of
 * fixed-Huffman deflate with LZ77 matches (checked against OpenCV's decoder in
 * tests/blend/test_pv_png.cpp). A 640x480 camera frame with the overlay: about 0.2 s on a PC and
 * 450-700 KB (libpng at level 9 makes smaller files, slower). It takes two work buffers (1.2 MB
 * and 0.25 MB for 640x480) from the heap for the call (outside the real-time loop) and returns 0,
 * -EINVAL (bad image), -ENOMEM or -EIO, logged with the path.
 * pv_ppm_read: binary PPM (P6, maxval 255) reader for the camera image shown beside the avatar.
 * Video (MJPG/AVI) is host-only: src/host/preview/pv_video.h. */
#ifndef AVB_PV_IO_H
#define AVB_PV_IO_H
#include "core/arena.h"
#include "preview/pv_raster.h"
#ifdef __cplusplus
extern "C" {
#endif

int pv_png_write(const char *path, const struct pv_image *im);

/* Reads a P6 PPM (maxval 255) into arena memory. Errors name the file and the field. */
int pv_ppm_read(const char *path, struct avb_arena *a, struct pv_image *im);

#ifdef __cplusplus
}
#endif
#endif

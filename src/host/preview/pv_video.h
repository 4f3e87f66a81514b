/* SPDX-License-Identifier: Apache-2.0 */
/* pv_video.h — video files of the preview (host-only, OpenCV at the edge, for writing only).
 *
 * cv::VideoWriter with the MJPG fourcc in an .avi container (every OpenCV build has its own MJPEG
 * encoder, no external codec needed). Frames are RGB888 (converted to OpenCV's BGR here), all of the
 * size given at open. Not thread-safe per writer; allocates (outside the loop). */
#ifndef AVB_PV_VIDEO_H
#define AVB_PV_VIDEO_H
#include "preview/pv_raster.h"
#ifdef __cplusplus
extern "C" {
#endif

struct pv_video;
/* Returns NULL (logged) when the writer cannot be opened. */
struct pv_video *pv_video_open(const char *path, double fps, int w, int h);
/* -EINVAL (logged) when the frame is not the size given at open. */
int pv_video_write(struct pv_video *v, const struct pv_image *im);
int pv_video_close(struct pv_video *v);

#ifdef __cplusplus
}
#endif
#endif

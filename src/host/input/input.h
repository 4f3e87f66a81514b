/* SPDX-License-Identifier: Apache-2.0 */
/* input.h — frames from ordinary files and cameras, for people without a Kinect and for tests on
 * real video: `avatarbox run --input FILE_OR_DIR` and `avatarbox faces IMAGE...`.
 *
 * The edge of the system: OpenCV decodes images (any format imread reads), video files (what
 * VideoCapture reads: .avi, .mp4, .wmv, ...), folders of images (sorted by name) and V4L2 webcams
 * (/dev/videoN). Nothing of OpenCV crosses this header: frames come out as plain RGB24 bytes.
 * The loop's images are 640x480: inp_next scales a frame to fit (aspect kept) and centres it on
 * black. inp_open allocates (OpenCV); inp_next writes into the caller's buffer and allocates
 * nothing of ours (OpenCV's decoder may: this is why the real-time loop runs on the Kinect path).
 * Errors: -ENOENT (no such file or folder), -ENODEV (/dev/videoN absent: "no such device"; OpenCV is
 * not asked, so a missing camera never reads as an unsupported format), -EACCES (no permission),
 * -EINVAL (cannot decode: the message names the file), -EIO,
 * -EFBIG (over a limit below: the message names the file, the size and the limit).
 * Limits (checked on the file's own PNG/JPEG/PNM/BMP header before decoding, and on every decoded
 * image): INP_MAX_SIDE pixels per side, INP_MAX_PIXELS pixels, INP_MAX_FILE_BYTES per image file.
 * No OpenCV exception crosses this header (each is caught, logged with the file, and an error
 * returned). A folder skips an image it cannot use (a warning names it) and goes on; a video read
 * that fails before the end (a damaged frame) is skipped with a warning, INP_VIDEO_MAX_BAD failed
 * reads in a row end the video. */
#ifndef AVB_INPUT_H
#define AVB_INPUT_H
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define INP_MAX_SIDE 8192                      /* px per side */
#define INP_MAX_PIXELS (32 * 1024 * 1024)      /* width x height: a 6000x4000 photograph fits */
#define INP_MAX_FILE_BYTES (256ull << 20)      /* bytes of one image file */
#define INP_VIDEO_MAX_BAD 64                   /* failed reads in a row that end a video */

struct inp_source;

/* spec: an image file, a folder of images, a video file, or /dev/videoN. */
int inp_open(const char *spec, int out_w, int out_h, struct inp_source **out);
/* Next frame into rgb (out_w * out_h * 3): 1 = a frame, 0 = end of input, <0 error.
 * *name gets the file name of an image (folder input) or NULL; *fps the source rate (0 unknown). */
int inp_next(struct inp_source *s, uint8_t *rgb, const char **name, double *fps);
/* The time of the frame inp_next returned last, in microseconds from the start of the video: the
 * decoder's timestamp (OpenCV's CAP_PROP_POS_MSEC) when it gives one that increases, otherwise
 * frame index / fps. -1 for images, folders and webcams (no timeline of their own). */
int64_t inp_frame_time_us(const struct inp_source *s);
void inp_close(struct inp_source *s);

/* The OpenCV version the input decodes with ("4.6.0 (plugin ...)", `avatarbox version`): defined by
 * src/host/cvload, from the build, without loading the plugin. */
const char *inp_backend_version(void);

/* One image at its own size: *rgb is malloc'ed (free it). For tools (`avatarbox faces`). */
int inp_load_image(const char *path, uint8_t **rgb, int *w, int *h);

#ifdef __cplusplus
}
#endif
#endif

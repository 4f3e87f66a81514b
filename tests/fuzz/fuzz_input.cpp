/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the image and video input (src/host/input/input.cpp), the edge where files
 * from anywhere reach OpenCV. Input: byte 0 picks the path (bit 0: image, else video; bit 1: the
 * 640x480 loop fit through inp_open/inp_next rather than inp_load_image), the rest is the file.
 * Checked: no exception or crash crosses the C interface; every call returns 0/1 or an -errno the
 * header names; an image that loads is within the header's limits; a video gives at most a few
 * frames here (bounded time per input). OpenCV itself is not instrumented: this exercises our
 * header checks, the limits and the exception wall, and whatever OpenCV does with the bytes. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string>
#include <unistd.h>
extern "C" {
#include "fuzz_common.h"
}
#include "input/input.h"

static std::string dir;
static uint8_t frame[640 * 480 * 3];

static bool known_error(int r) { return r == -ENOENT || r == -EINVAL || r == -EIO || r == -EFBIG || r == -ENOMEM; }

static std::string put(const char *name, const uint8_t *data, size_t size)
{
    std::string p = dir + "/" + name;
    FILE *f = fopen(p.c_str(), "wb");
    if (!f) abort();
    if (size && fwrite(data, 1, size, f) != size) abort();
    fclose(f);
    return p;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (dir.empty()) {
        fz_quiet();
        /* Files only: no GStreamer pipeline parsing or camera-bus probing on every input. */
        setenv("OPENCV_VIDEOIO_PRIORITY_GSTREAMER", "0", 1);
        setenv("OPENCV_VIDEOIO_PRIORITY_FIREWIRE", "0", 1);
        setenv("OPENCV_VIDEOIO_PRIORITY_CV_IMAGES", "0", 1);
        setenv("OPENCV_LOG_LEVEL", "SILENT", 1);
        char t[] = "/tmp/avb-fuzz-input-XXXXXX";
        if (!mkdtemp(t)) abort();
        dir = t;
    }
    if (size < 1) return 0;
    const int image = data[0] & 1, loop = data[0] & 2;
    std::string p = put(image ? "in.png" : "in.avi", data + 1, size - 1);
    if (image && !loop) {
        uint8_t *rgb = NULL;
        int w = 0, h = 0;
        int r = inp_load_image(p.c_str(), &rgb, &w, &h);
        if (r == 0) {
            if (!rgb || w < 1 || h < 1 || w > INP_MAX_SIDE || h > INP_MAX_SIDE || (long long)w * h > INP_MAX_PIXELS) abort();
            free(rgb);
        } else if (!known_error(r) || rgb) abort();
        return 0;
    }
    struct inp_source *s = NULL;
    int r = inp_open(p.c_str(), 640, 480, &s);
    if (r) { if (!known_error(r)) abort(); return 0; }
    for (int i = 0; i < 4; i++) {
        const char *name = NULL;
        double fps = 0;
        r = inp_next(s, frame, &name, &fps);
        if (r == 0) break;
        if (r < 0) { if (!known_error(r)) abort(); break; }
        if (r != 1 || fps < 0) abort();
    }
    inp_close(s);
    return 0;
}

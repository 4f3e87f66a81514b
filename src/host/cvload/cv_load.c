/* SPDX-License-Identifier: Apache-2.0 */
/* cv_load.c — input.h and pv_video.h for build/avatarbox and build/blendtool without linking OpenCV.
 *
 * OpenCV (and the ~240 libraries it pulls in: codecs, GDAL, GStreamer, ...) costs every process
 * that links it about 300 ms of dynamic loading and 50 MB of resident memory before main, even
 * when it decodes nothing: `avatarbox run` on the Kinect path never does. So the OpenCV code
 * (src/host/input/input.cpp, src/host/preview/pv_video.cpp) is built into the plugin
 * build/avatarbox-cv.so, and these functions load it at their first call, then forward to it.
 * Where: $AVATARBOX_CV_LIB, else ../lib/avatarbox/avatarbox-cv.so from the executable (an install),
 * else avatarbox-cv.so beside it (a build folder).
 * The plugin carries its own copy of the log module (linked -Bsymbolic): its threshold is set from
 * ours when it is loaded. Threads: the load runs once (pthread_once); the functions are as
 * thread-safe as the ones they forward to. Errors: the plugin missing or incomplete is logged once
 * with its path and the reason, and every call fails as the header says for an unusable input
 * (-ENOENT; pv_video_open NULL). */
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "core/log.h"
#include "input/input.h"
#include "preview/pv_video.h"

#define CV_LIB_ENV "AVATARBOX_CV_LIB"
#define CV_LIB_NAME "avatarbox-cv.so"

static struct {
    int (*inp_open)(const char *, int, int, struct inp_source **);
    int (*inp_next)(struct inp_source *, uint8_t *, const char **, double *);
    void (*inp_close)(struct inp_source *);
    int64_t (*inp_frame_time_us)(const struct inp_source *);
    int (*inp_load_image)(const char *, uint8_t **, int *, int *);
    struct pv_video *(*pv_video_open)(const char *, double, int, int);
    int (*pv_video_write)(struct pv_video *, const struct pv_image *);
    int (*pv_video_close)(struct pv_video *);
} cv;
static int cv_status = -ENOENT;
static pthread_once_t cv_once = PTHREAD_ONCE_INIT;

/* $AVATARBOX_CV_LIB, else beside the executable (a build folder), else ../lib/avatarbox from it
 * (an install: PREFIX/bin/avatarbox and PREFIX/lib/avatarbox/avatarbox-cv.so). */
static int plugin_path(char *path, size_t len)
{
    const char *env = getenv(CV_LIB_ENV);
    if (env && *env) return snprintf(path, len, "%s", env) < (int)len ? 0 : -ENAMETOOLONG;
    char self[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) return -errno;
    self[n] = 0;
    char *slash = strrchr(self, '/');
    if (slash) *slash = 0;
    const char *dir = slash ? self : ".";
    if (snprintf(path, len, "%s/../lib/avatarbox/%s", dir, CV_LIB_NAME) < (int)len && access(path, R_OK) == 0) return 0;
    return snprintf(path, len, "%s/%s", dir, CV_LIB_NAME) < (int)len ? 0 : -ENAMETOOLONG;
}

static void cv_load(void)
{
    char path[PATH_MAX + 32];
    int r = plugin_path(path, sizeof path);
    if (r) { LOG_E("input", "cannot locate %s: %s (set %s)", CV_LIB_NAME, strerror(-r), CV_LIB_ENV); return; }
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) { LOG_E("input", "%s: cannot load the OpenCV plugin: %s (make builds it)", path, dlerror()); return; }
    struct { const char *name; void **fn; } syms[] = {
        { "inp_open", (void **)&cv.inp_open }, { "inp_next", (void **)&cv.inp_next },
        { "inp_close", (void **)&cv.inp_close }, { "inp_load_image", (void **)&cv.inp_load_image },
        { "inp_frame_time_us", (void **)&cv.inp_frame_time_us },
        { "pv_video_open", (void **)&cv.pv_video_open }, { "pv_video_write", (void **)&cv.pv_video_write },
        { "pv_video_close", (void **)&cv.pv_video_close },
    };
    for (size_t i = 0; i < sizeof syms / sizeof syms[0]; i++)
        if (!(*syms[i].fn = dlsym(h, syms[i].name))) {
            LOG_E("input", "%s: the OpenCV plugin has no %s", path, syms[i].name);
            memset(&cv, 0, sizeof cv);
            dlclose(h);
            return;
        }
    int *threshold = dlsym(h, "avb_log_threshold");
    if (threshold) *threshold = avb_log_threshold;
    LOG_D("input", "OpenCV plugin %s loaded", path);
    cv_status = 0;
}

static int cv_ready(void)
{
    pthread_once(&cv_once, cv_load);
    return cv_status;
}

int inp_open(const char *spec, int out_w, int out_h, struct inp_source **out)
{
    *out = NULL;
    int r = cv_ready();
    return r ? r : cv.inp_open(spec, out_w, out_h, out);
}

int inp_next(struct inp_source *s, uint8_t *rgb, const char **name, double *fps)
{
    int r = cv_ready();
    return r ? r : cv.inp_next(s, rgb, name, fps);
}

void inp_close(struct inp_source *s)
{
    if (s && cv_ready() == 0) cv.inp_close(s);
}

int64_t inp_frame_time_us(const struct inp_source *s)
{
    return s && cv_ready() == 0 ? cv.inp_frame_time_us(s) : -1;
}

int inp_load_image(const char *path, uint8_t **rgb, int *w, int *h)
{
    *rgb = NULL;
    int r = cv_ready();
    return r ? r : cv.inp_load_image(path, rgb, w, h);
}

struct pv_video *pv_video_open(const char *path, double fps, int w, int h)
{
    return cv_ready() ? NULL : cv.pv_video_open(path, fps, w, h);
}

int pv_video_write(struct pv_video *v, const struct pv_image *im)
{
    int r = cv_ready();
    return r ? r : cv.pv_video_write(v, im);
}

int pv_video_close(struct pv_video *v)
{
    int r = cv_ready();
    return r ? r : cv.pv_video_close(v);
}

/* The OpenCV the plugin is built against (pkg-config at build time): no load needed to say it. */
const char *inp_backend_version(void) { return AVB_OPENCV_VERSION " (plugin " CV_LIB_NAME ", loaded at the first decode)"; }

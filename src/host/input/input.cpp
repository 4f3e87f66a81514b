/* SPDX-License-Identifier: Apache-2.0 */
// input.cpp — the OpenCV edge of avatarbox (see input.h).
#include "input/input.h"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <dirent.h>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>
extern "C" {
#include "core/log.h"
}

struct inp_source {
    int w, h;
    std::vector<std::string> files; // folder or single image
    size_t next;
    cv::VideoCapture cap;
    bool video;
    double fps;
    std::string name;
    bool folder;
    bool dev;                          /* a webcam: its frames come at its own pace */
    unsigned frames, damaged, skipped; /* video frames read, damaged reads skipped; folder files skipped */
    int64_t t_us;                      /* the last video frame's time (inp_frame_time_us), -1 none */
};

static bool is_image_name(const std::string &n)
{
    static const char *ext[] = { ".png", ".jpg", ".jpeg", ".bmp", ".ppm", ".pgm", ".tif", ".tiff", ".webp" };
    std::string l = n;
    std::transform(l.begin(), l.end(), l.begin(), ::tolower);
    for (const char *e : ext)
        if (l.size() > strlen(e) && l.compare(l.size() - strlen(e), strlen(e), e) == 0) return true;
    return false;
}

/* ---- size limits, checked on the file's own header before OpenCV decodes anything ---- */

static int too_big(const char *path, long long w, long long h, const char *what)
{
    if (w > 0 && h > 0 && w <= INP_MAX_SIDE && h <= INP_MAX_SIDE && w * h <= INP_MAX_PIXELS) return 0;
    LOG_E("input", "%s: %s says %lldx%lld pixels, outside the limit of %d px per side and %d pixels",
          path, what, w, h, INP_MAX_SIDE, INP_MAX_PIXELS);
    return -EFBIG;
}

static uint32_t be32(const uint8_t *p) { return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3]; }
static int32_t le32s(const uint8_t *p) { return (int32_t)((uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24); }

/* PNM (P1..P6): the width and height tokens after the magic, '#' comments skipped. */
static int pnm_size(const uint8_t *b, size_t n, long long *w, long long *h)
{
    size_t i = 2;
    long long v[2];
    for (int k = 0; k < 2; k++) {
        for (;;) {
            while (i < n && isspace(b[i])) i++;
            if (i < n && b[i] == '#') { while (i < n && b[i] != '\n') i++; continue; }
            break;
        }
        if (i >= n || !isdigit(b[i])) return 0;
        long long x = 0;
        while (i < n && isdigit(b[i])) { if (x < (1ll << 40)) x = x * 10 + (b[i] - '0'); i++; }
        v[k] = x;
    }
    *w = v[0];
    *h = v[1];
    return 1;
}

/* JPEG: the first start-of-frame marker (SOF0..SOF15 but DHT C4, JPG C8, DAC CC) in the bytes read. */
static int jpeg_size(const uint8_t *b, size_t n, long long *w, long long *h)
{
    size_t i = 2;
    while (i + 4 <= n) {
        if (b[i] != 0xFF) return 0;
        uint8_t m = b[i + 1];
        if (m == 0xFF) { i++; continue; }                       /* fill byte */
        if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) { i += 2; continue; } /* no length */
        size_t len = (size_t)b[i + 2] << 8 | b[i + 3];
        if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
            if (i + 9 > n) return 0;
            *h = b[i + 5] << 8 | b[i + 6];
            *w = b[i + 7] << 8 | b[i + 8];
            return 1;
        }
        if (m == 0xDA || len < 2) return 0; /* scan data before any frame header: leave it to the decoder */
        i += 2 + len;
    }
    return 0;
}

/* Refuses, before decoding, a file over INP_MAX_FILE_BYTES or whose PNG/JPEG/PNM/BMP header
 * claims more than the pixel limits. Other formats are checked after decoding (OpenCV's own
 * limit throws, which the callers catch). */
static int check_image_file(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0) { LOG_E("input", "%s: %s", path, strerror(errno)); return -ENOENT; }
    if (S_ISREG(st.st_mode) && (unsigned long long)st.st_size > INP_MAX_FILE_BYTES) {
        LOG_E("input", "%s: %lld bytes, larger than the limit of %llu bytes for an image", path,
              (long long)st.st_size, (unsigned long long)INP_MAX_FILE_BYTES);
        return -EFBIG;
    }
    FILE *f = fopen(path, "rb");
    if (!f) { LOG_E("input", "%s: %s", path, strerror(errno)); return -EIO; }
    std::vector<uint8_t> buf(1 << 18); /* the JPEG header walk covers APP segments up to 256 KiB */
    uint8_t *b = buf.data();
    size_t n = fread(b, 1, buf.size(), f);
    fclose(f);
    long long w = 0, h = 0;
    if (n >= 24 && !memcmp(b, "\x89PNG\r\n\x1a\n", 8) && !memcmp(b + 12, "IHDR", 4))
        return too_big(path, be32(b + 16), be32(b + 20), "the PNG header");
    if (n >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6' && pnm_size(b, n, &w, &h))
        return too_big(path, w, h, "the PNM header");
    if (n >= 4 && b[0] == 0xFF && b[1] == 0xD8 && jpeg_size(b, n, &w, &h))
        return too_big(path, w, h, "the JPEG frame header");
    if (n >= 26 && b[0] == 'B' && b[1] == 'M' && le32s(b + 14) >= 40) {
        long long bh = le32s(b + 22);
        return too_big(path, le32s(b + 18), bh < 0 ? -bh : bh, "the BMP header");
    }
    return 0;
}

/* Decodes one image file, never letting an OpenCV exception out: 0 or -errno, logged with the file. */
static int decode_image(const char *path, cv::Mat &bgr)
{
    int r = check_image_file(path);
    if (r) return r;
    try {
        bgr = cv::imread(path, cv::IMREAD_COLOR);
    } catch (const std::exception &e) {
        LOG_E("input", "%s: cannot decode the image: %s", path, e.what());
        return -EINVAL;
    }
    if (bgr.empty()) { LOG_E("input", "%s: cannot decode the image", path); return -EINVAL; }
    return too_big(path, bgr.cols, bgr.rows, "the decoded image");
}

static void fit_into(const cv::Mat &bgr, int w, int h, uint8_t *rgb)
{
    double s = std::min((double)w / bgr.cols, (double)h / bgr.rows);
    int sw = std::max(1, (int)(bgr.cols * s + 0.5)), sh = std::max(1, (int)(bgr.rows * s + 0.5));
    cv::Mat out(h, w, CV_8UC3, rgb), scaled;
    out.setTo(cv::Scalar(0, 0, 0));
    if (sw == bgr.cols && sh == bgr.rows) scaled = bgr;
    else cv::resize(bgr, scaled, cv::Size(sw, sh), 0, 0, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    cv::Mat roi = out(cv::Rect((w - sw) / 2, (h - sh) / 2, sw, sh));
    cv::cvtColor(scaled, roi, cv::COLOR_BGR2RGB);
}

/* A path that is not there (or not usable) is named as such before OpenCV is asked: OpenCV's own
 * answer to a missing camera or file is a failed open, which reads like an unsupported format.
 * /dev/videoN: -ENODEV "no such device" when absent, -EACCES with the group hint, -ENOTTY when it
 * is not a character device; files and folders: -ENOENT "no such file or folder". */
static int check_exists(const char *spec, bool dev, struct stat *st)
{
    if (stat(spec, st) != 0) {
        int e = errno;
        if (e == ENOENT || e == ENOTDIR) {
            if (dev) {
                LOG_E("input", "%s: no such device (no camera at this path: ls /dev/video* lists the cameras)", spec);
                return -ENODEV;
            }
            LOG_E("input", "%s: no such file or folder", spec);
            return -ENOENT;
        }
        LOG_E("input", "%s: %s", spec, strerror(e));
        return -e;
    }
    if (dev && !S_ISCHR(st->st_mode)) {
        LOG_E("input", "%s: not a video device (not a character device)", spec);
        return -ENOTTY;
    }
    if (access(spec, R_OK) != 0) {
        int e = errno;
        LOG_E("input", "%s: %s%s", spec, strerror(e),
              dev && e == EACCES ? " (the user needs to be in the device's group, usually video)" : "");
        return -e;
    }
    return 0;
}

/* The index N of /dev/videoN for OpenCV's V4L2 backend, or -1 when the name does not end in digits. */
static int video_index(const char *spec)
{
    const char *p = spec + 10;
    if (!*p) return -1;
    for (const char *q = p; *q; q++)
        if (!isdigit((unsigned char)*q)) return -1;
    return std::atoi(p);
}

static int open_source(const char *spec, int out_w, int out_h, struct inp_source **out)
{
    struct stat st;
    bool dev = strncmp(spec, "/dev/video", 10) == 0;
    int r = check_exists(spec, dev, &st);
    if (r) return r;
    inp_source *s = new inp_source();
    s->w = out_w;
    s->h = out_h;
    s->next = 0;
    s->video = false;
    s->fps = 0;
    s->folder = false;
    s->dev = dev;
    s->frames = s->damaged = s->skipped = 0;
    s->t_us = -1;
    if (!dev && S_ISDIR(st.st_mode)) {
        s->folder = true;
        DIR *d = opendir(spec);
        if (!d) { delete s; LOG_E("input", "%s: %s", spec, strerror(errno)); return -EIO; }
        while (struct dirent *e = readdir(d))
            if (is_image_name(e->d_name)) s->files.push_back(std::string(spec) + "/" + e->d_name);
        closedir(d);
        std::sort(s->files.begin(), s->files.end());
        if (s->files.empty()) { LOG_E("input", "%s: no image files in this folder", spec); delete s; return -EINVAL; }
    } else if (!dev && is_image_name(spec)) {
        s->files.push_back(spec);
    } else {
        int index = dev ? video_index(spec) : -1;
        bool ok = dev ? (index >= 0 ? s->cap.open(index, cv::CAP_V4L2) : s->cap.open(spec, cv::CAP_V4L2)) : s->cap.open(spec);
        if (!ok || !s->cap.isOpened()) {
            if (dev) LOG_E("input", "%s: the device is there but does not open as a V4L2 camera (busy, or not a capture device?)", spec);
            else LOG_E("input", "%s: cannot open as a video (format not supported by OpenCV's backends?)", spec);
            delete s;
            return -EINVAL;
        }
        s->video = true;
        s->name = spec;
        s->fps = s->cap.get(cv::CAP_PROP_FPS);
    }
    *out = s;
    return 0;
}

extern "C" int inp_open(const char *spec, int out_w, int out_h, struct inp_source **out)
{
    try {
        return open_source(spec, out_w, out_h, out);
    } catch (const std::exception &e) {
        LOG_E("input", "%s: cannot open: %s", spec, e.what());
        return -EINVAL;
    }
}

/* Reads the next video frame. A read that fails before the end (a damaged frame: the decoder
 * gives up on it, the next one decodes) is skipped with a warning; INP_VIDEO_MAX_BAD failed reads
 * in a row are the end. */
static int next_video_frame(struct inp_source *s, cv::Mat &bgr)
{
    int bad = 0;
    while (!s->cap.read(bgr) || bgr.empty()) {
        if (++bad >= INP_VIDEO_MAX_BAD) {
            if (s->damaged)
                LOG_W("input", "%s: end of video after %u frames, %u damaged frame(s) skipped", s->name.c_str(),
                      s->frames, s->damaged);
            return 0;
        }
    }
    if (bad) {
        s->damaged += (unsigned)bad;
        LOG_W("input", "%s: %d damaged frame(s) could not be decoded after frame %u: skipped", s->name.c_str(),
              bad, s->frames);
    }
    /* the decoder's timestamp of this frame; frame index / fps when it has none or it does not
     * increase (some containers report 0 throughout) */
    double ms = s->cap.get(cv::CAP_PROP_POS_MSEC);
    int64_t by_index = s->fps > 0 ? (int64_t)(s->frames * 1e6 / s->fps + 0.5) : -1;
    int64_t t = ms >= 0 && std::isfinite(ms) ? (int64_t)(ms * 1000 + 0.5) : -1;
    if (t < 0 || (s->frames > 0 && t <= s->t_us)) t = by_index;
    s->t_us = t;
    s->frames++;
    return 1;
}

static int next_frame(struct inp_source *s, uint8_t *rgb, const char **name, double *fps)
{
    cv::Mat bgr;
    if (name) *name = NULL;
    if (fps) *fps = s->fps;
    if (s->video) {
        if (!next_video_frame(s, bgr)) return 0;
    } else {
        for (;;) {
            if (s->next >= s->files.size()) {
                if (s->skipped) LOG_W("input", "%u of %zu images skipped (see above)", s->skipped, s->files.size());
                return 0;
            }
            s->name = s->files[s->next++];
            int r = decode_image(s->name.c_str(), bgr);
            if (!r) break;
            if (!s->folder) return r;
            s->skipped++;
            LOG_W("input", "%s: skipped, going on with the next image", s->name.c_str());
        }
        if (name) *name = s->name.c_str();
    }
    fit_into(bgr, s->w, s->h, rgb);
    return 1;
}

extern "C" int inp_next(struct inp_source *s, uint8_t *rgb, const char **name, double *fps)
{
    try {
        return next_frame(s, rgb, name, fps);
    } catch (const std::exception &e) {
        LOG_E("input", "%s: %s", s->name.c_str(), e.what());
        return -EINVAL;
    }
}

extern "C" int64_t inp_frame_time_us(const struct inp_source *s) { return s->video && !s->dev ? s->t_us : -1; }

extern "C" void inp_close(struct inp_source *s) { delete s; }

extern "C" int inp_load_image(const char *path, uint8_t **rgb, int *w, int *h)
{
    cv::Mat bgr;
    int r = decode_image(path, bgr);
    if (r) return r;
    size_t n = (size_t)bgr.cols * bgr.rows * 3;
    uint8_t *p = (uint8_t *)malloc(n);
    if (!p) { LOG_E("input", "%s: no memory for %dx%d pixels", path, bgr.cols, bgr.rows); return -ENOMEM; }
    try {
        cv::Mat out(bgr.rows, bgr.cols, CV_8UC3, p);
        cv::cvtColor(bgr, out, cv::COLOR_BGR2RGB);
    } catch (const std::exception &e) {
        LOG_E("input", "%s: %s", path, e.what());
        free(p);
        return -EINVAL;
    }
    *rgb = p;
    *w = bgr.cols;
    *h = bgr.rows;
    return 0;
}


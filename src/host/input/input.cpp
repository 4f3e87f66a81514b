/* SPDX-License-Identifier: Apache-2.0 */
// input.cpp — the OpenCV edge of avatarbox (see input.h).
#include "input/input.h"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <string>
#include <sys/stat.h>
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

extern "C" int inp_open(const char *spec, int out_w, int out_h, struct inp_source **out)
{
    struct stat st;
    bool dev = strncmp(spec, "/dev/video", 10) == 0;
    if (!dev && stat(spec, &st) != 0) {
        LOG_E("input", "%s: %s", spec, strerror(errno));
        return -ENOENT;
    }
    inp_source *s = new inp_source();
    s->w = out_w;
    s->h = out_h;
    s->next = 0;
    s->video = false;
    s->fps = 0;
    if (!dev && S_ISDIR(st.st_mode)) {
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
        bool ok = dev ? s->cap.open(std::atoi(spec + 10), cv::CAP_V4L2) : s->cap.open(spec);
        if (!ok || !s->cap.isOpened()) {
            LOG_E("input", "%s: cannot open as a video (format not supported by OpenCV's backends?)", spec);
            delete s;
            return -EINVAL;
        }
        s->video = true;
        s->fps = s->cap.get(cv::CAP_PROP_FPS);
    }
    *out = s;
    return 0;
}

extern "C" int inp_next(struct inp_source *s, uint8_t *rgb, const char **name, double *fps)
{
    cv::Mat bgr;
    if (name) *name = NULL;
    if (fps) *fps = s->fps;
    if (s->video) {
        if (!s->cap.read(bgr) || bgr.empty()) return 0;
    } else {
        if (s->next >= s->files.size()) return 0;
        s->name = s->files[s->next++];
        bgr = cv::imread(s->name, cv::IMREAD_COLOR);
        if (bgr.empty()) { LOG_E("input", "%s: cannot decode the image", s->name.c_str()); return -EINVAL; }
        if (name) *name = s->name.c_str();
    }
    fit_into(bgr, s->w, s->h, rgb);
    return 1;
}

extern "C" void inp_close(struct inp_source *s) { delete s; }

extern "C" int inp_load_image(const char *path, uint8_t **rgb, int *w, int *h)
{
    struct stat st;
    if (stat(path, &st) != 0) { LOG_E("input", "%s: %s", path, strerror(errno)); return -ENOENT; }
    cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
    if (bgr.empty()) { LOG_E("input", "%s: cannot decode the image", path); return -EINVAL; }
    size_t n = (size_t)bgr.cols * bgr.rows * 3;
    uint8_t *p = (uint8_t *)malloc(n);
    if (!p) return -ENOMEM;
    cv::Mat out(bgr.rows, bgr.cols, CV_8UC3, p);
    cv::cvtColor(bgr, out, cv::COLOR_BGR2RGB);
    *rgb = p;
    *w = bgr.cols;
    *h = bgr.rows;
    return 0;
}

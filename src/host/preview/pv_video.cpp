/* SPDX-License-Identifier: Apache-2.0 */
// pv_video.cpp — MJPG/AVI writing through OpenCV (see pv_video.h). Host-only edge code, not the loop.
#include "preview/pv_video.h"
#include <cerrno>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
extern "C" {
#include "core/log.h"
}

struct pv_video {
    cv::VideoWriter w;
    int width, height;
};

static cv::Mat to_bgr(const struct pv_image *im)
{
    cv::Mat rgb(im->h, im->w, CV_8UC3, im->rgb, (size_t)im->stride), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    return bgr;
}

extern "C" struct pv_video *pv_video_open(const char *path, double fps, int w, int h)
{
    pv_video *v = new (std::nothrow) pv_video;
    if (!v) return nullptr;
    v->width = w;
    v->height = h;
    try {
        v->w.open(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(w, h), true);
    } catch (const cv::Exception &e) {
        LOG_E("preview", "%s: %s", path, e.what());
    }
    if (!v->w.isOpened()) {
        LOG_E("preview", "%s: cannot open an MJPG video writer (%dx%d at %.1f fps)", path, w, h, fps);
        delete v;
        return nullptr;
    }
    return v;
}

extern "C" int pv_video_write(struct pv_video *v, const struct pv_image *im)
{
    if (im->w != v->width || im->h != v->height) {
        LOG_E("preview", "video frame %dx%d, writer opened for %dx%d", im->w, im->h, v->width, v->height);
        return -EINVAL;
    }
    v->w.write(to_bgr(im));
    return 0;
}

extern "C" int pv_video_close(struct pv_video *v)
{
    if (!v) return 0;
    v->w.release();
    delete v;
    return 0;
}

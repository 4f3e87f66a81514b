/* SPDX-License-Identifier: Apache-2.0 */
/* det_cv_util.h — helpers shared by the OpenCV-side detector test and benchmark (C++ only):
 * loading our model, running ours and OpenCV's on one image, IoU matching, and the synthetic
 * Kinect-like scene (a real face at a known distance on a depth scene with clutter). */
#ifndef AVB_DET_CV_UTIL_H
#define AVB_DET_CV_UTIL_H
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>
extern "C" {
#include "detect/detect.h"
}

#define DET_MODEL_PATH "build/models/face_cascade.bin"
#define DET_XML_PATH "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml"
#define DET_LBP_MODEL_PATH "build/models/face_cascade_lbp.bin"
#define DET_LBP_XML_PATH "/usr/share/opencv4/lbpcascades/lbpcascade_frontalface_improved.xml"

struct det_env {
    std::vector<unsigned char> mem;
    struct avb_arena arena;
    struct det_model *model = nullptr;
    struct det *det = nullptr;
    cv::CascadeClassifier cv;
    int max_w = 0, max_h = 0;
};

/* 0 on success, -1 if the model or cascade is missing (the caller skips). */
static inline int det_env_open(det_env &e, int max_w, int max_h, const char *model = DET_MODEL_PATH,
                               const char *xml = DET_XML_PATH)
{
    size_t need = (size_t)(max_w + 1) * (max_h + 1) * 8 + (8u << 20);
    e.mem.assign(need, 0);
    avb_arena_init(&e.arena, "det test", e.mem.data(), e.mem.size());
    if (det_model_load_file(model, &e.arena, &e.model)) return -1;
    if (det_init(e.model, &e.arena, max_w, max_h, &e.det)) return -1;
    if (!e.cv.load(xml)) return -1;
    e.max_w = max_w;
    e.max_h = max_h;
    return 0;
}

static inline double det_iou(const cv::Rect &a, const cv::Rect &b)
{
    double in = (double)(a & b).area();
    double un = (double)a.area() + b.area() - in;
    return un > 0 ? in / un : 0;
}

static inline cv::Rect det_rect(const det_box &b) { return cv::Rect(b.x, b.y, b.w, b.h); }

/* det_detect on an 8-bit grey cv::Mat (the view of its pixels). */
static inline int det_detect_mat(det *d, const cv::Mat &grey, const avb_depth *depth, const det_params *p, det_box *out,
                                 int max_out, det_stats *st)
{
    const avb_grey v = { grey.data, grey.cols, grey.rows, (int)grey.step };
    return det_detect(d, &v, depth, p, out, max_out, st);
}

/* Runs ours (one whole sweep) on grey; returns boxes; stats optional. */
static inline std::vector<cv::Rect> det_ours(det_env &e, const cv::Mat &grey, const det_params &p,
                                             const avb_depth *depth = nullptr,
                                             det_stats *st = nullptr)
{
    std::vector<det_box> out(DET_MAX_CANDIDATES);
    det_stats s;
    det_reset_sweep(e.det);
    int n = det_detect_mat(e.det, grey, depth, &p, out.data(), (int)out.size(), &s);
    std::vector<cv::Rect> r;
    for (int i = 0; i < n; i++) r.push_back(det_rect(out[i]));
    if (st) *st = s;
    return r;
}

static inline std::vector<cv::Rect> det_opencv(det_env &e, const cv::Mat &grey, int min_neighbors = 3)
{
    std::vector<cv::Rect> v;
    e.cv.detectMultiScale(grey, v, 1.1, min_neighbors, 0, cv::Size());
    return v;
}

/* For each rect of `want`, the best IoU among `have`. */
static inline double det_best_iou(const cv::Rect &r, const std::vector<cv::Rect> &have)
{
    double best = 0;
    for (const cv::Rect &h : have) best = std::max(best, det_iou(r, h));
    return best;
}

/* Synthetic Kinect-like frame. */
struct det_scene {
    cv::Mat grey;                 /* 640x480 */
    cv::Mat depth;                /* CV_16U mm, registered */
    cv::Rect head;                /* where the real face was pasted (crop rectangle) */
    cv::Rect face_truth;          /* the face: jaw extent from the .pts, eyes-to-chin high */
    int head_mm = 0, wall_mm = 0;
};

/* Reads an iBUG .pts file (68 points, 1-based). */
static inline int det_read_pts(const std::string &path, std::vector<cv::Point2f> &pts)
{
    FILE *f = fopen(path.c_str(), "r");
    if (!f) return -1;
    char line[256];
    pts.clear();
    while (fgets(line, sizeof line, f)) {
        float x, y;
        if (sscanf(line, "%f %f", &x, &y) == 2 && line[0] != 'v' && line[0] != 'n') pts.emplace_back(x - 1, y - 1);
    }
    fclose(f);
    return pts.size() == 68 ? 0 : -1;
}

/* Builds the scene: background photo (a "poster" of people) on a wall at wall_mm, the LFPW face
 * scaled to a 145 mm jaw width at head_mm, pasted with a head-and-shoulders depth blob, a sofa
 * block at 2200 mm and 3% missing readings. Returns -1 if the photos are missing. */
static inline int det_make_scene(const std::string &data, det_scene &s, int head_mm, int wall_mm,
                                 const char *face = "lfpw-train/image_0002", const char *poster =
                                 "dlib-examples/2008_002506.jpg", double poster_zoom = 1.0)
{
    cv::Mat bg = cv::imread(data + "/faces/" + poster, cv::IMREAD_GRAYSCALE);
    cv::Mat fimg = cv::imread(data + "/faces/" + face + ".png", cv::IMREAD_GRAYSCALE);
    std::vector<cv::Point2f> pts;
    if (bg.empty() || fimg.empty() || det_read_pts(data + "/faces/" + face + ".pts", pts)) return -1;
    cv::Mat bgz;
    cv::resize(bg, bgz, cv::Size(), 640.0 / bg.cols * poster_zoom, 640.0 / bg.cols * poster_zoom, cv::INTER_AREA);
    s.grey = cv::Mat(480, 640, CV_8U, cv::Scalar(110));
    cv::Rect src(0, 0, std::min(640, bgz.cols), std::min(480, bgz.rows));
    bgz(src).copyTo(s.grey(src));
    s.depth = cv::Mat(480, 640, CV_16U, cv::Scalar(wall_mm));
    cv::rectangle(s.depth, cv::Rect(0, 400, 640, 80), cv::Scalar(2200), cv::FILLED); /* sofa / floor */
    /* Face: jaw width (points 0..16) -> 145 mm at head_mm with fx = 525 px. */
    float jx0 = 1e9f, jx1 = -1e9f, y0 = 1e9f, y1 = -1e9f;
    for (int i = 0; i < 68; i++) {
        if (i <= 16) { jx0 = std::min(jx0, pts[i].x); jx1 = std::max(jx1, pts[i].x); }
        y0 = std::min(y0, pts[i].y);
        y1 = std::max(y1, pts[i].y);
    }
    double want_px = 525.0 * 145.0 / head_mm;
    double k = want_px / (jx1 - jx0);
    cv::Mat fz;
    cv::resize(fimg, fz, cv::Size(), k, k, k < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    double cx = (jx0 + jx1) / 2 * k, cy = (y0 + y1) / 2 * k;
    int half = (int)(want_px * 0.9);
    cv::Rect crop((int)cx - half, (int)cy - half, 2 * half, 2 * half);
    crop &= cv::Rect(0, 0, fz.cols, fz.rows);
    int px = 430 - half, py = 200 - half;
    s.head = cv::Rect(px, py, crop.width, crop.height) & cv::Rect(0, 0, 640, 480);
    fz(cv::Rect(crop.x, crop.y, s.head.width, s.head.height)).copyTo(s.grey(s.head));
    s.face_truth = cv::Rect(px + (int)(jx0 * k) - crop.x, py + (int)(y0 * k) - crop.y, (int)((jx1 - jx0) * k),
                            (int)((y1 - y0) * k));
    /* Head ellipse and shoulders at head_mm (the nose a little nearer). */
    cv::ellipse(s.depth, cv::Point(430, 200), cv::Size((int)(want_px * 0.75), (int)(want_px * 0.95)), 0, 0, 360,
                cv::Scalar(head_mm), cv::FILLED);
    cv::rectangle(s.depth, cv::Rect(430 - (int)(want_px * 1.6), 200 + (int)(want_px * 0.9), (int)(want_px * 3.2), 480),
                  cv::Scalar(head_mm + 60), cv::FILLED);
    cv::circle(s.depth, cv::Point(430, 205), (int)(want_px * 0.12), cv::Scalar(head_mm - 30), cv::FILLED);
    cv::RNG rng(12345);
    for (int i = 0; i < 640 * 480 * 3 / 100; i++) s.depth.at<uint16_t>(rng.uniform(0, 480), rng.uniform(0, 640)) = 0;
    s.head_mm = head_mm;
    s.wall_mm = wall_mm;
    return 0;
}
/* The webnect Kinect frame: Bayer GRBG -> grey (OpenCV demosaic), 11-bit packed depth -> mm with
 * the common fit 1000 / (3.3309495 - 0.0030711 raw) (no per-device calibration in this frame;
 * 2047 = no reading). Depth is NOT registered to the image. -1 if the files are missing. */
static inline int det_load_webnect(const std::string &data, cv::Mat &grey, cv::Mat &depth)
{
    std::string dir = data + "/kinect/webnect/";
    FILE *fb = fopen((dir + "bayer.raw").c_str(), "rb"), *fd = fopen((dir + "depth.11bit.raw").c_str(), "rb");
    std::vector<uint8_t> bayer(640 * 480), packed(422400);
    bool ok = fb && fd && fread(bayer.data(), 1, bayer.size(), fb) == bayer.size() &&
              fread(packed.data(), 1, packed.size(), fd) == packed.size();
    if (fb) fclose(fb);
    if (fd) fclose(fd);
    if (!ok) return -1;
    cv::Mat raw(480, 640, CV_8U, bayer.data()), bgr;
    cv::cvtColor(raw, bgr, cv::COLOR_BayerGB2BGR); /* OpenCV names a GRBG sensor "BayerGB" */
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    depth.create(480, 640, CV_16U);
    uint32_t acc = 0;
    int bits = 0;
    size_t bi = 0;
    for (int i = 0; i < 640 * 480; i++) { /* 11-bit MSB-first stream */
        while (bits < 11) { acc = (acc << 8) | packed[bi++]; bits += 8; }
        uint32_t v = (acc >> (bits - 11)) & 0x7ff;
        bits -= 11;
        double mm = v >= 1084 ? 0 : 1000.0 / (3.3309495161 - 0.0030711016 * v);
        depth.at<uint16_t>(i / 640, i % 640) = (uint16_t)(mm > 0 && mm < 10000 ? mm : 0);
    }
    return 0;
}
/* The photographs of the shared data (under faces/) the detector tests run on: the dlib examples
 * (one of them without a face) and the first LFPW training images. */
#define DET_PHOTO_NO_FACE "dlib-examples/dogs.jpg"
static const char *const det_photos[] = {
    "dlib-examples/2007_007763.jpg", "dlib-examples/2008_001009.jpg", "dlib-examples/2008_001322.jpg",
    "dlib-examples/2008_002079.jpg", "dlib-examples/2008_002470.jpg", "dlib-examples/2008_002506.jpg",
    "dlib-examples/2008_004176.jpg", "dlib-examples/2008_007676.jpg", "dlib-examples/2009_004587.jpg",
    "dlib-examples/Tom_Cruise_avp_2014_4.jpg", "dlib-examples/bald_guys.jpg", DET_PHOTO_NO_FACE,
    "lfpw-train/image_0001.png", "lfpw-train/image_0002.png", "lfpw-train/image_0003.png",
    "lfpw-train/image_0004.png", "lfpw-train/image_0005.png",
};

/* The alt2 Haar and the LBP detector with their OpenCV twins, each left NULL when it does not open. */
static inline void det_env_open_pair(det_env **haar, det_env **lbp)
{
    static det_env env, env_lbp;
    if (det_env_open(env, 2000, 1600) == 0) *haar = &env;
    if (det_env_open(env_lbp, 2000, 1600, DET_LBP_MODEL_PATH, DET_LBP_XML_PATH) == 0) *lbp = &env_lbp;
}

#endif

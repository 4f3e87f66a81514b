/* SPDX-License-Identifier: Apache-2.0 */
/* test_hog_dlib — our HOG detector (src/detect/hog.h) against dlib's own get_frontal_face_detector
 * on the shared photos (12 dlib examples, 5 LFPW, the webnect Kinect frame):
 *   float path == dlib detector(img) (same rectangles in the same order, confidence within 1e-4),
 *   float path with upsample 1 == dlib on pyramid_up(img) with the boxes mapped back by
 *   pyramid_down<2>::rect_down (what dlib's Python detector(img, 1) does),
 *   fixed path ~ float path (>= 95 % of the float boxes matched with IoU >= 0.9, few extras),
 *   recall on the labelled faces (LFPW .pts, dlib's *_with_face_landmarks.xml): a face is found
 *   when a box overlaps the bounding box of its 68 points with IoU >= 0.5; HOG vs our Haar.
 * Also the blob checks (truncated, CRC, bad field). Skips when ../shared/data is absent. */
#include <dlib/image_processing/frontal_face_detector.h>
#include "det_cv_util.h"
#include <algorithm>
#include <fstream>
#include <sstream>
extern "C" {
#include "detect/hog.h"
#include "detect/hog_blob.h"
#include "../support/test.h"
}

#define HOG_MODEL_PATH "build/models/face_hog.bin"

static const char *g_data;
static std::vector<unsigned char> g_mem;
static avb_arena g_arena;
static hog_model *g_model;
static hog *g_hog;
static dlib::frontal_face_detector *g_dlib;


struct photo { std::string name; cv::Mat grey; };

static std::vector<photo> load_photos(void)
{
    std::vector<photo> v;
    for (const char *p : det_photos) {
        cv::Mat g = cv::imread(std::string(g_data) + "/faces/" + p, cv::IMREAD_GRAYSCALE);
        if (!g.empty()) v.push_back({ p, g });
    }
    cv::Mat wg, wd;
    if (det_load_webnect(g_data, wg, wd) == 0) v.push_back({ "kinect/webnect", wg });
    return v;
}

static dlib::array2d<unsigned char> to_dlib(const cv::Mat &g)
{
    dlib::array2d<unsigned char> img(g.rows, g.cols);
    for (int y = 0; y < g.rows; y++)
        for (int x = 0; x < g.cols; x++) img[y][x] = g.at<uint8_t>(y, x);
    return img;
}

static std::vector<hog_box> ours(const cv::Mat &g, hog_path path, int up, hog_stats *st = nullptr)
{
    hog_params p;
    hog_params_default(&p);
    p.path = path;
    p.upsample = up;
    std::vector<hog_box> out(HOG_MAX_KEPT);
    avb_grey view = { g.data, g.cols, g.rows, (int)g.step };
    hog_stats s;
    int n = hog_detect(g_hog, &view, &p, out.data(), (int)out.size(), &s);
    CHECK(n >= 0);
    out.resize(n > 0 ? n : 0);
    if (st) *st = s;
    return out;
}

/* dlib's detections with confidence (upsample 1: pyramid_up, then rect_down). */
static std::vector<dlib::rect_detection> theirs(const cv::Mat &g, int up)
{
    dlib::array2d<unsigned char> img = to_dlib(g);
    std::vector<dlib::rect_detection> dets;
    if (!up) {
        (*g_dlib)(img, dets, 0.0);
        return dets;
    }
    dlib::pyramid_down<2> pyr;
    dlib::array2d<unsigned char> big;
    dlib::pyramid_up(img, big, pyr);
    (*g_dlib)(big, dets, 0.0);
    for (auto &d : dets) d.rect = pyr.rect_down(d.rect, 1);
    return dets;
}

static double iou(const hog_box &a, const hog_box &b)
{
    cv::Rect ra(a.left, a.top, a.right - a.left + 1, a.bottom - a.top + 1), rb(b.left, b.top, b.right - b.left + 1, b.bottom - b.top + 1);
    return det_iou(ra, rb);
}

static void float_exact(int up)
{
    if (!g_data) SKIP("../shared/data is absent");
    if (!g_hog) SKIP("build/models/face_hog.bin is missing (make)");
    std::vector<photo> ph = load_photos();
    CHECK(ph.size() >= 18);
    int n_dlib = 0, n_same = 0, n_ours = 0;
    double worst = 0;
    for (const photo &p : ph) {
        std::vector<dlib::rect_detection> t = theirs(p.grey, up);
        std::vector<hog_box> o = ours(p.grey, HOG_FLOAT, up);
        n_dlib += (int)t.size();
        n_ours += (int)o.size();
        int same = 0;
        for (size_t i = 0; i < t.size() && i < o.size(); i++) {
            const dlib::rectangle &r = t[i].rect;
            bool eq = r.left() == o[i].left && r.top() == o[i].top && r.right() == o[i].right && r.bottom() == o[i].bottom;
            double dc = std::fabs(t[i].detection_confidence - o[i].confidence);
            worst = std::max(worst, dc);
            if (eq && dc <= 1e-4) same++;
            else
                NOTE("%s up %d #%zu: dlib (%ld %ld %ld %ld) %.6f f%lu, ours (%d %d %d %d) %.6f f%d", p.name.c_str(), up, i,
                     r.left(), r.top(), r.right(), r.bottom(), t[i].detection_confidence, t[i].weight_index, o[i].left,
                     o[i].top, o[i].right, o[i].bottom, o[i].confidence, o[i].filter);
        }
        if (t.size() != o.size()) NOTE("%s up %d: dlib %zu boxes, ours %zu", p.name.c_str(), up, t.size(), o.size());
        n_same += same;
    }
    NOTE("upsample %d, %zu images: dlib %d boxes, ours (float) %d, identical %d of %d; largest confidence difference %.3g",
         up, ph.size(), n_dlib, n_ours, n_same, n_dlib, worst);
    CHECK(n_dlib > 0);
    CHECK_EQ_INT(n_ours, n_dlib);
    CHECK_EQ_INT(n_same, n_dlib);
}
TEST(hog_float_equals_dlib) { float_exact(0); }
TEST(hog_float_equals_dlib_upsampled) { float_exact(1); }

static void fixed_agrees(int up)
{
    if (!g_data) SKIP("../shared/data is absent");
    if (!g_hog) SKIP("build/models/face_hog.bin is missing (make)");
    std::vector<photo> ph = load_photos();
    int n_float = 0, n_fixed = 0, matched = 0, extra = 0;
    double iou_sum = 0;
    for (const photo &p : ph) {
        std::vector<hog_box> f = ours(p.grey, HOG_FLOAT, up), q = ours(p.grey, HOG_FIXED, up);
        n_float += (int)f.size();
        n_fixed += (int)q.size();
        std::vector<int> used(q.size(), 0);
        for (const hog_box &b : f) {
            int best = -1;
            double bi = 0;
            for (size_t k = 0; k < q.size(); k++)
                if (!used[k] && iou(b, q[k]) > bi) { bi = iou(b, q[k]); best = (int)k; }
            if (best >= 0 && bi >= 0.9) {
                used[best] = 1;
                matched++;
                iou_sum += bi;
            } else {
                NOTE("%s up %d: float box (%d %d %d %d) conf %.3f: best fixed IoU %.2f", p.name.c_str(), up, b.left, b.top,
                     b.right, b.bottom, b.confidence, bi);
            }
        }
        for (size_t k = 0; k < q.size(); k++)
            if (!used[k]) {
                extra++;
                NOTE("%s up %d: extra fixed box (%d %d %d %d) conf %.3f", p.name.c_str(), up, q[k].left, q[k].top,
                     q[k].right, q[k].bottom, q[k].confidence);
            }
    }
    NOTE("upsample %d: float %d boxes, fixed %d; %d of %d float boxes matched with IoU >= 0.9 (mean %.3f), %d extra",
         up, n_float, n_fixed, matched, n_float, matched ? iou_sum / matched : 0, extra);
    CHECK(n_float > 0);
    CHECK(matched * 100 >= n_float * 95);
    CHECK(extra * 100 <= n_float * 5 + 100); /* at most 5 % + 1 extra boxes */
}
TEST(hog_fixed_agrees_with_float) { fixed_agrees(0); }
TEST(hog_fixed_agrees_with_float_upsampled) { fixed_agrees(1); }

/* Labelled faces: LFPW .pts and the dlib example XMLs (68 parts per box). */
struct face_label { std::string image; cv::Rect pts_box; };

static cv::Rect pts_bbox(const std::vector<cv::Point2f> &pts)
{
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (const cv::Point2f &p : pts) {
        x0 = std::min(x0, p.x); y0 = std::min(y0, p.y); x1 = std::max(x1, p.x); y1 = std::max(y1, p.y);
    }
    return cv::Rect((int)std::lround(x0), (int)std::lround(y0), (int)std::lround(x1 - x0) + 1, (int)std::lround(y1 - y0) + 1);
}

static void read_xml_labels(const std::string &path, std::vector<face_label> &out)
{
    std::ifstream f(path);
    std::string line, image;
    std::vector<cv::Point2f> pts;
    bool in_box = false;
    while (std::getline(f, line)) {
        size_t a;
        if ((a = line.find("<image file='")) != std::string::npos) {
            image = "dlib-examples/" + line.substr(a + 13, line.find('\'', a + 13) - a - 13);
        } else if (line.find("<box ") != std::string::npos) {
            in_box = true;
            pts.clear();
        } else if (in_box && (a = line.find("<part ")) != std::string::npos) {
            float x, y;
            size_t px = line.find("x='", a), py = line.find("y='", a);
            if (px != std::string::npos && py != std::string::npos && sscanf(line.c_str() + px, "x='%f'", &x) == 1 &&
                sscanf(line.c_str() + py, "y='%f'", &y) == 1)
                pts.emplace_back(x, y);
        } else if (line.find("</box>") != std::string::npos) {
            in_box = false;
            if (pts.size() == 68) out.push_back({ image, pts_bbox(pts) });
        }
    }
}

TEST(hog_recall_vs_haar)
{
    if (!g_data) SKIP("../shared/data is absent");
    if (!g_hog) SKIP("build/models/face_hog.bin is missing (make)");
    static det_env env;
    if (det_env_open(env, 2000, 1600) != 0) SKIP("the Haar blob or OpenCV cascade is missing");
    std::vector<face_label> labels;
    std::string d(g_data);
    read_xml_labels(d + "/faces/dlib-examples/training_with_face_landmarks.xml", labels);
    read_xml_labels(d + "/faces/dlib-examples/testing_with_face_landmarks.xml", labels);
    for (int i = 1; i <= 5; i++) {
        char n[64];
        snprintf(n, sizeof n, "lfpw-train/image_%04d", i);
        std::vector<cv::Point2f> pts;
        if (det_read_pts(d + "/faces/" + n + ".pts", pts) == 0) labels.push_back({ std::string(n) + ".png", pts_bbox(pts) });
    }
    CHECK(labels.size() >= 45);
    det_params hp;
    det_params_default(&hp, nullptr);
    int found_h0 = 0, found_h1 = 0, found_haar = 0, hog_not_haar = 0, haar_not_hog = 0, large = 0, large_h0 = 0, large_haar = 0;
    std::string last;
    std::vector<hog_box> b0, b1;
    std::vector<cv::Rect> bh;
    for (const face_label &L : labels) {
        if (L.image != last) {
            cv::Mat g = cv::imread(d + "/faces/" + L.image, cv::IMREAD_GRAYSCALE);
            if (g.empty()) { CHECK(0); continue; }
            b0 = ours(g, HOG_FIXED, 0);
            b1 = ours(g, HOG_FIXED, 1);
            bh = det_ours(env, g, hp);
            last = L.image;
        }
        auto hog_hit = [&](const std::vector<hog_box> &v) {
            for (const hog_box &b : v)
                if (det_iou(L.pts_box, cv::Rect(b.left, b.top, b.right - b.left + 1, b.bottom - b.top + 1)) >= 0.5) return true;
            return false;
        };
        bool h0 = hog_hit(b0), h1 = hog_hit(b1) || h0, hh = det_best_iou(L.pts_box, bh) >= 0.5;
        found_h0 += h0;
        found_h1 += h1;
        found_haar += hh;
        hog_not_haar += h1 && !hh;
        haar_not_hog += hh && !h1;
        if (L.pts_box.width >= 80) {
            large++;
            large_h0 += h0;
            large_haar += hh;
        }
    }
    const int n = (int)labels.size();
    NOTE("%d labelled faces: HOG (fixed) found %d at upsample 0, %d at upsample 1; Haar alt2 (ours) %d", n, found_h0,
         found_h1, found_haar);
    NOTE("HOG (up to upsample 1) finds %d faces Haar misses; Haar finds %d that HOG misses", hog_not_haar, haar_not_hog);
    NOTE("faces whose points span >= 80 px: %d; HOG upsample 0 finds %d, Haar %d", large, large_h0, large_haar);
    CHECK(found_h1 >= found_h0);
    CHECK(large > 0 && large_h0 == large); /* every large labelled face without upsampling */
    CHECK(found_h1 * 10 >= n * 9);        /* >= 90 % with one upsampling */
}

/* Blob checks: every byte is trusted only after size and CRC; a bad field is named. */
TEST(hog_blob_checks)
{
    std::ifstream f(HOG_MODEL_PATH, std::ios::binary);
    if (!f) SKIP("build/models/face_hog.bin is missing (make)");
    std::vector<uint8_t> blob((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::vector<unsigned char> mem(4 << 20);
    avb_arena a;
    hog_model *m;
    avb_arena_init(&a, "blob test", mem.data(), mem.size());
    CHECK_EQ_INT(hog_model_load(blob.data(), blob.size(), "ok", &a, &m), 0);
    CHECK_EQ_INT(hog_model_filters(m), 5);
    avb_arena_reset(&a);
    CHECK_EQ_INT(hog_model_load(blob.data(), blob.size() - 1, "short", &a, &m), -ENODATA);
    CHECK_EQ_INT(hog_model_load(blob.data(), 40, "header", &a, &m), -ENODATA);
    std::vector<uint8_t> b = blob;
    b[HOG_BLOB_HDR_BYTES + 100] ^= 1;
    CHECK_EQ_INT(hog_model_load(b.data(), b.size(), "flipped", &a, &m), -EBADMSG);
    b = blob;
    b[0] ^= 0xff;
    CHECK_EQ_INT(hog_model_load(b.data(), b.size(), "magic", &a, &m), -EINVAL);
    /* A valid CRC over a bad field: the first term's plane set to 31. */
    b = blob;
    const uint32_t nf = hog_rd32(&b[4 * HOG_H_FILTERS]);
    hog_wr32(&b[HOG_BLOB_HDR_BYTES + 16 + 16 * nf], 31);
    uint32_t crc = avb_crc32(0, b.data(), 4 * HOG_H_CRC);
    crc = avb_crc32(crc, b.data() + HOG_BLOB_HDR_BYTES, b.size() - HOG_BLOB_HDR_BYTES);
    hog_wr32(&b[4 * HOG_H_CRC], crc);
    CHECK_EQ_INT(hog_model_load(b.data(), b.size(), "plane", &a, &m), -EINVAL);
    b = blob;
    hog_wr32(&b[4 * HOG_H_CELL], 4);
    crc = avb_crc32(0, b.data(), 4 * HOG_H_CRC);
    crc = avb_crc32(crc, b.data() + HOG_BLOB_HDR_BYTES, b.size() - HOG_BLOB_HDR_BYTES);
    hog_wr32(&b[4 * HOG_H_CRC], crc);
    CHECK_EQ_INT(hog_model_load(b.data(), b.size(), "cell", &a, &m), -ENOTSUP);
}

/* No allocation per frame: the arena is sealed after init and detection still works; a frame
 * larger than the init's limit is refused. */
TEST(hog_sealed_arena)
{
    std::ifstream f(HOG_MODEL_PATH, std::ios::binary);
    if (!f) SKIP("build/models/face_hog.bin is missing (make)");
    std::vector<uint8_t> blob((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    hog_model *m;
    hog *h;
    std::vector<unsigned char> mem(24u << 20);
    avb_arena a;
    avb_arena_init(&a, "sealed", mem.data(), mem.size());
    CHECK_EQ_INT(hog_model_load(blob.data(), blob.size(), "model", &a, &m), 0);
    const size_t before = a.used;
    CHECK_EQ_INT(hog_init(m, &a, 320, 240, 1, &h), 0);
    CHECK(a.used - before <= hog_arena_bytes(m, 320, 240, 1));
    avb_arena_seal(&a);
    std::vector<uint8_t> img(320 * 240);
    for (int y = 0; y < 240; y++)
        for (int x = 0; x < 320; x++) img[(size_t)y * 320 + x] = (uint8_t)((x * 7 + y * 3) ^ (x * y >> 5));
    avb_grey v = { img.data(), 320, 240, 320 };
    hog_params p;
    hog_params_default(&p);
    hog_box out[8];
    hog_stats st;
    for (int path = 0; path < 2; path++)
        for (int up = 0; up < 2; up++) {
            p.path = path ? HOG_FIXED : HOG_FLOAT;
            p.upsample = up;
            CHECK(hog_detect(h, &v, &p, out, 8, &st) >= 0);
            CHECK(st.levels > 0 && st.positions > 0);
        }
    avb_grey big = { img.data(), 321, 240, 321 };
    CHECK_EQ_INT(hog_detect(h, &big, &p, out, 8, &st), -EINVAL);
}

int main(void)
{
    g_data = test_shared_data();
    static std::vector<uint8_t> blob;
    std::ifstream f(HOG_MODEL_PATH, std::ios::binary);
    if (f) {
        blob.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
        g_mem.assign((1u << 20) + 2 * blob.size(), 0);
        avb_arena_init(&g_arena, "hog test", g_mem.data(), g_mem.size());
        if (hog_model_load(blob.data(), blob.size(), HOG_MODEL_PATH, &g_arena, &g_model) == 0) {
            static std::vector<unsigned char> mem2(hog_arena_bytes(g_model, 2000, 1600, 1) + 4096);
            avb_arena_init(&g_arena, "hog test detector", mem2.data(), mem2.size());
        }
        if (!g_model ||
            hog_init(g_model, &g_arena, 2000, 1600, 1, &g_hog) != 0)
            g_hog = nullptr;
    }
    static dlib::frontal_face_detector det = dlib::get_frontal_face_detector();
    g_dlib = &det;
    RUN(hog_blob_checks);
    RUN(hog_sealed_arena);
    RUN(hog_float_equals_dlib);
    RUN(hog_float_equals_dlib_upsampled);
    RUN(hog_fixed_agrees_with_float);
    RUN(hog_fixed_agrees_with_float_upsampled);
    RUN(hog_recall_vs_haar);
    return test_summary();
}

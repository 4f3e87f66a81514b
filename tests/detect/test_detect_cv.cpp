/* SPDX-License-Identifier: Apache-2.0 */
/* test_detect_cv — our fixed-point detector against OpenCV's CascadeClassifier (same cascade,
 * same parameters) on the shared photos, and depth gating on synthetic Kinect-like scenes and the
 * real webnect frame. Needs build/models/face_cascade.bin and ../shared/data (skips otherwise). */
#include "det_cv_util.h"
#include <algorithm>
#include <cstdint>
extern "C" {
#include "../support/test.h"
}


static det_env *g_env, *g_env_lbp, *g_env_stumps;
static const char *g_data;

static void need_env(void)
{
    if (!g_data) SKIP("../shared/data is absent");
    if (!g_env) SKIP("build/models/face_cascade.bin or the OpenCV cascade is missing");
}

/* Every face OpenCV finds is found by ours (IoU >= 0.5); extra detections are reported. */
static void photos_match(det_env *env, int min_faces)
{
    need_env();
    if (!env) SKIP("LBP blob or cascade missing");
    det_params p;
    det_params_default(&p, nullptr);
    int total_cv = 0, total_ours = 0, matched = 0, extra = 0, images = 0;
    double iou_sum = 0;
    for (const char *ph : det_photos) {
        cv::Mat g = cv::imread(std::string(g_data) + "/faces/" + ph, cv::IMREAD_GRAYSCALE);
        if (g.empty()) { NOTE("%s: missing", ph); CHECK(0); continue; }
        if (g.cols > env->max_w || g.rows > env->max_h) { CHECK(0); continue; }
        images++;
        std::vector<cv::Rect> ref = det_opencv(*env, g), ours = det_ours(*env, g, p);
        int m = 0, x = 0;
        for (const cv::Rect &r : ref) {
            double b = det_best_iou(r, ours);
            if (b >= 0.5) { m++; iou_sum += b; }
            else NOTE("%s: OpenCV face %d,%d %dx%d not found by ours (best IoU %.2f)", ph, r.x, r.y, r.width,
                      r.height, b);
        }
        for (const cv::Rect &r : ours) if (det_best_iou(r, ref) < 0.5) {
            x++;
            NOTE("%s: extra detection %d,%d %dx%d", ph, r.x, r.y, r.width, r.height);
        }
        NOTE("%-40s %4dx%-4d opencv %2zu ours %2zu matched %2d extra %d", ph, g.cols, g.rows, ref.size(),
             ours.size(), m, x);
        total_cv += (int)ref.size();
        total_ours += (int)ours.size();
        matched += m;
        extra += x;
    }
    NOTE("total: %d images, opencv %d faces, ours %d, matched %d (mean IoU %.3f), extra %d", images, total_cv,
         total_ours, matched, matched ? iou_sum / matched : 0.0, extra);
    CHECK_EQ_INT(matched, total_cv);
    CHECK(total_cv >= min_faces); /* the photos hold dozens of faces (24 in bald_guys alone) */
    CHECK(extra <= total_cv / 10 + 1);
}
TEST(photos_match_opencv) { photos_match(g_env, 60); }
TEST(photos_match_opencv_lbp) { photos_match(g_env_lbp, 30); } /* 45 px window: fewer small faces */

/* The raw cascade decision per window agrees with OpenCV's: run both with minNeighbors 0 (no
 * grouping) and compare the raw hit rectangles exactly. Known residue: a hit's corner is
 * round(x * factor) exactly here, in float in OpenCV, which can differ by 1 px at large x. */
static void raw_hits_match(det_env *env)
{
    need_env();
    if (!env) SKIP("blob or cascade missing");
    const char *imgs[] = { "lfpw-train/image_0002.png", "lfpw-train/image_0003.png", "dlib-examples/2008_002470.jpg",
                           "dlib-examples/bald_guys.jpg", "dlib-examples/dogs.jpg" };
    det_params p;
    det_params_default(&p, nullptr);
    p.min_neighbors = 0;
    size_t total_ref = 0, total_ours = 0, same = 0;
    for (const char *im : imgs) {
        cv::Mat g = cv::imread(std::string(g_data) + "/faces/" + im, cv::IMREAD_GRAYSCALE);
        if (g.empty()) { CHECK(0); continue; }
        std::vector<cv::Rect> ref = det_opencv(*env, g, 0), ours = det_ours(*env, g, p);
        size_t k = 0;
        for (const cv::Rect &r : ref)
            if (std::find(ours.begin(), ours.end(), r) != ours.end()) k++;
        NOTE("%-32s raw hits: opencv %4zu, ours %4zu, identical %4zu", im, ref.size(), ours.size(), k);
        total_ref += ref.size();
        total_ours += ours.size();
        same += k;
    }
    NOTE("raw hits: opencv %zu, ours %zu, identical %zu", total_ref, total_ours, same);
    CHECK(total_ref > 1000);
    CHECK(same * 1000 >= total_ref * 995);   /* >= 99.5% identical rectangles */
    CHECK(total_ours == total_ref);          /* same number of windows accepted */
}
TEST(raw_hits_match_opencv) { raw_hits_match(g_env); }
TEST(raw_hits_match_opencv_lbp) { raw_hits_match(g_env_lbp); }
TEST(raw_hits_match_opencv_stumps) { raw_hits_match(g_env_stumps); } /* generic tree walk */

/* A budgeted sweep spread over many calls (same frame each call) evaluates the same windows and
 * returns the same boxes as one unbudgeted sweep; only the completing call returns them. */
TEST(budgeted_sweep_matches_full)
{
    need_env();
    cv::Mat g = cv::imread(std::string(g_data) + "/faces/dlib-examples/2008_002470.jpg", cv::IMREAD_GRAYSCALE);
    if (g.empty()) SKIP("2008_002470.jpg missing");
    det_params p;
    det_params_default(&p, nullptr);
    det_stats full;
    std::vector<cv::Rect> a = det_ours(*g_env, g, p, nullptr, &full);
    p.window_budget = 5000;
    std::vector<det_box> out(64);
    det_reset_sweep(g_env->det);
    uint64_t windows = 0;
    uint32_t max_call = 0;
    int calls = 0, n = 0;
    det_stats st;
    do {
        n = det_detect_mat(g_env->det, g, nullptr, &p, out.data(), 64, &st);
        CHECK(n >= 0);
        if (!st.sweep_done) CHECK_EQ_INT(n, 0);
        windows += st.windows;
        max_call = std::max(max_call, st.windows);
        calls++;
    } while (!st.sweep_done && calls < 10000);
    NOTE("full sweep %u windows; budget 5000: %d calls, %llu windows, at most %u in one call, %d boxes", full.windows,
         calls, (unsigned long long)windows, max_call, n);
    CHECK_EQ_INT(windows, full.windows);
    CHECK(calls >= (int)(full.windows / 5000));
    CHECK(max_call <= 5000 + (unsigned)g.cols / 2); /* budget + at most one row */
    CHECK_EQ_INT(n, (int)a.size());
    for (int i = 0; i < n && i < (int)a.size(); i++) CHECK(det_best_iou(det_rect(out[i]), a) == 1.0);
    CHECK(a.size() >= 5);
}

/* Synthetic Kinect frame: gating keeps the real head, drops the poster faces, evaluates fewer
 * windows. */
static void gating_synthetic(det_env *env, int want_fp)
{
    need_env();
    if (!env) SKIP("LBP blob or cascade missing");
    det_scene s;
    if (det_make_scene(g_data, s, 1100, 3500)) SKIP("scene photos missing");
    det_params p;
    det_params_default(&p, env->model);
    avb_depth dp = { (const uint16_t *)s.depth.data, s.depth.cols, s.depth.rows, (int)(s.depth.step / 2) };
    det_stats full, gated;
    std::vector<cv::Rect> a = det_ours(*env, s.grey, p, nullptr, &full);
    std::vector<cv::Rect> b = det_ours(*env, s.grey, p, &dp, &gated);
    std::vector<cv::Rect> ref = det_opencv(*env, s.grey);
    auto is_head = [&](const cv::Rect &r) {
        cv::Point c = (r.tl() + r.br()) / 2;
        return s.face_truth.contains(c) && r.width > s.face_truth.width * 0.7 && r.width < s.face_truth.width * 1.8;
    };
    int head_a = 0, fp_a = 0, head_b = 0, fp_b = 0, head_cv = 0;
    for (const cv::Rect &r : a) (is_head(r) ? head_a : fp_a)++;
    for (const cv::Rect &r : b) {
        (is_head(r) ? head_b : fp_b)++;
        if (is_head(r))
            NOTE("head box %d,%d %dx%d: %.0f mm wide at %d mm", r.x, r.y, r.width, r.height,
                 r.width * (double)s.head_mm / 525.0, s.head_mm);
    }
    for (const cv::Rect &r : a)
        if (!is_head(r)) NOTE("false positive (full search) %d,%d %dx%d", r.x, r.y, r.width, r.height);
    for (const cv::Rect &r : ref) head_cv += is_head(r);
    NOTE("scene: head %d mm (face %dx%d at %d,%d), wall %d mm", s.head_mm, s.face_truth.width, s.face_truth.height,
         s.face_truth.x, s.face_truth.y, s.wall_mm);
    NOTE("full search:  %zu boxes (head %d, false %d), %u windows, %u levels", a.size(), head_a, fp_a, full.windows,
         full.scales);
    NOTE("depth-gated:  %zu boxes (head %d, false %d), %u windows (%u gated), %u levels (%u gated), %u rejected",
         b.size(), head_b, fp_b, gated.windows, gated.windows_gated, gated.scales, gated.scales_gated,
         gated.rejected_depth);
    NOTE("opencv: %zu boxes (head %d)", ref.size(), head_cv);
    CHECK_EQ_INT(head_cv, 1);
    CHECK_EQ_INT(head_a, 1);
    CHECK_EQ_INT(head_b, 1);
    /* max_out 1: the depth check runs before the output limit, so the head still comes out. */
    det_box one;
    det_stats s1;
    det_reset_sweep(env->det);
    int k1 = det_detect_mat(env->det, s.grey, &dp, &p, &one, 1, &s1);
    CHECK_EQ_INT(k1, 1);
    CHECK(k1 == 1 && is_head(det_rect(one)));
    CHECK(k1 == 1 && one.z_mm >= s.head_mm - 60 && one.z_mm <= s.head_mm + 60);
    if (want_fp) CHECK(fp_a >= 1); /* the scene is built so the (Haar) full search has false positives */
    CHECK_EQ_INT(fp_b, 0);
    CHECK(gated.windows < full.windows / 2);
    CHECK(gated.scales_gated > 0);
}
TEST(depth_gating_synthetic) { gating_synthetic(g_env, 1); }
TEST(depth_gating_synthetic_lbp) { gating_synthetic(g_env_lbp, 0); }

/* The same head nearer (700 mm) and farther (2000 mm): still found with gating. */
TEST(depth_gating_distances)
{
    need_env();
    const int dist[] = { 700, 2000 };
    for (int z : dist) {
        det_scene s;
        if (det_make_scene(g_data, s, z, 3500)) SKIP("scene photos missing");
        det_params p;
        det_params_default(&p, nullptr);
        avb_depth dp = { (const uint16_t *)s.depth.data, s.depth.cols, s.depth.rows, (int)(s.depth.step / 2) };
        det_stats st;
        std::vector<cv::Rect> b = det_ours(*g_env, s.grey, p, &dp, &st);
        int head = 0;
        for (const cv::Rect &r : b) {
            cv::Point c = (r.tl() + r.br()) / 2;
            head += s.face_truth.contains(c);
        }
        NOTE("head at %d mm (face %d px): %zu boxes, head %d, %u windows", z, s.face_truth.width, b.size(), head,
             st.windows);
        CHECK_EQ_INT(head, 1);
        CHECK_EQ_INT((int)b.size(), 1);
    }
}

/* A depth map that says the face is at an impossible distance removes it (the size test works
 * both ways, not just by luck of the scene). */
TEST(depth_gating_rejects_wrong_size)
{
    need_env();
    det_scene s;
    if (det_make_scene(g_data, s, 1100, 3500)) SKIP("scene photos missing");
    s.depth.setTo(cv::Scalar(450)); /* everything at 0.45 m: a 70 px box would be 60 mm wide */
    det_params p;
    det_params_default(&p, nullptr);
    avb_depth dp = { (const uint16_t *)s.depth.data, s.depth.cols, s.depth.rows, (int)(s.depth.step / 2) };
    det_stats st;
    std::vector<cv::Rect> b = det_ours(*g_env, s.grey, p, &dp, &st);
    NOTE("all at 450 mm: %zu boxes, %u windows, %u levels searched", b.size(), st.windows, st.scales);
    /* at 450 mm only boxes of 120..260 mm = 140..303 px may survive; the 69 px head may not */
    for (const cv::Rect &r : b) {
        NOTE("  box %d,%d %dx%d", r.x, r.y, r.width, r.height);
        CHECK(r.width >= 140 && r.width <= 303);
        CHECK(!s.face_truth.contains((r.tl() + r.br()) / 2) || r.width >= 140);
    }
    CHECK(st.scales_gated >= 20);
    s.depth.setTo(cv::Scalar(0)); /* no readings at all: nothing is searched */
    b = det_ours(*g_env, s.grey, p, &dp, &st);
    CHECK_EQ_INT((int)b.size(), 0);
    CHECK_EQ_INT(st.windows, 0);
}

/* The real webnect frame (Bayer + 11-bit depth, not registered): figures only, plus the
 * invariant that gating never adds boxes. */
TEST(depth_gating_webnect)
{
    need_env();
    cv::Mat grey, depth;
    if (det_load_webnect(g_data, grey, depth)) SKIP("webnect frames missing");
    det_params p;
    det_params_default(&p, nullptr);
    avb_depth dp = { (const uint16_t *)depth.data, depth.cols, depth.rows, (int)(depth.step / 2) };
    det_stats a, b;
    std::vector<cv::Rect> full = det_ours(*g_env, grey, p, nullptr, &a), gated = det_ours(*g_env, grey, p, &dp, &b);
    std::vector<cv::Rect> ref = det_opencv(*g_env, grey);
    for (const cv::Rect &r : full) NOTE("webnect full: %d,%d %dx%d", r.x, r.y, r.width, r.height);
    for (const cv::Rect &r : gated) NOTE("webnect gated: %d,%d %dx%d", r.x, r.y, r.width, r.height);
    NOTE("webnect: opencv %zu, full %zu (%u windows), gated %zu (%u windows, %u levels gated, %u rejected)",
         ref.size(), full.size(), a.windows, gated.size(), b.windows, b.scales_gated, b.rejected_depth);
    CHECK(gated.size() <= full.size());
    CHECK(b.windows < a.windows);
    for (const cv::Rect &r : gated) CHECK(det_best_iou(r, full) >= 0.99);
}

int main(void)
{
    g_data = test_shared_data();
    det_env_open_pair(&g_env, &g_env_lbp);
    static det_env env_st;
    if (det_env_open(env_st, 2000, 1600, "build/test-data/face_cascade_default.bin",
                     "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml") == 0)
        g_env_stumps = &env_st;
    cv::setNumThreads(1);
    RUN(photos_match_opencv);
    RUN(raw_hits_match_opencv);
    RUN(photos_match_opencv_lbp);
    RUN(raw_hits_match_opencv_lbp);
    RUN(raw_hits_match_opencv_stumps);
    RUN(budgeted_sweep_matches_full);
    RUN(depth_gating_synthetic);
    RUN(depth_gating_synthetic_lbp);
    RUN(depth_gating_distances);
    RUN(depth_gating_rejects_wrong_size);
    RUN(depth_gating_webnect);
    return test_summary();
}

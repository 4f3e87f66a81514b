/* SPDX-License-Identifier: Apache-2.0 */
/* bench_hog — time per 640x480 frame of the HOG face detector: ours float path, ours fixed path
 * and dlib's own get_frontal_face_detector (one thread), interleaved in the same run, on the
 * synthetic Kinect-like scene (real LFPW face at 1.1 m) and the webnect frame, without and with
 * upsampling; prints medians, ratios and the boxes found. Figures only (no assertion). Needs
 * ../shared/data and build/models/face_hog.bin. */
#include <dlib/image_processing/frontal_face_detector.h>
#include "det_cv_util.h"
#include <algorithm>
#include <chrono>
#include <fstream>
extern "C" {
#include "detect/hog.h"
#include "../support/test.h"
}

static double now_ms()
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

static double median(std::vector<double> t)
{
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

static void bench(hog *h, dlib::frontal_face_detector &det, const char *name, const cv::Mat &g, int up, int reps)
{
    dlib::array2d<unsigned char> img(g.rows, g.cols);
    for (int y = 0; y < g.rows; y++)
        for (int x = 0; x < g.cols; x++) img[y][x] = g.at<uint8_t>(y, x);
    avb_grey v = { g.data, g.cols, g.rows, (int)g.step };
    hog_params p;
    hog_params_default(&p);
    p.upsample = up;
    hog_box out[64];
    hog_stats st;
    std::vector<double> tf, tq, td;
    int nf = 0, nq = 0, nd = 0;
    for (int r = 0; r < reps; r++) {
        double t0 = now_ms();
        p.path = HOG_FLOAT;
        nf = hog_detect(h, &v, &p, out, 64, &st);
        double t1 = now_ms();
        p.path = HOG_FIXED;
        nq = hog_detect(h, &v, &p, out, 64, &st);
        double t2 = now_ms();
        if (up) {
            dlib::pyramid_down<2> pyr;
            dlib::array2d<unsigned char> big;
            dlib::pyramid_up(img, big, pyr);
            nd = (int)det(big).size();
        } else {
            nd = (int)det(img).size();
        }
        double t3 = now_ms();
        tf.push_back(t1 - t0);
        tq.push_back(t2 - t1);
        td.push_back(t3 - t2);
    }
    const double f = median(tf), q = median(tq), dl = median(td);
    printf("%s %dx%d upsample %d (median of %d; %u levels, %u positions x filters):\n", name, g.cols, g.rows, up, reps,
           st.levels, st.positions);
    printf("  ours float %7.1f ms  (%d boxes)   %.2fx dlib\n", f, nf, f / dl);
    printf("  ours fixed %7.1f ms  (%d boxes)   %.2fx dlib, %.2fx float\n", q, nq, q / dl, q / f);
    printf("  dlib       %7.1f ms  (%d boxes)\n", dl, nd);
}

int main(void)
{
    const char *data = test_shared_data();
    std::ifstream f("build/models/face_hog.bin", std::ios::binary);
    if (!data || !f) {
        printf("bench_hog: skipped (needs ../shared/data and build/models/face_hog.bin)\n");
        return 0;
    }
    std::vector<uint8_t> blob((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    static std::vector<unsigned char> mem(1u << 20);
    avb_arena a;
    avb_arena_init(&a, "bench hog model", mem.data(), mem.size());
    hog_model *m;
    if (hog_model_load(blob.data(), blob.size(), "face_hog.bin", &a, &m)) return 1;
    static std::vector<unsigned char> mem2(hog_arena_bytes(m, 640, 480, 1) + 4096);
    avb_arena b;
    avb_arena_init(&b, "bench hog", mem2.data(), mem2.size());
    hog *h;
    if (hog_init(m, &b, 640, 480, 1, &h)) return 1;
    dlib::frontal_face_detector det = dlib::get_frontal_face_detector();
    det_scene s;
    if (det_make_scene(data, s, 1100, 3500) == 0) {
        bench(h, det, "synthetic Kinect scene", s.grey, 0, 15);
        bench(h, det, "synthetic Kinect scene", s.grey, 1, 5);
    }
    cv::Mat wg, wd;
    if (det_load_webnect(data, wg, wd) == 0) bench(h, det, "webnect frame", wg, 0, 15);
    return 0;
}

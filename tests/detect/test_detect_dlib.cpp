/* SPDX-License-Identifier: Apache-2.0 */
/* test_detect_dlib — checks det_box_to_dlib against the box the landmark model was trained
 * on: dlib's own HOG face detector (get_frontal_face_detector, no upsampling) on the shared
 * photos. For every HOG face that our detector also finds, the converted box must overlap the
 * HOG box better than the raw Haar box does, and well in absolute terms. */
#include <dlib/image_processing/frontal_face_detector.h>
#include "det_cv_util.h"
#include <algorithm>
extern "C" {
#include "../support/test.h"
}

static det_env *g_env, *g_env_lbp;
static const char *g_data;


static void box_conversion(det_env *env, int min_pairs)
{
    if (!g_data) SKIP("../shared/data is absent");
    if (!env) SKIP("the blob or the OpenCV cascade is missing");
    dlib::frontal_face_detector hog = dlib::get_frontal_face_detector();
    det_params p;
    det_params_default(&p, nullptr);
    int pairs = 0, better = 0;
    double iou_raw = 0, iou_conv = 0, dx = 0, dy = 0, ds = 0;
    std::vector<double> vdx, vdy, vds;
    for (const char *ph : det_photos) {
        if (!strcmp(ph, DET_PHOTO_NO_FACE)) continue; /* the pairs need faces */
        cv::Mat g = cv::imread(std::string(g_data) + "/faces/" + ph, cv::IMREAD_GRAYSCALE);
        if (g.empty()) { CHECK(0); continue; }
        dlib::array2d<unsigned char> img(g.rows, g.cols);
        for (int y = 0; y < g.rows; y++)
            for (int x = 0; x < g.cols; x++) img[y][x] = g.at<uint8_t>(y, x);
        std::vector<dlib::rectangle> dets = hog(img);
        std::vector<det_box> out(256);
        det_reset_sweep(env->det);
        det_stats st;
        int n = det_detect_mat(env->det, g, nullptr, &p, out.data(), 256, &st);
        for (const dlib::rectangle &r : dets) {
            cv::Rect h((int)r.left(), (int)r.top(), (int)r.width(), (int)r.height());
            int best = -1;
            double bi = 0;
            for (int i = 0; i < n; i++) {
                det_box c;
                det_box_to_dlib(env->model, &out[i], &c);
                double v = det_iou(h, det_rect(c));
                if (v > bi) { bi = v; best = i; }
            }
            if (best < 0 || bi < 0.3) continue; /* a face only one of the two detectors finds */
            det_box c;
            det_box_to_dlib(env->model, &out[best], &c);
            double a = det_iou(h, det_rect(out[best])), b = det_iou(h, det_rect(c));
            pairs++;
            better += b > a;
            iou_raw += a;
            iou_conv += b;
            vdx.push_back((double)(h.x - out[best].x) / out[best].w);
            vdy.push_back((double)(h.y - out[best].y) / out[best].h);
            vds.push_back((double)h.width / out[best].w);
            dx += (double)(h.x - out[best].x) / out[best].w;
            dy += (double)(h.y - out[best].y) / out[best].h;
            ds += (double)h.width / out[best].w;
        }
    }
    if (pairs) {
        NOTE("%d faces found by both: mean IoU with the HOG box, raw Haar %.3f, converted %.3f (better on %d)",
             pairs, iou_raw / pairs, iou_conv / pairs, better);
        NOTE("mean HOG box relative to Haar: dx %+.3f w, dy %+.3f h, scale %.3f",
             dx / pairs, dy / pairs, ds / pairs);
        std::sort(vdx.begin(), vdx.end());
        std::sort(vdy.begin(), vdy.end());
        std::sort(vds.begin(), vds.end());
        NOTE("median: dx %+.3f w, dy %+.3f h, scale %.3f; scale quartiles %.3f..%.3f", vdx[pairs / 2], vdy[pairs / 2],
             vds[pairs / 2], vds[pairs / 4], vds[3 * pairs / 4]);
    }
    CHECK(pairs >= min_pairs);
    CHECK(iou_conv > iou_raw);
    CHECK(pairs && iou_conv / pairs >= 0.80);
    CHECK(better * 4 >= pairs * 3); /* the conversion helps on at least 75% of the faces */
}
TEST(dlib_box_conversion) { box_conversion(g_env, 40); }
TEST(dlib_box_conversion_lbp) { box_conversion(g_env_lbp, 25); }

int main(void)
{
    g_data = test_shared_data();
    det_env_open_pair(&g_env, &g_env_lbp);
    cv::setNumThreads(1);
    RUN(dlib_box_conversion);
    RUN(dlib_box_conversion_lbp);
    return test_summary();
}

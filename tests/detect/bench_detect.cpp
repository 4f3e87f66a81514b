/* SPDX-License-Identifier: Apache-2.0 */
/* bench_detect — time per 640x480 frame: our full search, our depth-gated search and OpenCV's
 * detectMultiScale (same cascade, scaleFactor 1.1, minNeighbors 3; 1 thread, and OpenCV's
 * default thread count for reference), the same for the LBP cascade (lbpcascade_frontalface_
 * improved), measured in the same run on the synthetic Kinect-like
 * scene (real LFPW face at 1.1 m on a depth scene) and, if present, the webnect frame.
 * Prints figures only. Needs ../shared/data and build/models/face_cascade.bin. */
#include "det_cv_util.h"
#include <algorithm>
#include <chrono>
#include <cstdint>

static double now_ms()
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

static double median(std::vector<double> t)
{
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

static void bench_frame(det_env &e, det_env *lbp, const char *name, const cv::Mat &grey, const cv::Mat &depth,
                        int reps)
{
    det_params p;
    det_params_default(&p, nullptr);
    avb_depth dp = { (const uint16_t *)depth.data, depth.cols, depth.rows, (int)(depth.step / 2) };
    det_stats sf, sg;
    size_t nf = 0, ng = 0, nc = 0;
    /* Interleaved: each repetition runs all four, so load from other processes hits all alike. */
    std::vector<double> tf, tg, tc1, tcn;
    for (int r = 0; r < reps; r++) {
        double t0 = now_ms();
        nf = det_ours(e, grey, p, nullptr, &sf).size();
        double t1 = now_ms();
        ng = det_ours(e, grey, p, &dp, &sg).size();
        double t2 = now_ms();
        cv::setNumThreads(1);
        nc = det_opencv(e, grey).size();
        double t3 = now_ms();
        cv::setNumThreads(-1);
        det_opencv(e, grey);
        double t4 = now_ms();
        tf.push_back(t1 - t0);
        tg.push_back(t2 - t1);
        tc1.push_back(t3 - t2);
        tcn.push_back(t4 - t3);
    }
    printf("%s (%dx%d, median of %d):\n", name, grey.cols, grey.rows, reps);
    printf("  ours full search      %8.2f ms  %7u windows  %2u levels  %zu faces\n", median(tf), sf.windows, sf.scales, nf);
    printf("  ours depth-gated      %8.2f ms  %7u windows  %2u levels  %zu faces  (%u windows, %u levels gated)\n",
           median(tg), sg.windows, sg.scales, ng, sg.windows_gated, sg.scales_gated);
    printf("  opencv 1 thread       %8.2f ms                              %zu faces\n", median(tc1), nc);
    printf("  opencv %d threads     %8.2f ms\n", cv::getNumThreads(), median(tcn));
    if (lbp) {
        det_params_default(&p, lbp->model); /* the LBP box is tighter: its own size range */
        std::vector<double> tl, tlg, tlc;
        det_stats sl, slg;
        size_t nl = 0, nlg = 0, nlc = 0;
        for (int r = 0; r < reps; r++) {
            double t0 = now_ms();
            nl = det_ours(*lbp, grey, p, nullptr, &sl).size();
            double t1 = now_ms();
            nlg = det_ours(*lbp, grey, p, &dp, &slg).size();
            double t2 = now_ms();
            cv::setNumThreads(1);
            nlc = det_opencv(*lbp, grey).size();
            tl.push_back(t1 - t0);
            tlg.push_back(t2 - t1);
            tlc.push_back(now_ms() - t2);
        }
        printf("  LBP ours full search  %8.2f ms  %7u windows  %2u levels  %zu faces\n", median(tl), sl.windows,
               sl.scales, nl);
        printf("  LBP ours depth-gated  %8.2f ms  %7u windows  %2u levels  %zu faces\n", median(tlg), slg.windows,
               slg.scales, nlg);
        printf("  LBP opencv 1 thread   %8.2f ms                              %zu faces\n", median(tlc), nlc);
    }
    det_params_default(&p, nullptr);
    p.window_budget = 20000;
    det_stats sb;
    std::vector<det_box> out(64);
    det_reset_sweep(e.det);
    int calls = 0;
    double worst = 0;
    do {
        double t0 = now_ms();
        det_detect_mat(e.det, grey, nullptr, &p, out.data(), 64, &sb);
        worst = std::max(worst, now_ms() - t0);
        calls++;
    } while (!sb.sweep_done && calls < 1000);
    printf("  ours budget 20000     %8.2f ms worst call, full sweep over %d calls\n", worst, calls);
}

int main()
{
    const char *data = getenv("AVATARBOX_SHARED_DATA");
    std::string d = data && *data ? data : "../shared/data";
    det_env e;
    if (det_env_open(e, 640, 480)) {
        printf("bench_detect: model or cascade missing, nothing measured\n");
        return 0;
    }
    det_scene s;
    if (det_make_scene(d, s, 1100, 3500)) {
        printf("bench_detect: %s/faces missing, nothing measured\n", d.c_str());
        return 0;
    }
    static det_env el;
    det_env *lbp = det_env_open(el, 640, 480, DET_LBP_MODEL_PATH, DET_LBP_XML_PATH) == 0 ? &el : nullptr;
    bench_frame(e, lbp, "synthetic Kinect scene, head at 1100 mm, wall 3500 mm", s.grey, s.depth, 9);
    cv::Mat wg, wd;
    if (det_load_webnect(d, wg, wd) == 0)
        bench_frame(e, lbp, "webnect Kinect frame (real; depth not registered)", wg, wd, 5);
    return 0;
}

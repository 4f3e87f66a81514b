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
#include <ctime>
#include "../faces/dump_seq.h"
extern "C" {
#include "faces/faces.h"
#include "../support/faces_fixture.h"
#include "preprocess/preprocess.h"
}

static double now_ms()
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/* CPU time of this thread (the Kinect section: a loaded shared machine preempts, CPU time
 * holds better; OpenCV runs with 1 thread, in this thread too) */
static double cpu_ms()
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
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

/* ---- Kinect frames as the loop sees them: depth proposals against the full-frame search ---- */

struct faces_mem { void *p = nullptr; ~faces_mem() { free(p); } };

static struct faces *open_faces(faces_mem &mem, int detector)
{
    struct faces_settings s;
    tfx_faces_settings(&s, detector, "build");
    static struct avb_arena a;
    struct faces *f = nullptr;
    return tfx_faces_open(&s, 640, 480, "bench faces", &a, &mem.p, &f) ? nullptr : f;
}

static uint8_t k_rgb[640 * 480 * 3], k_luma[640 * 480], k_avg[640 * 480];
static uint16_t k_depth[640 * 480];
static struct ds_seq k_seq;
static struct faces_out k_out;

/* Per frame (median over `frames` frames with depth): the proposals alone (every person tracked:
 * the steady state), the proposals and a narrow search of every one (nobody tracked yet), the
 * full-frame depth-gated sweep, one budgeted full-frame slice of 20000 windows (the former
 * per-frame cost while a slot was free) and OpenCV's detectMultiScale (1 thread). */
static void bench_kinect(det_env &e, const char *dir, const char *what, int frames)
{
    faces_mem mem;
    struct faces *f = open_faces(mem, FACES_DET_HAAR);
    if (!f || ds_open(&k_seq, dir)) { printf("%s: %s absent, not measured\n", what, dir); return; }
    det_params p;
    det_params_default(&p, nullptr);
    std::vector<double> tp, ts, tf, tb, tc;
    int have = 0, got = 0, nprop = 0, nfound = 0, nfull = 0, ncv = 0;
    uint32_t wscan = 0, wfull = 0;
    for (int i = 0; i < k_seq.n && got < frames; i++) {
        if (ds_entry(&k_seq, i, k_rgb, k_depth, &have) <= 0 || !have) continue;
        got++;
        pre_rgb_to_luma(k_rgb, k_luma, 640 * 480);
        cv::Mat grey(480, 640, CV_8UC1, k_luma);
        const avb_grey gl = { k_luma, 640, 480, 640 };
        const avb_depth dv = { k_depth, 640, 480, 640 };
        struct det_proposal pr[DET_MAX_PROPOSALS];
        struct det_box boxes[16];
        struct det_stats st;
        double t0 = cpu_ms();
        int n = faces_proposals(f, &dv, pr, DET_MAX_PROPOSALS);
        double t1 = cpu_ms();
        for (int k = 0; k < n; k++) {
            nfound += faces_scan_proposal(f, &gl, &dv, &pr[k], 0, boxes, 16, &st) > 0;
            wscan += st.windows;
        }
        double t2 = cpu_ms();
        det_stats sf;
        nfull += (int)det_ours(e, grey, p, &dv, &sf).size();
        wfull += sf.windows;
        double t3 = cpu_ms();
        det_params pb = p;
        pb.window_budget = 20000;
        det_reset_sweep(e.det);
        det_detect(e.det, &gl, &dv, &pb, boxes, 16, &st);
        double t4 = cpu_ms();
        cv::setNumThreads(1);
        ncv += (int)det_opencv(e, grey).size();
        double t5 = cpu_ms();
        nprop += n;
        tp.push_back(t1 - t0);
        ts.push_back(t2 - t0);
        tf.push_back(t3 - t2);
        tb.push_back(t4 - t3);
        tc.push_back(t5 - t4);
    }
    if (!got) { printf("%s: no frame with depth\n", what); return; }
    printf("%s (640x480 with registered depth, CPU time, median of %d frames):\n", what, got);
    printf("  proposals only (every person tracked)  %7.3f ms  %.1f proposals per frame\n", median(tp), (double)nprop / got);
    printf("  proposals + search of each (entering)   %7.3f ms  %6u windows per frame, a face in %d of %d regions\n", median(ts),
           wscan / (unsigned)got, nfound, nprop);
    printf("  ours full-frame depth-gated sweep      %8.2f ms  %6u windows per frame, %.1f faces\n", median(tf), wfull / (unsigned)got,
           (double)nfull / got);
    printf("  ours one budgeted slice (20000 windows) %7.2f ms  (the former cost of every frame with a free slot)\n", median(tb));
    printf("  opencv 1 thread (full frame)           %8.2f ms  %.1f faces\n", median(tc), (double)ncv / got);
}

/* The bottom-right quarter (four-person scene) or the whole frame (one person) hidden until
 * frame `enter`: the backdrop colour and the wall's depth. */
static void hide(int x0, int y0)
{
    for (int y = y0; y < 480; y++)
        for (int x = x0; x < 640; x++) {
            uint8_t *q = k_rgb + ((size_t)y * 640 + x) * 3;
            q[0] = 78; q[1] = 84; q[2] = 92;
            if (k_depth[(size_t)y * 640 + x]) k_depth[(size_t)y * 640 + x] = 2600;
        }
}

/* Frames from a face entering (frame `enter`) to its first landmarks (an accepted track there). */
static int frames_to_landmarks(const char *dir, int quadrant, int use_depth, int detector)
{
    faces_mem mem;
    struct faces *f = open_faces(mem, detector);
    if (!f || ds_open(&k_seq, dir)) return -1;
    const int enter = 45;
    int have = 0, video = 0;
    for (int i = 0; i < k_seq.n; i++) {
        if (ds_entry(&k_seq, i, k_rgb, k_depth, &have) <= 0) continue;
        if (video < enter) hide(quadrant ? 320 : 0, quadrant ? 240 : 0);
        pre_rgb_to_luma(k_rgb, k_luma, 640 * 480);
        pre_rgb_to_avg(k_rgb, k_avg, 640 * 480);
        const avb_grey gl = { k_luma, 640, 480, 640 }, ga = { k_avg, 640, 480, 640 };
        const avb_depth dv = { have && use_depth ? k_depth : nullptr, 640, 480, 640 };
        int n = faces_frame(f, &gl, &ga, &dv, (uint64_t)video * 33333333ull, &k_out);
        for (int k = 0; k < n && video >= enter; k++) {
            const lm_box &b = k_out.face[k].box;
            int cx = (b.left + b.right) / 2, cy = (b.top + b.bottom) / 2;
            if (k_out.face[k].state == TRK_ACTIVE && (!quadrant || (cx >= 320 && cy >= 240))) return video - enter;
        }
        video++;
    }
    return -1;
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
    bench_kinect(e, "build/test-data/track/scene4-dump", "Kinect: four-person scene (loop4-150)", 15);
    bench_kinect(e, "build/test-data/faces/default-dump", "Kinect: default scene", 15);
    printf("frames from a face entering to its first landmarks (30 fps; -1: not found):\n");
    printf("  Kinect, four-person scene, the fourth person: %d; default scene: %d (depth proposals)\n",
           frames_to_landmarks("build/test-data/track/scene4-dump", 1, 1, FACES_DET_HAAR),
           frames_to_landmarks("build/test-data/faces/default-dump", 0, 1, FACES_DET_HAAR));
    printf("  RGB only, default scene: HOG %d, Haar %d (the schedule allows 10)\n",
           frames_to_landmarks("build/test-data/faces/default-dump", 0, 0, FACES_DET_HOG),
           frames_to_landmarks("build/test-data/faces/default-dump", 0, 0, FACES_DET_HAAR));
    return 0;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* bench_loop.c — the appliance loop as it runs: a capture through the replay shim at the recorded
 * pace (30 + 30 frames/s), our libusb backend, the driver, the processing thread and every stage,
 * with the CPU time of each stage measured on the processing thread (CLOCK_THREAD_CPUTIME_ID around
 * the stage calls, wrapped at link time: -Wl,--wrap=..., no change to the stages).
 *
 *   bench_loop CAPTURE FRAMES [SKIP]     (SKIP first depth frames not counted: start, first detection)
 * Prints "key value" lines (tests/bench/bench_report.sh turns them into docs/performance.md):
 *   <stage>_us_per_frame   thread CPU per video frame (depth preprocess per depth frame)
 *   lm_us_per_fit          one landmark fit in the loop (the figure bench_landmarks gives out of it)
 *   processing_us_per_frame, process_us_per_frame  CPU of the processing thread / the whole process
 *                          (event thread and shim included) per video frame in the counted window
 *   latency_p50_us ...     last USB packet of the video frame handled -> its result published
 *   waits_per_s, faces, fits_per_frame, rss_kb (VmHWM), first_result_ms (process start -> first result)
 * Re-executes itself under build/libusb-replay.so. Asserts nothing. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include "app/appliance.h"
#include "app/replay_exec.h"
#include "blend/blend_eval.h"
#include "core/clock.h"
#include "core/log.h"
#include "faces/faces.h"
#include "landmarks/landmarks.h"
#include "pose/pose.h"
#include "preprocess/preprocess.h"

enum { S_PRE_DEPTH, S_PRE_VIDEO, S_FACES, S_LM, S_POSE, S_BLEND, S_N };
static const char *const stage_name[S_N] = { "pre_depth", "pre_video", "faces", "landmarks", "pose", "blend" };
static double stage_us[S_N];
static long stage_calls[S_N];
static int counting;

static double thread_us(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec * 1e6 + t.tv_nsec / 1e3;
}
static void account(int s, double t0)
{
    if (!counting) return;
    stage_us[s] += thread_us() - t0;
    stage_calls[s]++;
}

int __real_pre_depth_frame(struct pre_ctx *p, const struct kin_frame *f);
int __wrap_pre_depth_frame(struct pre_ctx *p, const struct kin_frame *f);
int __wrap_pre_depth_frame(struct pre_ctx *p, const struct kin_frame *f)
{
    double t0 = thread_us();
    int r = __real_pre_depth_frame(p, f);
    account(S_PRE_DEPTH, t0);
    return r;
}
int __real_pre_video_frame(struct pre_ctx *p, const struct kin_frame *f);
int __wrap_pre_video_frame(struct pre_ctx *p, const struct kin_frame *f);
int __wrap_pre_video_frame(struct pre_ctx *p, const struct kin_frame *f)
{
    double t0 = thread_us();
    int r = __real_pre_video_frame(p, f);
    account(S_PRE_VIDEO, t0);
    return r;
}
int __real_faces_frame(struct faces *f, const struct avb_grey *luma, const struct avb_grey *avg,
                       const struct avb_depth *depth, uint64_t t_ns, struct faces_out *out);
int __wrap_faces_frame(struct faces *f, const struct avb_grey *luma, const struct avb_grey *avg,
                       const struct avb_depth *depth, uint64_t t_ns, struct faces_out *out);
int __wrap_faces_frame(struct faces *f, const struct avb_grey *luma, const struct avb_grey *avg,
                       const struct avb_depth *depth, uint64_t t_ns, struct faces_out *out)
{
    double t0 = thread_us();
    int r = __real_faces_frame(f, luma, avg, depth, t_ns, out);
    account(S_FACES, t0);
    return r;
}
int __real_lm_fit_fixed(const struct lm_model *m, const struct avb_grey *img, const struct lm_box *box, struct lm_shape *out);
int __wrap_lm_fit_fixed(const struct lm_model *m, const struct avb_grey *img, const struct lm_box *box, struct lm_shape *out);
int __wrap_lm_fit_fixed(const struct lm_model *m, const struct avb_grey *img, const struct lm_box *box, struct lm_shape *out)
{
    double t0 = thread_us();
    int r = __real_lm_fit_fixed(m, img, box, out);
    account(S_LM, t0);
    return r;
}
int __real_pose_estimate(const struct pose_model *m, const struct pose_params *p, const struct pose_camera *c,
                         const struct lm_px_q8 *pts, const struct avb_depth *depth, struct pose_result *out);
int __wrap_pose_estimate(const struct pose_model *m, const struct pose_params *p, const struct pose_camera *c,
                         const struct lm_px_q8 *pts, const struct avb_depth *depth, struct pose_result *out);
int __wrap_pose_estimate(const struct pose_model *m, const struct pose_params *p, const struct pose_camera *c,
                         const struct lm_px_q8 *pts, const struct avb_depth *depth, struct pose_result *out)
{
    double t0 = thread_us();
    int r = __real_pose_estimate(m, p, c, pts, depth, out);
    account(S_POSE, t0);
    return r;
}
int __real_blend_eval_faces(struct blend_eval *e, int n_faces);
int __wrap_blend_eval_faces(struct blend_eval *e, int n_faces);
int __wrap_blend_eval_faces(struct blend_eval *e, int n_faces)
{
    double t0 = thread_us();
    int r = __real_blend_eval_faces(e, n_faces);
    account(S_BLEND, t0);
    return r;
}

#define MAXLAT 8192
static uint32_t lat_us[MAXLAT];
static int nlat;
static uint32_t depth_seen, video_counted, skip_frames, faces_sum;
static double proc0_us, thread0_us, proc_us, thread_us_total;
static uint64_t wall0_ns, wall_ns, t_exec_ns, first_result_ns;
static uint32_t waits0;
static struct avb_app app;

static double process_us(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e6 + ru.ru_utime.tv_usec + ru.ru_stime.tv_usec;
}
static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

static void on_depth(void *ctx, const struct kin_frame *f, const struct pre_depth *d)
{
    (void)ctx; (void)f; (void)d;
    if (++depth_seen == skip_frames) { /* start of the counted window */
        counting = 1;
        proc0_us = process_us();
        thread0_us = thread_us();
        wall0_ns = avb_now_ns();
        waits0 = app.stats.waits;
    }
}

static void on_result(void *ctx, const struct rn_result *res)
{
    (void)ctx;
    uint64_t now = avb_now_ns();
    if (!first_result_ns) first_result_ns = now;
    if (!counting) return;
    video_counted++;
    faces_sum += (uint32_t)res->faces.n;
    /* the video frame's last packet was handled at t_ready_ns; res->t_ns is when it reached the runner */
    (void)res;
    proc_us = process_us() - proc0_us;
    thread_us_total = thread_us() - thread0_us;
    wall_ns = now - wall0_ns;
}

static uint64_t video_ready_ns;
static void on_video(void *ctx, const struct kin_frame *f, const struct pre_video *v)
{
    (void)ctx; (void)v;
    video_ready_ns = f->info->t_ready_ns;
}

/* on_result runs after on_video of the same frame: the latency closes there */
static void on_result_lat(void *ctx, const struct rn_result *res)
{
    on_result(ctx, res);
    if (counting && nlat < MAXLAT && video_ready_ns) lat_us[nlat++] = (uint32_t)((avb_now_ns() - video_ready_ns) / 1000);
}

static long vm_hwm_kb(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long kb = -1;
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "VmHWM:", 6)) kb = strtol(line + 6, NULL, 10);
    if (f) fclose(f);
    return kb;
}

int main(int argc, char **argv)
{
    if (argc < 3) { fprintf(stderr, "usage: bench_loop CAPTURE FRAMES [SKIP]\n"); return 2; }
    if (!avb_replay_active()) {
        char lib[PATH_MAX], t[32];
        if (!realpath("build/libusb-replay.so", lib)) { fprintf(stderr, "bench_loop: build/libusb-replay.so missing\n"); return 1; }
        setenv("AVATARBOX_REPLAY_LIB", lib, 1);
        snprintf(t, sizeof t, "%llu", (unsigned long long)avb_now_ns());
        setenv("AVB_BENCH_T0_NS", t, 1); /* start-up is counted from here, the re-exec included */
        avb_replay_exec(argv[1], "1", argv);
        return 1;
    }
    t_exec_ns = strtoull(getenv("AVB_BENCH_T0_NS") ? getenv("AVB_BENCH_T0_NS") : "0", NULL, 10);
    uint32_t frames = (uint32_t)strtoul(argv[2], NULL, 10);
    skip_frames = argc > 3 ? (uint32_t)strtoul(argv[3], NULL, 10) : 30;
    avb_log_set_level(AVB_LOG_WARN);
    static struct avb_settings s;
    if (avb_settings_load(&s, NULL)) return 1;
    s.run.max_frames = (int)frames;
    s.run.stats_interval_ms = 1000;
    s.run.idle_timeout_ms = 1500;
    s.kinect.led = AVB_LED_KEEP;
    struct avb_app_hooks hooks = { NULL, on_depth, on_video, on_result_lat };
    int r = avb_app_open(&app, &s, NULL);
    if (!r) r = avb_app_run(&app, &hooks, 0);
    uint32_t waits = app.stats.waits - waits0;
    avb_app_close(&app);
    if (r && r != -ENODEV) return 1;
    if (!video_counted) { fprintf(stderr, "bench_loop: no frame in the counted window\n"); return 1; }
    printf("video_frames %u\nfaces_per_frame %.2f\n", video_counted, (double)faces_sum / video_counted);
    for (int k = 0; k < S_N; k++) {
        double per = k == S_PRE_DEPTH ? (stage_calls[k] ? stage_us[k] / stage_calls[k] : 0) : stage_us[k] / video_counted;
        printf("%s_us_per_frame %.1f\n", stage_name[k], per);
    }
    printf("lm_us_per_fit %.1f\nfits_per_frame %.2f\n", stage_calls[S_LM] ? stage_us[S_LM] / stage_calls[S_LM] : 0.0,
           (double)stage_calls[S_LM] / video_counted);
    printf("pose_us_per_face %.1f\n", stage_calls[S_POSE] ? stage_us[S_POSE] / stage_calls[S_POSE] : 0.0);
    printf("processing_us_per_frame %.1f\nprocess_us_per_frame %.1f\n", thread_us_total / video_counted, proc_us / video_counted);
    printf("wall_s %.3f\nwaits_per_s %.1f\n", wall_ns / 1e9, wall_ns ? waits / (wall_ns / 1e9) : 0.0);
    qsort(lat_us, (size_t)nlat, sizeof lat_us[0], cmp_u32);
    if (nlat)
        printf("latency_p50_us %u\nlatency_p99_us %u\nlatency_max_us %u\n", lat_us[nlat / 2],
               lat_us[(int)(nlat * 0.99)], lat_us[nlat - 1]);
    printf("rss_kb %ld\n", vm_hwm_kb());
    if (t_exec_ns && first_result_ns > t_exec_ns) printf("first_result_ms %.1f\n", (first_result_ns - t_exec_ns) / 1e6);
    return 0;
}

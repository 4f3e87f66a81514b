/* SPDX-License-Identifier: Apache-2.0 */
/* test_loop_alloc.c — the appliance loop allocates nothing once it runs: 300 depth frames (and their
 * Bayer frames) stream from a capture through the replay shim, our libusb backend, the Kinect driver,
 * the frame rings, the preprocess stage, the face stages (detection, landmarks, tracking, pose) and
 * the statistics log, with every heap entry point of the
 * process counted (tests/support/alloc_count.c interposes malloc, calloc, realloc, free,
 * posix_memalign, aligned_alloc, ... for every thread and every shared object, the shim included).
 * A control case does one fopen() inside the loop and must be caught, so "0" means something.
 * The binary re-executes itself under build/libusb-replay.so (AVATARBOX_REPLAY_LIB) at the recorded
 * pace (about 11 s), so the event and processing threads run as they do on a device. */
#include "../support/test.h"
#include "../support/alloc_count.h"
#include "../support/replay_fixture.h"
#include <errno.h>
#include <limits.h>
#include <unistd.h>
#include "app/appliance.h"
#include "blend/blend_eval.h"
#include "app/replay_exec.h"
#include "core/log.h"

/* test_loop_alloc4.c builds this file again for four people in the frame. */
#ifndef FRAMES
#define FRAMES 300
#define CAPTURE "build/test-data/loop-310.pcap"
#define FACES 1
#endif

struct loop_probe {
    uint32_t depth, video;
    uint32_t face_frames, max_faces; /* frames with at least one tracked face; most faces at once */
    uint32_t max_id;                 /* track ids used (they count up from 1) */
    int mesh_checked, mesh_active;   /* the blend stage's mesh, checked once against the double reference */
    double mesh_err_mm;
    uint32_t arm_at, disarm_at;      /* the counted window, in the depth stream's frame numbers */
    int armed, disarmed;
    uint32_t window_depth;           /* depth frames processed inside the window */
    int leak_once;           /* control: allocate inside the loop */
    struct alloc_counts counts;
    long allocations;
};

static void on_depth(void *ctx, const struct kin_frame *f, const struct pre_depth *d)
{
    struct loop_probe *p = ctx;
    (void)d;
    p->depth++;
    /* The window is set in the device's frame numbers, not in frames processed: on a loaded
     * machine the loop skips frames (counted "skipped behind") and the window still closes. */
    uint32_t seq = f->info->frame_seq;
    if (!p->armed && seq >= p->arm_at) { alloc_count_arm(); p->armed = 1; }
    if (p->armed && !p->disarmed) {
        p->window_depth++;
        if (p->leak_once && p->window_depth == 3) {
            FILE *x = fopen("/proc/self/stat", "r");   /* stdio allocates its FILE and buffer */
            if (x) fclose(x);
        }
        if (seq >= p->disarm_at) {
            alloc_count_disarm();
            alloc_count_get(&p->counts);
            p->allocations = alloc_count_allocations();
            p->disarmed = 1;
        }
    }
}

static void on_video(void *ctx, const struct kin_frame *f, const struct pre_video *v)
{
    struct loop_probe *p = ctx;
    (void)f; (void)v;
    p->video++;
}

static struct avb_app app;

static void on_result(void *ctx, const struct rn_result *res)
{
    struct loop_probe *p = ctx;
    const struct faces_out *fo = &res->faces;
    if (fo->n > 0) p->face_frames++;
    if ((uint32_t)fo->n > p->max_faces) p->max_faces = (uint32_t)fo->n;
    for (int i = 0; i < fo->n; i++)
        if (fo->face[i].id > p->max_id) p->max_id = fo->face[i].id;
    /* once, outside the counted window: the loop's fixed-point avatar mesh of face 0 against the
     * double reference with the same weights */
    const struct blend_basis *b = rn_blend_basis(app.rn);
    if (b && res->meshes > 0 && p->disarmed && !p->mesh_checked) {
        static double w[BLEND_MAX_TARGETS], ref[BLEND_MAX_VERTICES * 3];
        const int16_t *wq = rn_blend_weights(app.rn, 0);
        int active = 0;
        for (int t = 0; t < b->n_targets; t++) { w[t] = wq[t] / 32768.0; active += wq[t] != 0; }
        blend_eval_ref(b, w, ref);
        const int32_t *v = rn_blend_mesh(app.rn, 0);
        double worst = 0;
        for (int k = 0; k < b->n_vertices * 3; k++) {
            double d = fabs(v[k] / 1024.0 - ref[k]);
            if (d > worst) worst = d;
        }
        p->mesh_err_mm = worst;
        p->mesh_active = active;
        p->mesh_checked = 1;
    }
}

static int run_loop(struct loop_probe *p, uint32_t frames)
{
    static struct avb_settings s;
    if (avb_settings_load(&s, NULL)) return -EINVAL;
    s.run.max_frames = (int)frames + 4;   /* a few frames after the counted window (mesh check) */
    s.run.stats_interval_ms = 500;   /* the statistics line runs inside the counted window too */
    s.run.idle_timeout_ms = 3000;
    s.kinect.led = AVB_LED_KEEP;
    struct avb_app_hooks hooks = { p, on_depth, on_video, on_result };
    p->arm_at = 2;                   /* after the first frame: init and stream start are done */
    p->disarm_at = p->arm_at + frames;
    int r = avb_app_open(&app, &s, NULL);
    if (!r) r = avb_app_run(&app, &hooks, 1);
    avb_app_close(&app);
    return r;
}

/* AVB_LOOP_SLOW=1 (make check-sanitize: ASan, valgrind): the loop runs many times slower, so frames
 * are skipped and the depth paired with a video frame is older than the face stages accept: the
 * frame and face counts are not checked. Under valgrind the allocator is valgrind's own, so the
 * allocation counts are not visible either (memcheck judges the run); under ASan they are exact. */
#if defined(__has_include)
#if __has_include(<valgrind/valgrind.h>)
#include <valgrind/valgrind.h>
#endif
#endif
#ifndef RUNNING_ON_VALGRIND
#define RUNNING_ON_VALGRIND 0
#endif
static int slow_tool(void) { return getenv("AVB_LOOP_SLOW") != NULL; }
static int counts_visible(void) { return !RUNNING_ON_VALGRIND; }

TEST(loop_frames_allocate_nothing)
{
    struct loop_probe p = { 0 };
    int r = run_loop(&p, FRAMES);
    CHECK_EQ_INT(r, 0);
    if (slow_tool()) {
        NOTE("under a slow tool: %u depth and %u video frames, %u with a face; while armed: %ld allocations, %ld frees",
             p.depth, p.video, p.face_frames, p.allocations, p.counts.free);
        CHECK(p.depth >= 30);
        if (counts_visible()) { CHECK_EQ_INT(p.allocations, 0); CHECK_EQ_INT(p.counts.free, 0); }
        return;
    }
    CHECK(p.disarmed);
    CHECK(p.window_depth >= FRAMES / 2);  /* most of the window processed, even on a loaded machine */
    NOTE("%u depth and %u video frames, %u depth frames of %d in the counted window; while armed: malloc %ld calloc %ld realloc %ld posix_memalign %ld "
         "aligned_alloc %ld memalign %ld free %ld", p.depth, p.video, p.window_depth, FRAMES, p.counts.malloc, p.counts.calloc,
         p.counts.realloc, p.counts.posix_memalign, p.counts.aligned_alloc, p.counts.memalign, p.counts.free);
    NOTE("face stages: a face tracked in %u video frames, at most %u at once, %u track ids", p.face_frames, p.max_faces,
         p.max_id);
    CHECK(p.face_frames + 15 >= p.video);   /* the face(s) tracked all along after the first sweep (half a second) */
    CHECK_EQ_INT(p.max_faces, FACES);
    NOTE("blend stage: face 0's mesh vs the double reference: %.5f mm worst (%d targets active)", p.mesh_err_mm, p.mesh_active);
    CHECK(p.mesh_checked);
    CHECK(p.mesh_err_mm < 0.01);
    CHECK_EQ_INT(p.allocations, 0);
    CHECK_EQ_INT(p.counts.free, 0);
}

#if FACES == 1
TEST(control_an_allocation_in_the_loop_is_caught)
{
    if (!counts_visible()) SKIP("under valgrind the allocator is valgrind's own: counts are not visible");
    struct loop_probe p = { .leak_once = 1 };
    int r = run_loop(&p, 20);
    CHECK_EQ_INT(r, 0);
    NOTE("control: %ld allocations seen", p.allocations);
    CHECK(p.allocations >= 1);
}
#endif

int main(int argc, char **argv)
{
    (void)argc;
    const char *cap = getenv("AVB_LOOP_CAPTURE");
    if (!cap) cap = CAPTURE;
    /* Half the recorded pace: the threads run as on a device, with twice the time per frame,
     * so a loaded machine still processes every frame of the counted window (the proof is
     * about allocations, not speed; make bench measures speed). */
    if (test_replay_setup(cap, "0.5", argv)) return 1;
    NOTE("%d frames of %s, %d face(s) expected", FRAMES, cap, FACES);
    RUN(loop_frames_allocate_nothing);
#if FACES == 1
    RUN(control_an_allocation_in_the_loop_is_caught);
#endif
    return test_summary();
}

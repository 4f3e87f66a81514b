/* SPDX-License-Identifier: Apache-2.0 */
/* test_loop_hotplug.c — the appliance loop over a capture in which the Kinect leaves and comes back
 * HOTPLUG_N times (`avatarbox synth --hotplug`, the replay shim's hot-plug records): the loop keeps
 * running, reconnects every time, the face stages go on tracking, and every heap entry point of the
 * process (tests/support/alloc_count.c: libc, libusb shim, our code) counts zero calls from the
 * first frame to the last reconnect's frames: departures, reconnect attempts, the reopen (listing,
 * serial read, open sequence, stream start) and the frames after it all reuse the init arena. */
#include "../support/test.h"
#include "../support/alloc_count.h"
#include <errno.h>
#include <limits.h>
#include <unistd.h>
#include "app/appliance.h"
#include "app/replay_exec.h"
#include "core/log.h"

#define CAPTURE "build/test-data/hotplug-6x.pcap"
#define HOTPLUG_N 6

struct probe {
    uint32_t depth, video, face_frames, after_last;
    int armed, disarmed;
    struct alloc_counts counts;
    long allocations;
};

static struct avb_app app;

static void on_depth(void *ctx, const struct kin_frame *f, const struct pre_depth *d)
{
    struct probe *p = ctx;
    (void)f; (void)d;
    p->depth++;
    if (!p->armed && p->depth >= 2) { alloc_count_arm(); p->armed = 1; }
    if (p->armed && !p->disarmed && app.stats.reconnects >= HOTPLUG_N && ++p->after_last >= 5) {
        alloc_count_disarm();
        alloc_count_get(&p->counts);
        p->allocations = alloc_count_allocations();
        p->disarmed = 1;
    }
}

static void on_video(void *ctx, const struct kin_frame *f, const struct pre_video *v)
{
    struct probe *p = ctx;
    (void)f; (void)v;
    p->video++;
}

static void on_result(void *ctx, const struct rn_result *res)
{
    struct probe *p = ctx;
    if (res->faces.n > 0) p->face_frames++;
}

TEST(loop_reconnects_allocate_nothing)
{
    static struct avb_settings s;
    CHECK_EQ_INT(avb_settings_load(&s, NULL), 0);
    s.run.stats_interval_ms = 250;    /* the statistics line (with "sensor lost") inside the window */
    s.run.idle_timeout_ms = 3000;
    s.kinect.led = AVB_LED_KEEP;
    s.kinect.reconnect_timeout_s = 10;
    struct probe p = { 0 };
    struct avb_app_hooks hooks = { &p, on_depth, on_video, on_result };
    int r = avb_app_open(&app, &s, NULL);
    if (!r) r = avb_app_run(&app, &hooks, 1);
    CHECK_EQ_INT(r, 0);
    CHECK_EQ_INT(app.end, AVB_END_IDLE);   /* the end of the capture, not the departures */
    NOTE("%u depth, %u video frames (%u with a face); %u departures, %u reconnects in %u attempts, longest %.3f s",
         p.depth, p.video, p.face_frames, app.stats.lost, app.stats.reconnects, app.stats.reconnect_attempts,
         app.stats.lost_max_ns / 1e9);
    NOTE("while armed: malloc %ld calloc %ld realloc %ld posix_memalign %ld aligned_alloc %ld free %ld",
         p.counts.malloc, p.counts.calloc, p.counts.realloc, p.counts.posix_memalign, p.counts.aligned_alloc, p.counts.free);
    avb_app_close(&app);
    CHECK_EQ_INT(app.stats.lost, HOTPLUG_N);
    CHECK_EQ_INT(app.stats.reconnects, HOTPLUG_N);
    CHECK(p.disarmed);
    CHECK(p.face_frames >= 10);
    CHECK_EQ_INT(p.allocations, 0);
    CHECK_EQ_INT(p.counts.free, 0);
}

int main(int argc, char **argv)
{
    (void)argc;
    const char *cap = getenv("AVB_LOOP_CAPTURE");
    if (!cap) cap = CAPTURE;
    if (!avb_replay_active()) {
        char lib[PATH_MAX];
        const char *shim = getenv("RP_SHIM") ? getenv("RP_SHIM") : "build/libusb-replay.so";
        if (!realpath(shim, lib)) { printf("not ok - setup: %s missing\n", shim); return 1; }
        setenv("AVATARBOX_REPLAY_LIB", lib, 1);
        avb_replay_exec(cap, "1", argv);
        printf("not ok - setup: cannot run over the replay shim with %s\n", cap);
        return 1;
    }
    NOTE("%s: %d hot-plug cycles", cap, HOTPLUG_N);
    RUN(loop_reconnects_allocate_nothing);
    return test_summary();
}

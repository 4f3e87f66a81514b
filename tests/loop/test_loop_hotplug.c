/* SPDX-License-Identifier: Apache-2.0 */
/* test_loop_hotplug.c — the appliance loop over a capture in which the Kinect leaves and comes back
 * HOTPLUG_N times (`avatarbox synth --hotplug`, the replay shim's hot-plug records): the loop keeps
 * running, reconnects every time, the face stages go on tracking, and every heap entry point of the
 * process (tests/support/alloc_count.c: libc, libusb shim, our code) counts zero calls from the
 * first frame to the last reconnect's frames: departures, reconnect attempts, the reopen (listing,
 * serial read, open sequence, stream start) and the frames after it all reuse the init arena. The
 * output thread drives the GPIO fake meanwhile: the face-present line drops at every departure and
 * the heartbeat blinks at 5 Hz (the sensor fault) while the sensor is away. */
#include "../support/test.h"
#include <stdlib.h>
#include "../support/alloc_count.h"
#include "../support/replay_fixture.h"
#include <errno.h>
#include <limits.h>
#include <unistd.h>
#include "app/appliance.h"
#include "app/replay_exec.h"
#include "core/log.h"
#include "out/gpio.h"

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
    snprintf(s.gpio.chip, sizeof s.gpio.chip, "fake");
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
    uint32_t ne;
    const struct gpio_edge *e = gpio_fake_edges(&ne);
    int face = -1, hb = -1;
    for (int l = 0; l < 3; l++) {
        const char *n = gpio_fake_line_name(l);
        if (n && !strcmp(n, "avb-face")) face = l;
        if (n && !strcmp(n, "avb-heartbeat")) hb = l;
    }
    uint32_t face_falls = 0, hb_fast = 0, hb_edges = 0;
    uint64_t t_hb = 0;
    for (uint32_t i = 0; i < ne; i++) {
        if (e[i].line == face && !e[i].value) face_falls++;
        if (e[i].line == hb) {
            if (hb_edges++ && e[i].t_ns - t_hb < 150000000ull) hb_fast++; /* 100 ms half periods: a fault */
            t_hb = e[i].t_ns;
        }
    }
    NOTE("gpio fake: face line fell %u times, heartbeat %u edges (%u at the 5 Hz fault rate)", face_falls, hb_edges, hb_fast);
    avb_app_close(&app);
    CHECK(face >= 0 && hb >= 0);
    /* Under a sanitizer (AVB_LOOP_SLOW) the face may not be found again before the next departure:
     * the line must still fall, but not at every one of them. */
    if (getenv("AVB_LOOP_SLOW")) CHECK(face_falls >= 1);
    else CHECK(face_falls >= HOTPLUG_N);
    CHECK(hb_fast >= 2 * HOTPLUG_N);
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
    if (test_replay_setup(cap, "1", argv)) return 1;
    NOTE("%s: %d hot-plug cycles", cap, HOTPLUG_N);
    RUN(loop_reconnects_allocate_nothing);
    return test_summary();
}

/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_threads.c — the driver's threading contract over real libusb + build/libusb-replay.so:
 * an event thread runs kin_poll, a consumer thread takes and checks frames of both streams, and
 * the main (control) thread reads stats and the accelerometer meanwhile; then the control thread
 * stops the streams while the event thread is still polling. Skips without the shim. */
#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../support/test.h"
#include "../support/shim_exec.h"
#include "../support/replay_fixture.h"
#include "capture/cap_pcap.h"
#include "capture/cap_synth.h"
#include "core/log.h"
#include "kinect/kinect.h"

static const char *skip_reason;
static struct test_scratch scr;
static const char *cap;
static struct kin_dev *dev;
static atomic_int stop_events, stop_consumer, ev_err;
static atomic_int got[2], bad[2];
static int last_seq[2]; /* consumer thread only */

static uint8_t pat(uint32_t i, size_t k) { return (uint8_t)(k * 5 + i * 3); }
static int pattern(void *ctx, enum cap_stream s, uint32_t i, uint8_t *dst, size_t len)
{
    (void)ctx; (void)s;
    for (size_t k = 0; k < len; k++) dst[k] = pat(i, k);
    return 0;
}

static void *event_thread(void *arg)
{
    (void)arg;
    while (!atomic_load(&stop_events)) {
        int r = kin_poll(dev, 5);
        if (r < 0) { atomic_store(&ev_err, r); break; }
    }
    return NULL;
}

static void *consumer_thread(void *arg)
{
    (void)arg;
    while (!atomic_load(&stop_consumer)) {
        for (int s = 0; s < 2; s++) {
            struct kin_frame f;
            if (kin_frame_get(dev, s, &f)) continue;
            /* frame_seq counts frames started, so frame i of the capture has frame_seq i + 1 */
            uint32_t i = f.info->frame_seq - 1;
            if (f.info->damaged || (int)f.info->frame_seq <= last_seq[s] || f.data[0] != pat(i, 0) ||
                f.data[f.bytes - 1] != pat(i, f.bytes - 1) || f.data[f.bytes / 2] != pat(i, f.bytes / 2))
                atomic_fetch_add(&bad[s], 1);
            else atomic_fetch_add(&got[s], 1);
            last_seq[s] = (int)f.info->frame_seq;
            kin_frame_release(dev, s, &f);
        }
        usleep(200);
    }
    return NULL;
}

TEST(event_consumer_control_threads)
{
    if (skip_reason) SKIP(skip_reason);
    struct cap_synth_config c;
    cap_synth_defaults(&c);
    c.depth_frames = 40;
    c.video_frames = 40;
    struct cap_synth_report rep;
    test_replay_synth(cap, &c, pattern, "1", &rep); /* paced like the device: the consumer keeps up */
    struct usb_ctx *usb;
    CHECK_EQ_INT(usb_init(&usb), 0);
    static struct avb_arena arena;
    void *mem = malloc(48u << 20);
    avb_arena_init(&arena, "threads", mem, 48u << 20);
    struct kin_settings s;
    kin_settings_default(&s);
    CHECK_EQ_INT(kin_open(usb, NULL, 0, &s, KIN_DEPTH_11BIT, KIN_VIDEO_BAYER, &arena, &dev), 0);
    if (!dev) { usb_exit(usb); free(mem); return; }
    avb_arena_seal(&arena); /* nothing may be carved once streaming */
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    pthread_t te, tc;
    pthread_create(&te, NULL, event_thread, NULL);
    pthread_create(&tc, NULL, consumer_thread, NULL);
    struct kin_stream_stats st[2];
    int motor_ok = 0;
    for (int i = 0; i < 400; i++) { /* up to 4 s */
        kin_stats(dev, 0, &st[0]);
        kin_stats(dev, 1, &st[1]);
        struct kin_motor_state m;
        if (i % 20 == 0 && kin_motor_state(dev, &m) == 0) motor_ok++;
        if (got[0] >= 10 && got[1] >= 10) break;
        usleep(10000);
    }
    CHECK_EQ_INT(kin_stop_streams(dev), 0); /* while the event thread still polls */
    atomic_store(&stop_events, 1);
    pthread_join(te, NULL);
    atomic_store(&stop_consumer, 1);
    pthread_join(tc, NULL);
    kin_stats(dev, 0, &st[0]);
    kin_stats(dev, 1, &st[1]);
    NOTE("depth: %d good, %d bad; video: %d good, %d bad; complete %u/%u, stale %u/%u, no slot %u/%u; motor reads %d",
         got[0], bad[0], got[1], bad[1], st[0].frames_complete, st[1].frames_complete, st[0].frames_stale,
         st[1].frames_stale, st[0].frames_no_slot, st[1].frames_no_slot, motor_ok);
    CHECK(got[0] >= 10 && got[1] >= 10);
    CHECK_EQ_INT(bad[0] + bad[1], 0);
    CHECK_EQ_INT(atomic_load(&ev_err), 0);
    CHECK(motor_ok > 0);
    CHECK(st[0].frames_complete >= (uint32_t)got[0]);
    CHECK_EQ_INT(kin_dev_gone(dev), 0);
    kin_close(dev);
    usb_exit(usb);
    free(mem);
}

int main(int argc, char **argv)
{
    (void)argc;
    avb_log_set_level(AVB_LOG_ERROR);
    skip_reason = test_exec_under_shim(argv, "KIN_THR_CHILD");
    test_scratch_open(&scr, "kin-thr");
    cap = test_scratch_file(&scr, "in.pcap");
    RUN(event_consumer_control_threads);
    int r = test_summary();
    test_scratch_remove(&scr);
    return r;
}

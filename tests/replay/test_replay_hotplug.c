/* SPDX-License-Identifier: Apache-2.0 */
/* test_replay_hotplug.c — the replay shim (linked in) on `cap_synth_hotplug_run` captures, at the
 * libusb API: the device leaves where the capture says (NO_DEVICE completions), is not listed while
 * away, open and every call on an old handle give LIBUSB_ERROR_NO_DEVICE, it is listed again no
 * earlier than the recorded gap, a fresh open + start register streams the packets recorded after
 * the return, the old handle stays dead, a device with no "returned" record is gone for good,
 * AVATARBOX_REPLAY_REOPEN faults apply to the reopen only, and the stats file counts it all. */
#include <errno.h>
#include <libusb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "capture/cap_synth.h"
#include "core/clock.h"
#include "rp_client.h"
#include "../support/test.h"

static int zeros(void *fctx, enum cap_stream s, uint32_t i, uint8_t *dst, size_t len)
{
    (void)fctx; (void)s;
    memset(dst, (int)(i & 0x3f), len);
    return 0;
}

/* frames 0..n-1, cycles at the given frames with gap_ms; final_unplug >= 0: leaves for good there */
static const char *mk(const char *name, uint32_t n, const uint32_t *at, unsigned k, uint32_t gap_ms, int final_unplug)
{
    static struct cap_synth_config c;
    static struct cap_hotplug_plan plan;
    cap_synth_defaults(&c);
    c.depth_frames = c.video_frames = n;
    if (final_unplug >= 0) {
        c.n_faults = 1;
        c.faults[0] = (struct cap_fault_spec){ CAP_FAULT_UNPLUG, CAP_STREAM_DEPTH, (uint32_t)final_unplug, 121, 0 };
    }
    plan.n = k;
    for (unsigned i = 0; i < k; i++) plan.c[i] = (struct cap_hotplug_cycle){ at[i], 0, gap_ms };
    snprintf(cap, sizeof cap, "%s/%s.pcap", rp_dir, name);
    struct cap_writer *w;
    if (cap_pcap_create(cap, 0, &w)) return NULL;
    int r = cap_synth_hotplug_run(&c, &plan, zeros, NULL, w, NULL, NULL, NULL);
    if (cap_pcap_finish(w) || r) return NULL;
    return cap;
}

static int listed(uint16_t pid)
{
    libusb_device **list;
    ssize_t n = libusb_get_device_list(ctx, &list);
    int found = 0;
    for (ssize_t i = 0; i < n; i++) {
        struct libusb_device_descriptor d;
        libusb_get_device_descriptor(list[i], &d);
        found += d.idProduct == pid;
    }
    libusb_free_device_list(list, 1);
    return found;
}

/* Streams depth until a NO_DEVICE completion (or `ms`); returns the completed transfers. */
static int stream_until_gone(libusb_device_handle *h, struct client *c, int ms)
{
    if (libusb_claim_interface(h, 0) || write_reg(h, 0x06, 2, 1) < 0 || client_start(c, h, 0x82, 16, 16, 1920)) return -1;
    c->bad = 1 << 20; /* Kinect frames, not rp_gen patterns: the client's byte check does not apply */
    uint64_t end = avb_now_ns() + (uint64_t)ms * 1000000u;
    while (!c->by_status[LIBUSB_TRANSFER_NO_DEVICE] && avb_now_ns() < end) {
        struct timeval tv = { 0, 5000 };
        libusb_handle_events_timeout(ctx, &tv);
    }
    return c->by_status[LIBUSB_TRANSFER_COMPLETED];
}

/* After the departure every transfer has called back (NO_DEVICE): nothing to cancel. */
static void free_client(struct client *c)
{
    pump(2, 1);
    for (int i = 0; i < c->n_xfers; i++) libusb_free_transfer(c->x[i]);
    free(c->buf);
}

TEST(leaves_and_returns)
{
    const uint32_t at[1] = { 2 };
    if (!mk("once", 6, at, 1, 300, -1)) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "1", 0), 0);
    CHECK_EQ_INT(listed(0x02ae), 1);
    libusb_device_handle *h = open_dev(0x02ae);
    CHECK(h != NULL);
    if (!h) { libusb_exit(ctx); return; }
    static struct client c;
    int done = stream_until_gone(h, &c, 3000);
    NOTE("before the departure: %d transfers completed, %d NO_DEVICE", done, c.by_status[LIBUSB_TRANSFER_NO_DEVICE]);
    CHECK(done > 20);
    CHECK(c.by_status[LIBUSB_TRANSFER_NO_DEVICE] >= 1);
    uint64_t t_gone = avb_now_ns();
    pump(2, 1);                                             /* the NO_DEVICE callbacks of the others */
    CHECK_EQ_INT(listed(0x02ae), 0);                        /* away: unlisted, motor too */
    CHECK_EQ_INT(listed(0x02b0), 0);
    CHECK_EQ_INT(libusb_claim_interface(h, 0), LIBUSB_ERROR_NO_DEVICE);
    CHECK_EQ_INT(libusb_submit_transfer(c.x[0]), LIBUSB_ERROR_NO_DEVICE);
    libusb_device *dev = libusb_get_device(h);
    libusb_device_handle *h2 = NULL;
    CHECK_EQ_INT(libusb_open(dev, &h2), LIBUSB_ERROR_NO_DEVICE);
    while (!listed(0x02ae) && avb_now_ns() - t_gone < 3000000000ull) usleep(5000);
    double away = (avb_now_ns() - t_gone) / 1e9;
    NOTE("listed again %.3f s after the departure (recorded gap 0.300 s)", away);
    CHECK(away >= 0.25);
    CHECK_EQ_INT(listed(0x02b0), 1);                        /* the motor came back with it */
    CHECK_EQ_INT(libusb_claim_interface(h, 0), LIBUSB_ERROR_NO_DEVICE); /* the old handle stays dead */
    uint8_t buf[8];
    CHECK_EQ_INT(libusb_control_transfer(h, 0x80, 6, 0x0100, 0, buf, 8, 100), LIBUSB_ERROR_NO_DEVICE);
    free_client(&c);
    h2 = open_dev(0x02ae);
    CHECK(h2 != NULL);
    if (h2) {
        static struct client c2;
        int d2 = stream_until_gone(h2, &c2, 1500);   /* the rest of the capture: no more departure */
        NOTE("after the return: %d transfers completed, %d NO_DEVICE", d2, c2.by_status[LIBUSB_TRANSFER_NO_DEVICE]);
        CHECK(d2 > 20);
        CHECK_EQ_INT(c2.by_status[LIBUSB_TRANSFER_NO_DEVICE], 0);
        client_stop(&c2);                               /* frees its transfers and buffer */
        libusb_close(h2);
    }
    libusb_close(h);
    libusb_exit(ctx);
    CHECK_EQ_INT(stat_value("hotplug_left"), 3);        /* camera, motor and audio device */
    CHECK_EQ_INT(stat_value("hotplug_returned"), 3);
}

TEST(gone_for_good_without_return)
{
    const uint32_t at[1] = { 1 };
    if (!mk("final", 6, at, 1, 100, 4)) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    for (int round = 0; round < 2; round++) {          /* round 0: the cycle, round 1: the final unplug */
        libusb_device_handle *h = open_dev(0x02ae);
        CHECK(h != NULL);
        if (!h) break;
        static struct client c;
        stream_until_gone(h, &c, 2000);
        CHECK(c.by_status[LIBUSB_TRANSFER_NO_DEVICE] >= 1);
        pump(2, 1);
        free_client(&c);
        libusb_close(h);
        usleep(20000);
        CHECK_EQ_INT(listed(0x02ae), round == 0);       /* SPEED=0: back at once after the cycle, never after the end */
    }
    libusb_exit(ctx);
}

static void no_cb(struct libusb_transfer *t) { (void)t; }

TEST(reopen_faults)
{
    const uint32_t at[1] = { 1 };
    if (!mk("faults", 4, at, 1, 50, -1)) { CHECK(0); return; }
    setenv("AVATARBOX_REPLAY_REOPEN", "busy:2,nomem:1,submit:1", 1);
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device_handle *h = open_dev(0x02ae);
    CHECK(h != NULL);
    if (!h) { libusb_exit(ctx); unsetenv("AVATARBOX_REPLAY_REOPEN"); return; }
    static struct client c;
    CHECK(stream_until_gone(h, &c, 2000) > 0);           /* the first open is clean */
    pump(2, 1);
    free_client(&c);
    libusb_close(h);
    usleep(20000);
    h = open_dev(0x02ae);
    CHECK(h != NULL);
    if (h) {
        CHECK_EQ_INT(libusb_claim_interface(h, 0), LIBUSB_ERROR_BUSY);
        CHECK_EQ_INT(libusb_claim_interface(h, 0), LIBUSB_ERROR_BUSY);
        CHECK_EQ_INT(libusb_claim_interface(h, 0), 0);
        struct libusb_transfer *t = libusb_alloc_transfer(16);
        static uint8_t b[16 * 1920];
        libusb_fill_iso_transfer(t, h, 0x82, b, sizeof b, 16, no_cb, NULL, 0);
        libusb_set_iso_packet_lengths(t, 1920);
        CHECK_EQ_INT(libusb_submit_transfer(t), LIBUSB_ERROR_NO_MEM);
        CHECK_EQ_INT(libusb_submit_transfer(t), LIBUSB_ERROR_IO);
        CHECK_EQ_INT(libusb_submit_transfer(t), 0);
        libusb_cancel_transfer(t);
        pump(2, 1);
        libusb_free_transfer(t);
        libusb_close(h);
    }
    libusb_exit(ctx);
    setenv("AVATARBOX_REPLAY_REOPEN", "busy", 1);
    CHECK(start(cap, "0", 0) != 0);                      /* a bad value is refused at libusb_init */
    unsetenv("AVATARBOX_REPLAY_REOPEN");
}

int main(void)
{
    rp_setup("replay-hotplug");
    RUN(leaves_and_returns);
    RUN(gone_for_good_without_return);
    RUN(reopen_faults);
    int r = test_summary();
    rp_cleanup();
    return r;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* test_usb_tap.c — the libusb backend's tap, as `avatarbox record` uses it: our driver runs over
 * real libusb-1.0 with build/libusb-replay.so preloaded (the binary re-executes itself), every
 * event is checked against usbmon's rules and written through cap_pcap_tap, and the file is read
 * back. Skips when the shim is not built. */
#include <errno.h>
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
#include "core/arena.h"
#include "core/log.h"
#include "kinect/kinect.h"

static const char *skip_reason;
static struct test_scratch scr;
static const char *cap_in, *cap_out;

struct tapstat {
    struct cap_writer *w;
    uint64_t pending[256];
    int n_pending, unmatched, events;
    int ctl_s, ctl_c, iso_s, iso_c, iso_e, bulk;
    int bad_setup, bad_iso_layout, bad_iso_sum, bad_pkt_hdr, first_out_gm, first_in_rb, bad_dev;
    int cancelled;
};

static void pend_add(struct tapstat *t, uint64_t id) { if (t->n_pending < 256) t->pending[t->n_pending++] = id; }
static int pend_take(struct tapstat *t, uint64_t id)
{
    for (int i = 0; i < t->n_pending; i++)
        if (t->pending[i] == id) { t->pending[i] = t->pending[--t->n_pending]; return 1; }
    return 0;
}

static void tap(void *ctx, const struct usb_event *ev)
{
    struct tapstat *t = ctx;
    t->events++;
    if (ev->busnum != 1 || ev->devnum == 0) t->bad_dev++;
    if (ev->type == 'S') pend_add(t, ev->urb_id);
    else if (!pend_take(t, ev->urb_id)) t->unmatched++;
    if (ev->xfer_type == USB_XFER_CONTROL) {
        if (ev->type == 'S') {
            t->ctl_s++;
            if (!ev->has_setup || (ev->setup[0] & 0x80) != (ev->endpoint & 0x80) ||
                (uint32_t)(ev->setup[6] | ev->setup[7] << 8) != ev->length) t->bad_setup++;
            if (t->ctl_s == 1 && ev->data_len >= 8 && ev->data[0] == 'G' && ev->data[1] == 'M') t->first_out_gm = 1;
        } else {
            t->ctl_c++;
            if ((ev->endpoint & 0x80) && ev->data_len >= 8 && !t->first_in_rb && ev->data[0] == 'R' && ev->data[1] == 'B')
                t->first_in_rb = 1;
        }
    } else if (ev->xfer_type == USB_XFER_ISO) {
        if (ev->n_iso != 16) t->bad_iso_layout++;
        if (ev->type == 'S') {
            t->iso_s++;
            if (ev->length != 16 * 1920 || ev->data) t->bad_iso_layout++;
            for (uint32_t i = 0; i < ev->n_iso; i++)
                if (ev->iso[i].offset != i * 1920 || ev->iso[i].length != 1920) t->bad_iso_layout++;
        } else if (ev->type == 'E') {
            t->iso_e++;
        } else {
            t->iso_c++;
            if (ev->status == -ECONNRESET) t->cancelled++;
            uint32_t sum = 0;
            for (uint32_t i = 0; i < ev->n_iso; i++) {
                sum += ev->iso[i].length;
                if (ev->iso[i].offset != i * 1920) t->bad_iso_layout++;
                if (ev->iso[i].length >= 12) {
                    if (ev->iso[i].offset + ev->iso[i].length > ev->data_len) t->bad_iso_layout++;
                    else if (ev->data[ev->iso[i].offset] != 'R' || ev->data[ev->iso[i].offset + 1] != 'B') t->bad_pkt_hdr++;
                }
            }
            if (sum != ev->length) t->bad_iso_sum++;
        }
    } else {
        t->bulk++;
    }
    if (t->w) cap_pcap_tap(t->w, ev);
}

static int pattern(void *ctx, enum cap_stream s, uint32_t i, uint8_t *dst, size_t len)
{
    (void)ctx; (void)s;
    for (size_t k = 0; k < len; k++) dst[k] = (uint8_t)(k * 3 + i);
    return 0;
}

TEST(tap_sees_what_usbmon_would)
{
    if (skip_reason) SKIP(skip_reason);
    struct cap_synth_config c;
    cap_synth_defaults(&c);
    c.depth_frames = 4;
    c.video_frames = 0;
    struct cap_synth_report rep;
    test_replay_synth(cap_in, &c, pattern, "0", &rep);

    static struct tapstat t;
    memset(&t, 0, sizeof t);
    CHECK_EQ_INT(cap_pcap_create(cap_out, 0, &t.w), 0);
    struct usb_ctx *usb;
    CHECK_EQ_INT(usb_init(&usb), 0);
    usb_set_tap(usb, tap, &t);
    static struct avb_arena arena;
    void *mem = malloc(32u << 20);
    avb_arena_init(&arena, "tap", mem, 32u << 20);
    struct kin_settings s;
    kin_settings_default(&s);
    s.open_motor = 0;
    struct kin_dev *dev = NULL;
    CHECK_EQ_INT(kin_open(usb, NULL, 0, &s, KIN_DEPTH_11BIT, KIN_MODE_NONE, &arena, &dev), 0);
    int frames = 0;
    if (dev) {
        CHECK_EQ_INT(kin_record_enumeration(dev), 0); /* so the recording can be replayed */
        CHECK_EQ_INT(kin_start_streams(dev), 0);
        for (int it = 0; it < 3000 && frames < 3; it++) {
            if (kin_poll(dev, 5) < 0) break;
            struct kin_frame f;
            while (kin_frame_get(dev, KIN_STREAM_DEPTH, &f) == 0) {
                frames++;
                CHECK(f.data[100] == (uint8_t)(100 * 3 + f.info->frame_seq - 1));
                kin_frame_release(dev, KIN_STREAM_DEPTH, &f);
            }
        }
        CHECK_EQ_INT(kin_stop_streams(dev), 0);
        kin_close(dev);
    }
    usb_set_tap(usb, NULL, NULL);
    usb_exit(usb);
    CHECK_EQ_INT(cap_pcap_finish(t.w), 0);
    free(mem);
    NOTE("%d frames; tap: %d events, control %d/%d, iso S %d C %d E %d (cancelled %d)", frames, t.events, t.ctl_s,
         t.ctl_c, t.iso_s, t.iso_c, t.iso_e, t.cancelled);
    CHECK(frames >= 3);
    CHECK(t.ctl_s >= 2 * 11); /* 4 open commands + 7 register writes, OUT and IN each */
    CHECK_EQ_INT(t.ctl_s, t.ctl_c);
    CHECK_EQ_INT(t.iso_s, t.iso_c + t.iso_e);
    CHECK_EQ_INT(t.unmatched, 0);
    CHECK_EQ_INT(t.n_pending, 0); /* every submit completed, cancelled ones included */
    CHECK(t.iso_s >= 16);
    CHECK_EQ_INT(t.bad_setup, 0);
    CHECK_EQ_INT(t.bad_iso_layout, 0);
    CHECK_EQ_INT(t.bad_iso_sum, 0);
    CHECK_EQ_INT(t.bad_pkt_hdr, 0);
    CHECK_EQ_INT(t.bad_dev, 0);
    CHECK(t.first_out_gm && t.first_in_rb);
    /* the recording reads back record for record */
    struct cap_reader *r;
    CHECK_EQ_INT(cap_pcap_open(cap_out, &r), 0);
    if (r) {
        struct usb_event ev;
        int n = 0, rc, first_ok = 0;
        while ((rc = cap_pcap_next(r, &ev)) == 1) {
            if (n == 0) first_ok = ev.type == 'S' && ev.xfer_type == USB_XFER_CONTROL && ev.has_setup && ev.setup[0] == 0x40;
            n++;
        }
        CHECK_EQ_INT(rc, 0);
        CHECK_EQ_INT(n, t.events);
        CHECK(first_ok);
        cap_pcap_close(r);
    }
    /* and the recording replays: the driver gets the same frames from it */
    setenv("AVATARBOX_REPLAY", cap_out, 1);
    CHECK_EQ_INT(usb_init(&usb), 0);
    struct kin_desc d[KIN_MAX_DEVICES];
    CHECK_EQ_INT(kin_list(usb, d, KIN_MAX_DEVICES), 1);
    mem = malloc(32u << 20);
    avb_arena_init(&arena, "tap2", mem, 32u << 20);
    dev = NULL;
    CHECK_EQ_INT(kin_open(usb, NULL, 0, &s, KIN_DEPTH_11BIT, KIN_MODE_NONE, &arena, &dev), 0);
    int again = 0;
    if (dev) {
        CHECK_EQ_INT(kin_calibration(dev)->const_shift, cap_kinect_1414_calib.const_shift);
        CHECK_EQ_INT(kin_start_streams(dev), 0);
        for (int it = 0; it < 3000 && again < 2; it++) {
            if (kin_poll(dev, 5) < 0) break;
            struct kin_frame f;
            while (kin_frame_get(dev, KIN_STREAM_DEPTH, &f) == 0) {
                if (!f.info->damaged && f.data[100] == (uint8_t)(100 * 3 + f.info->frame_seq - 1)) again++;
                kin_frame_release(dev, KIN_STREAM_DEPTH, &f);
            }
        }
        kin_stop_streams(dev);
        kin_close(dev);
    }
    usb_exit(usb);
    free(mem);
    NOTE("replay of the recording: %d frames", again);
    CHECK(again >= 2);
}

int main(int argc, char **argv)
{
    (void)argc;
    avb_log_set_level(AVB_LOG_ERROR);
    skip_reason = test_exec_under_shim(argv, "KIN_TAP_CHILD");
    test_scratch_open(&scr, "kin-tap");
    cap_in = test_scratch_file(&scr, "in.pcap");
    cap_out = test_scratch_file(&scr, "recorded.pcap");
    RUN(tap_sees_what_usbmon_would);
    int r = test_summary();
    test_scratch_remove(&scr);
    return r;
}

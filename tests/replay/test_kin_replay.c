/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_replay.c — our own Kinect driver (drivers/kinect over drivers/usb/usb_libusb.c, linked
 * against libusb-1.0, unmodified) driven by build/libusb-replay.so on cap_synth captures.
 * The binary re-executes itself with LD_PRELOAD set to the shim (so run.sh can run it plainly);
 * without the shim every case is skipped. Frames are compared byte for byte with the frames the
 * capture was synthesised from. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/stat.h>
#include "capture/cap_frames.h"
#include "capture/cap_synth.h"
#include "core/arena.h"
#include "core/clock.h"
#include "kinect/kinect.h"
#include "../support/test.h"
#include "../support/shim_exec.h"

#define N_IN 6
static uint8_t in_depth[N_IN][CAP_DEPTH_FRAME_BYTES], in_bayer[N_IN][CAP_BAYER_FRAME_BYTES];
static char cap[256], dir[128];
static const char *skip_reason;

static int pattern(void *ctx, enum cap_stream s, uint32_t i, uint8_t *dst, size_t len)
{
    (void)ctx;
    memcpy(dst, s == CAP_STREAM_DEPTH ? in_depth[i % N_IN] : in_bayer[i % N_IN], len);
    return 0;
}

static void make_inputs(void)
{
    static uint16_t px[640 * 480];
    for (int i = 0; i < N_IN; i++) {
        for (int y = 0; y < 480; y++)
            for (int x = 0; x < 640; x++) {
                px[y * 640 + x] = (uint16_t)((2 * x + y + 13 * i) % 2000);
                in_bayer[i][y * 640 + x] = (uint8_t)(x + 2 * y + 5 * i);
            }
        cap_depth_pack11(px, in_depth[i]);
    }
}

static int synth_k(const char *name, int frames, int unplug_frame, unsigned kinects)
{
    struct cap_synth_config c;
    cap_synth_defaults(&c);
    c.n_kinects = kinects;
    c.depth_frames = c.video_frames = (uint32_t)frames;
    if (unplug_frame >= 0) {
        c.n_faults = 1;
        c.faults[0] = (struct cap_fault_spec){ CAP_FAULT_UNPLUG, CAP_STREAM_DEPTH, (uint32_t)unplug_frame, 121, 0 };
    }
    snprintf(cap, sizeof cap, "%s/%s.pcap", dir, name);
    struct cap_writer *w;
    struct cap_synth_report rep;
    if (cap_pcap_create(cap, 0, &w) < 0) return -1;
    int r = cap_synth_run(&c, pattern, NULL, w, NULL, NULL, &rep);
    int r2 = cap_pcap_finish(w);
    setenv("AVATARBOX_REPLAY", cap, 1);
    return r ? r : r2;
}

static int synth(const char *name, int frames, int unplug_frame) { return synth_k(name, frames, unplug_frame, 1); }

static int which_input(int stream, const struct kin_frame *f)
{
    for (int i = 0; i < N_IN; i++) {
        const uint8_t *ref = stream == KIN_STREAM_DEPTH ? in_depth[i] : in_bayer[i];
        if (f->bytes == (stream == KIN_STREAM_DEPTH ? CAP_DEPTH_FRAME_BYTES : CAP_BAYER_FRAME_BYTES) &&
            !memcmp(f->data, ref, f->bytes)) return i;
    }
    return -1;
}

static struct avb_arena arena;
static void *arena_mem;

TEST(list_and_calibration)
{
    if (skip_reason) SKIP(skip_reason);
    CHECK_EQ_INT(synth("kin", 4, -1), 0);
    struct usb_ctx *usb;
    CHECK_EQ_INT(usb_init(&usb), 0);
    struct kin_desc d[KIN_MAX_DEVICES];
    CHECK_EQ_INT(kin_list(usb, d, KIN_MAX_DEVICES), 1);
    CHECK_EQ_INT(d[0].model, KIN_MODEL_1414);
    CHECK(!strcmp(d[0].serial, "A00366A08792039A"));
    CHECK(d[0].has_motor);
    struct kin_settings s;
    kin_settings_default(&s);
    s.open_motor = 1;
    avb_arena_reset(&arena);
    struct kin_dev *dev;
    CHECK_EQ_INT(kin_open(usb, NULL, 0, &s, KIN_DEPTH_11BIT, KIN_VIDEO_BAYER, &arena, &dev), 0);
    if (dev) {
        const struct kin_calib *c = kin_calibration(dev);
        CHECK_EQ_INT(c->fixed_params_len, 322);
        CHECK_EQ_INT(c->const_shift, cap_kinect_1414_calib.const_shift);
        CHECK_EQ_INT(c->reg.ax, cap_kinect_1414_calib.reg[1]);
        CHECK_EQ_INT(c->reg.dydydy_start, cap_kinect_1414_calib.reg[28]);
        CHECK_EQ_INT(c->pad_cropping_lines, cap_kinect_1414_calib.pad[2]);
        struct kin_motor_state m;
        CHECK_EQ_INT(kin_motor_state(dev, &m), 0);
        CHECK_EQ_INT(m.accel[1], 819); /* the shim's default motor state */
        CHECK_EQ_INT(kin_set_tilt(dev, 10), 0);
        CHECK_EQ_INT(kin_motor_state(dev, &m), 0);
        CHECK_EQ_INT(m.tilt_half_deg, 20);
        uint16_t v;
        CHECK_EQ_INT(kin_write_reg(dev, 0x1234, 5), 0); /* any register write is acknowledged */
        (void)v;
        kin_close(dev);
    }
    usb_exit(usb);
}

/* Two Kinects on one bus: each camera's motor is found through its own (synthesised) Kinect hub. */
TEST(two_kinects)
{
    if (skip_reason) SKIP(skip_reason);
    setenv("AVATARBOX_REPLAY_SPEED", "0", 1);
    CHECK_EQ_INT(synth_k("kin2", 3, -1, 2), 0);
    struct usb_ctx *usb;
    CHECK_EQ_INT(usb_init(&usb), 0);
    struct kin_desc d[KIN_MAX_DEVICES];
    CHECK_EQ_INT(kin_list(usb, d, KIN_MAX_DEVICES), 2);
    CHECK(!strcmp(d[0].serial, "A00366A08792039A") && !strcmp(d[1].serial, "A00366A087920391"));
    CHECK(d[0].has_motor && d[1].has_motor);
    CHECK_EQ_INT(d[0].motor.address, CAP_DEV_MOTOR);
    CHECK_EQ_INT(d[1].motor.address, CAP_DEV_MOTOR + 3);
    CHECK(d[0].camera.parent_id != d[1].camera.parent_id);
    struct kin_settings s;
    kin_settings_default(&s);
    avb_arena_reset(&arena);
    struct kin_dev *dev = NULL;
    CHECK_EQ_INT(kin_open(usb, "A00366A087920391", 0, &s, KIN_DEPTH_11BIT, KIN_MODE_NONE, &arena, &dev), 0);
    if (dev) kin_close(dev); /* opens on the recorded Kinect's answers; it streams nothing */
    usb_exit(usb);
}

/* The replayed Kinect (AVATARBOX_REPLAY as set) opened with the default settings on the reset
 * arena: 11-bit depth and the given video mode. NULL, with usb closed, when it does not open. */
static struct kin_dev *open_replayed(struct usb_ctx **usb, enum kin_mode_id video)
{
    CHECK_EQ_INT(usb_init(usb), 0);
    struct kin_settings s;
    kin_settings_default(&s);
    avb_arena_reset(&arena);
    struct kin_dev *dev = NULL;
    CHECK_EQ_INT(kin_open(*usb, NULL, 0, &s, KIN_DEPTH_11BIT, video, &arena, &dev), 0);
    if (!dev) usb_exit(*usb);
    return dev;
}

static void stream_case(const char *speed)
{
    if (skip_reason) SKIP(skip_reason);
    setenv("AVATARBOX_REPLAY_SPEED", speed, 1);
    CHECK_EQ_INT(synth("kin", 6, -1), 0);
    struct usb_ctx *usb;
    struct kin_dev *dev = open_replayed(&usb, KIN_VIDEO_BAYER);
    if (!dev) return;
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    int got[2] = { 0, 0 }, last[2] = { -1, -1 }, bad = 0;
    for (int it = 0; it < 3000 && (got[0] < 4 || got[1] < 4); it++) {
        if (kin_poll(dev, 5) < 0) break;
        for (int st = 0; st < 2; st++) {
            struct kin_frame f;
            while (kin_frame_get(dev, st, &f) == 0) {
                int i = which_input(st, &f);
                if (i < 0 || i <= last[st] || f.info->damaged) bad++;
                else { last[st] = i; got[st]++; }
                kin_frame_release(dev, st, &f);
            }
        }
    }
    NOTE("SPEED=%s: %d depth and %d video frames equal to the synthesised input, %d bad", speed, got[0], got[1], bad);
    CHECK(got[0] >= 4 && got[1] >= 4);
    CHECK_EQ_INT(bad, 0);
    CHECK_EQ_INT(kin_stop_streams(dev), 0);
    kin_close(dev);
    usb_exit(usb);
}

TEST(streams_speed0) { stream_case("0"); }
TEST(streams_paced) { stream_case("1"); }

TEST(device_leaves)
{
    if (skip_reason) SKIP(skip_reason);
    setenv("AVATARBOX_REPLAY_SPEED", "0", 1);
    CHECK_EQ_INT(synth("kin-unplug", 6, 2), 0);
    struct usb_ctx *usb;
    struct kin_dev *dev = open_replayed(&usb, KIN_MODE_NONE);
    if (!dev) return;
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    int r = 0;
    for (int it = 0; it < 2000 && r >= 0; it++) {
        r = kin_poll(dev, 5);
        struct kin_frame f;
        while (kin_frame_get(dev, KIN_STREAM_DEPTH, &f) == 0) kin_frame_release(dev, KIN_STREAM_DEPTH, &f);
    }
    CHECK_EQ_INT(r, -ENODEV);
    CHECK(kin_dev_gone(dev));
    kin_stop_streams(dev);
    kin_close(dev);
    usb_exit(usb);
}

/* The device leaves at depth frame 3 and comes back 300 ms later (a "returned" hot-plug record):
 * while away it is not listed and kin_reconnect says -ENODEV; once back, kin_reconnect reopens it on
 * the same buffers and the frames after the departure arrive byte-equal to the input, in order. */
TEST(device_leaves_and_returns)
{
    if (skip_reason) SKIP(skip_reason);
    setenv("AVATARBOX_REPLAY_SPEED", "1", 1);
    struct cap_synth_config c;
    cap_synth_defaults(&c);
    c.depth_frames = c.video_frames = 8;
    static struct cap_hotplug_plan plan;
    plan.n = 1;
    plan.c[0] = (struct cap_hotplug_cycle){ 3, 0, 300 };
    snprintf(cap, sizeof cap, "%s/kin-replug.pcap", dir);
    struct cap_writer *w;
    struct cap_synth_report rep;
    CHECK_EQ_INT(cap_pcap_create(cap, 0, &w), 0);
    CHECK_EQ_INT(cap_synth_hotplug_run(&c, &plan, pattern, NULL, w, NULL, NULL, &rep), 0);
    CHECK_EQ_INT(cap_pcap_finish(w), 0);
    CHECK_EQ_INT(rep.replugs, 1);
    setenv("AVATARBOX_REPLAY", cap, 1);
    struct usb_ctx *usb;
    struct kin_dev *dev = open_replayed(&usb, KIN_VIDEO_BAYER);
    if (!dev) return;
    size_t used = arena.used;
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    int r = 0, seen[16], n_seen = 0;
    for (int it = 0; it < 4000 && r != -ENODEV; it++) {
        r = kin_poll(dev, 5);
        struct kin_frame f;
        while (kin_frame_get(dev, KIN_STREAM_DEPTH, &f) == 0) {
            if (n_seen < 16) seen[n_seen++] = which_input(KIN_STREAM_DEPTH, &f);
            kin_frame_release(dev, KIN_STREAM_DEPTH, &f);
        }
    }
    CHECK_EQ_INT(r, -ENODEV);
    uint64_t t_gone = avb_now_ns();
    struct kin_desc d[KIN_MAX_DEVICES];
    CHECK_EQ_INT(kin_list(usb, d, KIN_MAX_DEVICES), 0);          /* away: not listed */
    CHECK_EQ_INT(kin_reconnect(dev), -ENODEV);
    int tries = 0;
    while ((r = kin_reconnect(dev)) == -ENODEV && tries++ < 400) {
        struct timespec ts = { 0, 10000000 };
        nanosleep(&ts, NULL);
    }
    double away_s = (avb_now_ns() - t_gone) / 1e9;
    CHECK_EQ_INT(r, 0);
    NOTE("back after %.3f s (recorded gap 0.3 s), %d reconnect attempts; frames before: %d", away_s, tries + 2, n_seen);
    CHECK(away_s >= 0.25);                                    /* never before the recorded return */
    CHECK_EQ_INT((int)arena.used, (int)used);                 /* nothing carved: the same buffers */
    CHECK(!kin_dev_gone(dev));
    int before = n_seen;
    for (int it = 0; it < 4000 && n_seen < before + 4; it++) {
        kin_poll(dev, 5);
        struct kin_frame f;
        while (kin_frame_get(dev, KIN_STREAM_DEPTH, &f) == 0) {
            if (n_seen < 16) seen[n_seen++] = which_input(KIN_STREAM_DEPTH, &f);
            kin_frame_release(dev, KIN_STREAM_DEPTH, &f);
        }
    }
    CHECK_EQ_INT(n_seen, before + 4);                         /* frames 4..7 after the return */
    for (int i = before; i < n_seen; i++) CHECK_EQ_INT(seen[i], (4 + i - before) % N_IN);
    for (int i = 0; i < before; i++) CHECK_EQ_INT(seen[i], i % N_IN);
    kin_stop_streams(dev);
    kin_close(dev);
    usb_exit(usb);
}

int main(int argc, char **argv)
{
    (void)argc;
    skip_reason = test_exec_under_shim(argv, "RP_KIN_CHILD");
    snprintf(dir, sizeof dir, "build/tests/replay-kin.%d", (int)getpid()); /* parallel runs */
    mkdir(dir, 0755);
    make_inputs();
    arena_mem = malloc(64u << 20);
    avb_arena_init(&arena, "test", arena_mem, 64u << 20);
    RUN(list_and_calibration);
    RUN(two_kinects);
    RUN(streams_speed0);
    RUN(streams_paced);
    RUN(device_leaves);
    RUN(device_leaves_and_returns);
    int r = test_summary();
    char cmd[200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (!getenv("KEEP") && system(cmd) != 0) printf("# could not remove %s\n", dir);
    return r;
}

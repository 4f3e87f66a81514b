/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_faults.c — damage accounting end to end against the synthesiser's ground truth: a
 * capture with every fault kind (loss, burst, bad magic, bad flag, sequence jump, truncation,
 * stall) is replayed through real libusb + build/libusb-replay.so into our driver (policy MARK).
 * Every delivered frame is identified by its content; each packet span must be that frame's bytes
 * when undamaged and all zero when damaged (never another frame's); counters must match the
 * faults. Skips without the shim. */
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
#include "core/log.h"
#include "kinect/kinect.h"
#include "core/bytes.h"

#define NF 30
static const char *skip_reason;
static struct test_scratch scr;
static const char *cap;

static uint8_t pat(uint32_t f, size_t k) { return (uint8_t)(1 + (f * 37 + k * 5 + (k >> 9)) % 255); } /* never 0 */
static int pattern(void *ctx, enum cap_stream s, uint32_t i, uint8_t *dst, size_t len)
{
    (void)ctx; (void)s;
    for (size_t k = 0; k < len; k++) dst[k] = pat(i, k);
    return 0;
}

static int span_is(const uint8_t *d, size_t from, size_t len, int f) /* f < 0: zeros */
{
    for (size_t k = from; k < from + len; k++)
        if (d[k] != (f < 0 ? 0 : pat((uint32_t)f, k))) return 0;
    return 1;
}

TEST(damage_accounting_matches_ground_truth)
{
    if (skip_reason) SKIP(skip_reason);
    struct cap_synth_config c;
    cap_synth_defaults(&c);
    c.depth_frames = c.video_frames = NF;
    c.seed = 5;
    c.loss_rate = 0.0005;
    struct cap_fault_spec fs[] = {
        { CAP_FAULT_BURST, CAP_STREAM_DEPTH, 4, 100, 3 },
        { CAP_FAULT_BURST, CAP_STREAM_DEPTH, 8, 100, 9 }, /* > 5: resync, frame lost */
        { CAP_FAULT_BAD_MAGIC, CAP_STREAM_VIDEO, 6, 40, 0 },
        { CAP_FAULT_BAD_FLAG, CAP_STREAM_DEPTH, 12, 50, 0 },
        { CAP_FAULT_SEQ_JUMP, CAP_STREAM_VIDEO, 14, 70, 3 },
        { CAP_FAULT_TRUNCATE, CAP_STREAM_DEPTH, 16, 30, 800 },
        { CAP_FAULT_STALL, CAP_STREAM_DEPTH, 20, 0, 2 },
    };
    c.n_faults = AVB_COUNTOF(fs);
    memcpy(c.faults, fs, sizeof fs);
    struct cap_synth_report rep;
    test_replay_synth(cap, &c, pattern, "0", &rep);

    struct usb_ctx *usb;
    CHECK_EQ_INT(usb_init(&usb), 0);
    static struct avb_arena arena;
    void *mem = malloc(48u << 20);
    avb_arena_init(&arena, "faults", mem, 48u << 20);
    struct kin_settings s;
    kin_settings_default(&s);
    s.open_motor = 0;
    s.frame_slots = 8;
    struct kin_dev *dev = NULL;
    CHECK_EQ_INT(kin_open(usb, NULL, 0, &s, KIN_DEPTH_11BIT, KIN_VIDEO_BAYER, &arena, &dev), 0);
    if (!dev) { usb_exit(usb); free(mem); return; }
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    int delivered[2] = { 0, 0 }, damaged[2] = { 0, 0 }, wrong[2] = { 0, 0 }, unknown[2] = { 0, 0 }, seen[2][NF];
    memset(seen, 0, sizeof seen);
    int idle = 0;
    for (int it = 0; it < 20000 && idle < 200; it++) {
        if (kin_poll(dev, 2) < 0) break;
        int any = 0;
        for (int st = 0; st < 2; st++) {
            struct kin_frame f;
            if (kin_frame_get(dev, st, &f)) continue;
            any = 1;
            delivered[st]++;
            const struct kin_frame_info *in = f.info;
            uint32_t pd = f.mode->pkt_data;
            int fi = -1;
            for (unsigned p = 0; p < in->n_pkts && fi < 0; p++) {
                if (kin_pkt_damaged(in, p)) continue;
                for (int cand = 0; cand < NF && fi < 0; cand++)
                    if (span_is(f.data, (size_t)p * pd, 64, cand)) fi = cand;
                break;
            }
            if (fi < 0) { unknown[st]++; kin_frame_release(dev, st, &f); continue; }
            seen[st][fi]++;
            if (in->damaged) damaged[st]++;
            for (unsigned p = 0; p < in->n_pkts; p++) {
                size_t len = p == in->n_pkts - 1u ? f.bytes - (size_t)p * pd : pd;
                if (!span_is(f.data, (size_t)p * pd, len, kin_pkt_damaged(in, p) ? -1 : fi)) {
                    /* a short packet keeps its bytes and zeroes only its tail */
                    size_t k = 0;
                    while (k < len && f.data[(size_t)p * pd + k] == pat((uint32_t)fi, (size_t)p * pd + k)) k++;
                    if (!kin_pkt_damaged(in, p) || !span_is(f.data, (size_t)p * pd + k, len - k, -1)) wrong[st]++;
                }
            }
            kin_frame_release(dev, st, &f);
        }
        idle = any ? 0 : idle + 1;
    }
    struct kin_stream_stats ds, vs;
    kin_stats(dev, 0, &ds);
    kin_stats(dev, 1, &vs);
    kin_stop_streams(dev);
    kin_close(dev);
    usb_exit(usb);
    free(mem);
    NOTE("truth depth: lost %llu bad_magic %llu bad_flag %llu jumps %llu truncated %llu stalled urbs %llu clean %u",
         (unsigned long long)rep.s[0].lost, (unsigned long long)rep.s[0].bad_magic, (unsigned long long)rep.s[0].bad_flag,
         (unsigned long long)rep.s[0].seq_jumps, (unsigned long long)rep.s[0].truncated,
         (unsigned long long)rep.s[0].stalled_urbs, rep.s[0].frames_clean);
    NOTE("ours depth: delivered %d (damaged %d), lost %u usb_err %u short %u bad_flag %u resyncs %u complete %u dropped %u",
         delivered[0], damaged[0], ds.pkts_lost, ds.pkts_usb_err, ds.pkts_short, ds.pkts_bad_flag, ds.resyncs,
         ds.frames_complete, ds.frames_dropped);
    NOTE("ours video: delivered %d (damaged %d), lost %u bad_magic %u complete %u dropped %u; truth clean %u",
         delivered[1], damaged[1], vs.pkts_lost, vs.pkts_bad_magic, vs.frames_complete, vs.frames_dropped,
         rep.s[1].frames_clean);
    for (int st = 0; st < 2; st++) {
        CHECK_EQ_INT(wrong[st], 0);   /* no stale or foreign byte anywhere */
        CHECK_EQ_INT(unknown[st], 0);
        for (int i = 0; i < NF; i++) CHECK(seen[st][i] <= 1);
    }
    /* every frame the synthesiser sent intact arrives undamaged (the consumer keeps up at SPEED=0
     * only if nothing went stale, so compare with complete + stale) */
    CHECK_EQ_INT(ds.frames_complete, rep.s[0].frames_clean);
    CHECK_EQ_INT(vs.frames_complete, rep.s[1].frames_clean);
    CHECK_EQ_INT(vs.pkts_bad_magic, rep.s[1].bad_magic);
    CHECK_EQ_INT(ds.pkts_bad_flag, rep.s[0].bad_flag);
    CHECK_EQ_INT(ds.pkts_short, rep.s[0].truncated);
    CHECK(ds.resyncs >= 2); /* the 9-packet burst and the bad flag */
    CHECK(ds.pkts_lost >= rep.s[0].lost);
    CHECK(delivered[0] + (int)ds.frames_stale > 0 && damaged[0] > 0);
}

int main(int argc, char **argv)
{
    (void)argc;
    avb_log_set_level(AVB_LOG_ERROR);
    if (!getenv("TEST_VERBOSE")) avb_log_threshold = -1;
    skip_reason = test_exec_under_shim(argv, "KIN_FLT_CHILD");
    test_scratch_open(&scr, "kin-flt");
    cap = test_scratch_file(&scr, "in.pcap");
    RUN(damage_accounting_matches_ground_truth);
    int r = test_summary();
    test_scratch_remove(&scr);
    return r;
}

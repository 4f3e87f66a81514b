/* SPDX-License-Identifier: Apache-2.0 */
/* bench_kinect.c — figures for the Kinect driver's per-frame work, each with a peer measured in
 * the same run: unpack11 vs a bit-by-bit unpacker, the packet state machine vs a bare memcpy of
 * the same payload, registration tables exact-integer vs double, per-frame mm / registration /
 * demosaic. Uses the real webnect depth frame when ../shared/data is present. Prints, asserts nothing. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../support/test.h"
#include "core/clock.h"
#include "core/log.h"
#include "kin_synth.h"
#include "kinect/kin_decode.h"
#include "kinect/kin_reg.h"
#include "kinect/kin_stream.h"
#include "kinect/kin_unpack.h"

static double ms_since(uint64_t t0, int reps) { return (double)(avb_now_ns() - t0) / 1e6 / reps; }

static void unpack_bits_ref(const uint8_t *in, uint16_t *out, size_t n)
{
    size_t bit = 0;
    for (size_t i = 0; i < n; i++) {
        uint16_t v = 0;
        for (int b = 0; b < 11; b++, bit++) v = (uint16_t)(v << 1 | (in[bit >> 3] >> (7 - (bit & 7)) & 1));
        out[i] = v;
    }
}

static uint8_t *slot;
static uint8_t *acq(void *c) { (void)c; return slot; }
static void del(void *c, uint8_t *b, const struct kin_frame_info *i) { (void)c; (void)b; (void)i; }

int main(void)
{
    avb_log_set_level(AVB_LOG_ERROR);
    static uint8_t packed[422400], rgbbuf[640 * 480 * 3], bayer[640 * 480];
    static uint16_t px[640 * 480], out[640 * 480];
    const char *dir = test_shared_data();
    int real = 0;
    if (dir && strlen(dir) < 4000) {
        char p[4200];
        snprintf(p, sizeof p, "%.4000s/kinect/webnect/depth.11bit.raw", dir);
        FILE *f = fopen(p, "rb");
        if (f) { real = fread(packed, 1, sizeof packed, f) == sizeof packed; fclose(f); }
    }
    if (!real) for (size_t i = 0; i < sizeof packed; i++) packed[i] = (uint8_t)(i * 2654435761u >> 13);
    for (size_t i = 0; i < sizeof bayer; i++) bayer[i] = (uint8_t)(i * 7 + (i >> 9));
    printf("input: %s depth frame\n", real ? "real webnect" : "synthetic");

    int R = 50;
    uint64_t t = avb_now_ns();
    for (int r = 0; r < R; r++) kin_unpack11(packed, sizeof packed, px, 640 * 480);
    double a = ms_since(t, R);
    t = avb_now_ns();
    for (int r = 0; r < 5; r++) unpack_bits_ref(packed, out, 640 * 480);
    double b = ms_since(t, 5);
    printf("unpack11 640x480:       ours %.3f ms/frame   peer bit-by-bit %.3f ms/frame (x%.1f)  same=%d\n", a, b, b / a,
           !memcmp(px, out, sizeof px));

    /* state machine: one depth frame of 242 packets (+ header parse, seq tracking, copy) */
    const struct kin_mode *m = kin_mode_get(KIN_DEPTH_11BIT);
    static uint8_t pkts[242][1760];
    static uint32_t lens[242];
    for (uint32_t i = 0; i < 242; i++) lens[i] = synth_packet(m, packed, 0, i, (uint8_t)i, i, pkts[i]);
    slot = malloc(m->frame_bytes);
    struct kin_sm sm;
    struct kin_sm_sink sink = { acq, del, NULL };
    kin_sm_init(&sm, m, KIN_DAMAGE_MARK, &sink);
    kin_sm_start(&sm);
    R = 200;
    t = avb_now_ns();
    for (int r = 0; r < R; r++)
        for (uint32_t i = 0; i < 242; i++) {
            pkts[i][5] = (uint8_t)(r * 242 + i); /* keep the sequence running */
            kin_sm_packet(&sm, pkts[i], lens[i], 0);
        }
    a = ms_since(t, R);
    t = avb_now_ns();
    for (int r = 0; r < R; r++)
        for (uint32_t i = 0; i < 242; i++) memcpy(slot + i * 1748, pkts[i] + 12, lens[i] - 12);
    b = ms_since(t, R);
    printf("state machine 242 pkts: ours %.3f ms/frame   peer bare memcpy %.3f ms/frame  (complete %u, lost %u)\n", a, b,
           sm.st.frames_complete, sm.st.pkts_lost);

    /* tables */
    struct kin_calib c;
    memset(&c, 0, sizeof c);
    float fz[4] = { 7.5f, 2.3f, 120.0f, 0.1042f };
    memcpy(&c.zp.emitter_dist_f32, &fz[0], 4);
    memcpy(&c.zp.rcmos_dist_f32, &fz[1], 4);
    memcpy(&c.zp.ref_dist_f32, &fz[2], 4);
    memcpy(&c.zp.ref_pixel_f32, &fz[3], 4);
    c.const_shift = 200;
    static const int32_t rp[29] = { 2048330528, 1964, 56, -26, 600, 6161, -13, 2825, 684, 5, 6434, 10062, 130801, 0, 0,
                                    170, 136, 2095986, 890, 763, 2096378, 134215474, 134217093, 134216989, 134216925, 0,
                                    134216984, 0, 134214659 };
    memcpy(&c.reg, rp, sizeof rp);
    static uint16_t mm[2048];
    static int32_t sh[KIN_MM_MAX], shd[KIN_MM_MAX];
    R = 20;
    t = avb_now_ns();
    for (int r = 0; r < R; r++) { kin_reg_mm_table(&c, mm); kin_reg_shift_table(&c, sh); }
    a = ms_since(t, R);
    t = avb_now_ns();
    volatile double sink_d = 0;
    for (int r = 0; r < R; r++) {
        double ps = 1.0 / (double)(fz[3] * 2.0f * 10.0f), pb = (double)2.4f * ps * 10, rpix = (double)fz[2] * ps * 10;
        for (int i = 0; i < 2048; i++) { double tt = ((i - 800.0) / 4.0 - 0.375) * fz[3]; sink_d += 10 * (tt * fz[2] / (fz[0] - tt) + fz[2]); }
        for (int i = 1; i < KIN_MM_MAX; i++) shd[i] = (int32_t)((pb * (i * ps - rpix) / (i * ps) + 0.375) * 256);
    }
    b = ms_since(t, R);
    printf("mm + shift tables:      ours (int128 exact) %.3f ms   peer (double) %.3f ms  (init only)\n", a, b);

    static uint8_t mem[4 << 20];
    struct avb_arena ar;
    avb_arena_init(&ar, "bench", mem, sizeof mem);
    static struct kin_reg reg;
    t = avb_now_ns();
    kin_reg_init(&reg, &c, &ar);
    printf("kin_reg_init (all tables incl. 640x480): %.3f ms\n", ms_since(t, 1));
    kin_unpack11(packed, sizeof packed, px, 640 * 480);
    R = 50;
    t = avb_now_ns();
    for (int r = 0; r < R; r++) kin_depth_to_mm(&reg, px, out, 640 * 480);
    a = ms_since(t, R);
    t = avb_now_ns();
    for (int r = 0; r < R; r++) kin_depth_register(&reg, px, out);
    b = ms_since(t, R);
    printf("per frame: depth->mm %.3f ms   registration %.3f ms\n", a, b);
    t = avb_now_ns();
    for (int r = 0; r < 20; r++) kin_bayer_to_rgb(bayer, rgbbuf, 640, 480);
    a = ms_since(t, 20);
    t = avb_now_ns();
    for (int r = 0; r < 20; r++) kin_bayer_to_grey(bayer, rgbbuf, 640, 480);
    b = ms_since(t, 20);
    printf("per frame: bayer->rgb %.3f ms   bayer->grey %.3f ms   (30 fps budget 33.3 ms)\n", a, b);
    /* The preprocess stage per frame: the step-by-step reference (what it ran before the fused
     * decoders) vs the one-pass decoders (what it runs now), best of 30 (the host is shared). */
    static uint16_t mm2[640 * 480], regd[640 * 480];
    static uint8_t luma[640 * 480], avg[640 * 480];
    double ub[2] = { 1e9, 1e9 };
    for (int r = 0; r < 30; r++) {
        uint64_t t1 = avb_now_ns();
        kin_unpack11(packed, sizeof packed, px, 640 * 480);
        uint64_t t2 = avb_now_ns();
        kin_depth_decode(NULL, packed, sizeof packed, NULL, px, NULL, NULL);
        uint64_t t3 = avb_now_ns();
        if ((t2 - t1) / 1e6 < ub[0]) ub[0] = (t2 - t1) / 1e6;
        if ((t3 - t2) / 1e6 < ub[1]) ub[1] = (t3 - t2) / 1e6;
    }
    printf("unpack only (raw) per frame: reference %.3f ms   decoder (%s) %.3f ms\n", ub[0], kin_decode_simd_name(), ub[1]);
    double best[6] = { 1e9, 1e9, 1e9, 1e9, 1e9, 1e9 };
    for (int r = 0; r < 30; r++) {
        uint64_t t1 = avb_now_ns();
        kin_unpack11(packed, sizeof packed, px, 640 * 480);
        kin_depth_to_mm(&reg, px, mm2, 640 * 480);
        kin_depth_register(&reg, px, regd);
        uint64_t t2 = avb_now_ns();
        kin_depth_decode_scalar(&reg, packed, sizeof packed, NULL, NULL, NULL, regd);
        uint64_t t3 = avb_now_ns();
        kin_depth_decode(&reg, packed, sizeof packed, NULL, NULL, NULL, regd);
        uint64_t t4 = avb_now_ns();
        kin_bayer_to_rgb(bayer, rgbbuf, 640, 480);
        for (int i = 0; i < 640 * 480; i++) {
            const uint8_t *q = rgbbuf + 3 * i;
            luma[i] = (uint8_t)((77 * q[0] + 150 * q[1] + 29 * q[2] + 128) >> 8);
            avg[i] = (uint8_t)((q[0] + q[1] + q[2]) / 3);
        }
        uint64_t t5 = avb_now_ns();
        kin_bayer_decode_scalar(bayer, 640, 480, NULL, luma, avg);
        uint64_t t6 = avb_now_ns();
        kin_bayer_decode(bayer, 640, 480, NULL, luma, avg);
        uint64_t t7 = avb_now_ns();
        const uint64_t d[6] = { t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5, t7 - t6 };
        for (int k = 0; k < 6; k++) if (d[k] / 1e6 < best[k]) best[k] = d[k] / 1e6;
    }
    printf("preprocess depth per frame (%s): reference unpack+mm+register %.3f ms   fused scalar %.3f ms   fused %s %.3f ms (%.1fx)\n",
           kin_decode_simd_name(), best[0], best[1], kin_decode_simd_name(), best[2], best[0] / best[2]);
    printf("preprocess video per frame: reference rgb+luma+avg %.3f ms   fused scalar %.3f ms   fused %s %.3f ms (%.1fx)\n",
           best[3], best[4], kin_decode_simd_name(), best[5], best[3] / best[5]);
    free(slot);
    (void)sink_d;
    if (shd[1200] != sh[1200]) printf("(double shift[1200] %d vs %d)\n", shd[1200], sh[1200]);
    return 0;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_stream_u16.c — the state machine's unpacked delivery (kin_sm_set_unpack11) against the
 * packed one followed by kin_depth_decode: two machines fed the same packets, every delivered frame
 * must hold exactly the decoder's raw output for the packed twin, with the same frame info and the
 * same counters, under clean streams, hand-made damage and seeded random faults (lost, short, long,
 * truncated, bad-magic, bad-flag, USB-error and idle packets, slots missing, stale slot contents). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/log.h"

#include "../support/test.h"
#include "kin_synth.h"
#include "kinect/kin_decode.h"
#include "kinect/kin_stream.h"

#define NSLOT 3
#define NPIX (KIN_DEPTH_W * KIN_DEPTH_H)

struct side {
    uint8_t *slot[NSLOT];
    int busy[NSLOT], avail;
    uint8_t *last_buf;
    struct kin_frame_info last;
    int delivered;
    struct kin_sm sm;
};
static struct side A, B; /* A: wire bytes; B: unpacked */

static uint8_t *s_acquire(void *ctx)
{
    struct side *s = ctx;
    for (int i = 0; i < s->avail; i++) if (!s->busy[i]) { s->busy[i] = 1; return s->slot[i]; }
    return NULL;
}
static void s_deliver(void *ctx, uint8_t *buf, const struct kin_frame_info *info)
{
    struct side *s = ctx;
    s->last_buf = buf;
    s->last = *info;
    s->delivered++;
}
static void s_release(struct side *s, const uint8_t *buf)
{
    for (int i = 0; i < NSLOT; i++) if (s->slot[i] == buf) s->busy[i] = 0;
}

static const struct kin_mode *M;
static uint8_t frame[KIN_DEPTH11_ROW_BYTES * KIN_DEPTH_H]; /* the packed frame being sent */
static uint8_t pkt[2048];
static uint16_t want_raw[NPIX];
static uint32_t rng = 12345;
static uint32_t rnd(void) { rng = rng * 1664525u + 1013904223u; return rng >> 8; }

static void side_init(struct side *s, uint8_t policy, int avail, int u16)
{
    uint32_t bytes = u16 ? KIN_SM_U16_BYTES : M->frame_bytes;
    for (int i = 0; i < NSLOT; i++) {
        if (!s->slot[i]) s->slot[i] = malloc(KIN_SM_U16_BYTES);
        for (uint32_t j = 0; j < bytes; j++) s->slot[i][j] = (uint8_t)rnd(); /* stale content */
        s->busy[i] = 0;
    }
    s->avail = avail;
    s->delivered = 0;
    struct kin_sm_sink sink = { s_acquire, s_deliver, s };
    CHECK_EQ_INT(kin_sm_init(&s->sm, M, policy, &sink), 0);
    if (u16) CHECK_EQ_INT(kin_sm_set_unpack11(&s->sm, kin_depth_unpack_groups), 0);
    kin_sm_start(&s->sm);
}

static void setup(uint8_t policy, int avail)
{
    M = kin_mode_get(KIN_DEPTH_11BIT);
    side_init(&A, policy, avail, 0);
    side_init(&B, policy, avail, 1);
}

static void new_frame(void) { for (size_t j = 0; j < sizeof frame; j++) frame[j] = (uint8_t)rnd(); }

static void both(const uint8_t *p, uint32_t len, int status)
{
    kin_sm_packet(&A.sm, p, len, status);
    kin_sm_packet(&B.sm, p, len, status);
}

static int failures;
/* After each packet: a delivery on one side is a delivery on the other, with the same info and the
 * decoder's raw output of A's frame in B's slot; then both slots go back. */
static void compare(void)
{
    CHECK_EQ_INT(A.delivered, B.delivered);
    if (!A.delivered || !B.delivered) return;
    A.delivered = B.delivered = 0;
    CHECK(!memcmp(&A.last, &B.last, sizeof A.last));
    CHECK_EQ_INT(kin_depth_decode_scalar(NULL, A.last_buf, M->frame_bytes, &A.last, want_raw, NULL, NULL), 0);
    if (memcmp(want_raw, B.last_buf, sizeof want_raw)) {
        const uint16_t *got = (const uint16_t *)(const void *)B.last_buf;
        int k = 0;
        while (want_raw[k] == got[k]) k++;
        if (failures++ < 3)
            fprintf(stderr, "frame %u: pixel %d (row %d): %u, decoder %u; damaged pkts %u rows %u\n",
                    A.last.frame_seq, k, k / KIN_DEPTH_W, got[k], want_raw[k], A.last.damaged_pkts, A.last.damaged_rows);
        if (failures < 3) for (int i = 0; i < 242; i++) if (kin_pkt_damaged(&A.last, (unsigned)i)) fprintf(stderr, " pkt %d", i);
        if (failures < 3) { for (int r = 0; r < 480; r++) if (kin_row_damaged(&A.last, (unsigned)r)) fprintf(stderr, " row %d", r); fprintf(stderr, "\n"); }
        CHECK(0);
    }
    s_release(&A, A.last_buf);
    s_release(&B, B.last_buf);
}

static uint8_t seq = 77;
static uint32_t ts = 5000;

/* Sends frame packets [from, to), skipping [skip_a, skip_b) (they consume a seq). */
static void feed(uint32_t from, uint32_t to, int skip_a, int skip_b)
{
    for (uint32_t i = from; i < to; i++) {
        uint32_t len = synth_packet(M, frame, 0, i, seq++, ts += 8262, pkt);
        if (!((int)i >= skip_a && (int)i < skip_b)) { both(pkt, len, 0); compare(); }
    }
}

static int stats_same(void) { return !memcmp(&A.sm.st, &B.sm.st, sizeof A.sm.st); }

TEST(clean_frames_are_the_decoder_raw)
{
    setup(KIN_DAMAGE_MARK, 3);
    for (int f = 0; f < 4; f++) { new_frame(); feed(0, 242, -1, -1); }
    CHECK_EQ_INT(B.sm.st.frames_complete, 4);
    CHECK(stats_same());
}

TEST(hand_made_damage)
{
    setup(KIN_DAMAGE_MARK, 3);
    static const int skips[][2] = { { 0, 1 }, { 1, 2 }, { 10, 11 }, { 40, 45 }, { 240, 241 }, { 241, 242 }, { 120, 122 } };
    for (unsigned k = 0; k < sizeof skips / sizeof skips[0]; k++) {
        new_frame();
        feed(0, 242, skips[k][0], skips[k][1]);
    }
    /* a short packet, then a long one, in one frame */
    new_frame();
    feed(0, 30, -1, -1);
    uint32_t len = synth_packet(M, frame, 0, 30, seq++, ts += 8262, pkt);
    both(pkt, 12 + 700, 0);
    len = synth_packet(M, frame, 0, 31, seq++, ts += 8262, pkt);
    memset(pkt + len, 0x55, 40);
    both(pkt, len + 40, 0);
    feed(32, 242, -1, -1);
    CHECK(B.sm.st.frames_damaged >= 7);
    CHECK(stats_same());
}

/* Random faults packet by packet (30 in `span` packets: span 1000 damages nearly every frame, 30000
 * leaves most clean), now and then no slot; DROP and MARK. */
static void random_faults(uint8_t policy, int frames, uint32_t span)
{
    setup(policy, 2);
    for (int f = 0; f < frames; f++) {
        new_frame();
        A.avail = B.avail = f % 7 == 3 ? 0 : 2; /* now and then no slot for a new frame */
        for (uint32_t i = 0; i < 242; i++) {
            uint32_t len = synth_packet(M, frame, 0, i, seq, ts += 8262, pkt);
            uint32_t r = rnd() % span;
            if (r < 8) { seq++; continue; }                                   /* lost */
            if (r < 10) { seq += 7; continue; }                               /* a burst: resync */
            if (r < 16) len = 12 + rnd() % (len - 12);                        /* short */
            else if (r < 19) { memset(pkt + len, 0x33, 16); len += 1 + rnd() % 16; } /* long */
            else if (r < 21) len = rnd() % 12;                                /* truncated */
            else if (r < 23) pkt[0] = 'X';                                    /* bad magic */
            else if (r < 25) pkt[KIN_PKT_OFF_FLAG] = 0x72;                    /* out of place */
            else if (r < 27) { both(pkt, len, -EIO); seq++; continue; }       /* USB error */
            else if (r < 30) { both(pkt, 0, 0); }                             /* idle */
            seq++;
            both(pkt, len, 0);
            compare();
        }
    }
    CHECK(stats_same());
}

TEST(random_faults_mark)
{
    random_faults(KIN_DAMAGE_MARK, 60, 1000);
    CHECK(B.sm.st.frames_damaged > 20 && B.sm.st.frames_no_slot > 0 && B.sm.st.resyncs > 0);
}
TEST(random_faults_drop)
{
    random_faults(KIN_DAMAGE_DROP, 60, 30000);
    CHECK(B.sm.st.frames_complete > 20 && B.sm.st.frames_dropped > 0);
}

TEST(only_11bit_depth)
{
    struct kin_sm sm;
    struct kin_sm_sink sink = { s_acquire, s_deliver, &A };
    CHECK_EQ_INT(kin_sm_init(&sm, kin_mode_get(KIN_VIDEO_BAYER), KIN_DAMAGE_MARK, &sink), 0);
    CHECK_EQ_INT(kin_sm_set_unpack11(&sm, kin_depth_unpack_groups), -EINVAL);
    CHECK_EQ_INT(kin_sm_init(&sm, kin_mode_get(KIN_DEPTH_10BIT), KIN_DAMAGE_MARK, &sink), 0);
    CHECK_EQ_INT(kin_sm_set_unpack11(&sm, kin_depth_unpack_groups), -EINVAL);
}

int main(void)
{
    avb_log_set_level(AVB_LOG_ERROR);
    RUN(clean_frames_are_the_decoder_raw);
    RUN(hand_made_damage);
    RUN(random_faults_mark);
    RUN(random_faults_drop);
    RUN(only_11bit_depth);
    return test_summary();
}

/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_stream.c — the packet state machine under every fault, damage accounting. */
#include <errno.h>
#include <stdlib.h>

#include "core/log.h"

#include "../support/test.h"
#include "kin_synth.h"
#include "kinect/kin_stream.h"

/* ---- a test sink: up to 4 slots, records deliveries ---- */
#define NSLOT 4
static uint8_t *slots[NSLOT];
static int slot_busy[NSLOT], n_slots_avail;
static struct kin_frame_info got[64];
static uint8_t *got_buf[64];
static int n_got;

static uint8_t *t_acquire(void *ctx)
{
    (void)ctx;
    for (int i = 0; i < n_slots_avail; i++) if (!slot_busy[i]) { slot_busy[i] = 1; return slots[i]; }
    return NULL;
}
static void t_deliver(void *ctx, uint8_t *buf, const struct kin_frame_info *info)
{
    (void)ctx;
    got[n_got] = *info;
    got_buf[n_got++] = buf;
}
static void t_release(uint8_t *buf) { for (int i = 0; i < NSLOT; i++) if (slots[i] == buf) slot_busy[i] = 0; }

static const struct kin_mode *M; /* depth 11-bit: 242 packets of 1748, last 1132 */
static struct kin_sm sm;
static uint8_t pkt[2048];
static uint8_t seq;
static uint32_t ts;

static void setup(uint8_t policy, int avail)
{
    M = kin_mode_get(KIN_DEPTH_11BIT);
    for (int i = 0; i < NSLOT; i++) {
        if (!slots[i]) slots[i] = malloc(M->frame_bytes);
        memset(slots[i], 0xCC, M->frame_bytes); /* "stale" content */
        slot_busy[i] = 0;
    }
    n_slots_avail = avail;
    n_got = 0;
    struct kin_sm_sink s = { t_acquire, t_deliver, NULL };
    CHECK_EQ_INT(kin_sm_init(&sm, M, policy, &s), 0);
    kin_sm_start(&sm);
    seq = 200;
    ts = 1000;
}

/* Feeds packets [from, to) of frame f; skip_mask packets are not sent (but consume a seq). */
static void feed(uint32_t f, uint32_t from, uint32_t to, int skip_a, int skip_b)
{
    for (uint32_t i = from; i < to; i++) {
        uint32_t len = synth_packet(M, NULL, f, i, seq, ts, pkt);
        if (!((int)i >= skip_a && (int)i < skip_b)) kin_sm_packet(&sm, pkt, len, 0);
        seq++;
        ts += 8262; /* 2,002,155 ticks per frame / 242 (docs/reference/kinect-v1-protocol.md#timestamps) */
    }
}
static void feed_frame(uint32_t f) { feed(f, 0, synth_n_pkts(M), -1, -1); }

/* Checks that span of packet i in buf is frame f's data (or zero when zeroed). */
static int span_is(const uint8_t *buf, uint32_t f, uint32_t i, int zero)
{
    uint32_t n = synth_n_pkts(M), len = i == n - 1 ? M->frame_bytes - (n - 1) * M->pkt_data : M->pkt_data;
    for (uint32_t j = 0; j < len; j++) {
        uint8_t want = zero ? 0 : synth_byte(f, i, j);
        if (buf[i * M->pkt_data + j] != want) return 0;
    }
    return 1;
}
static int frame_is(const uint8_t *buf, uint32_t f)
{
    for (uint32_t i = 0; i < synth_n_pkts(M); i++) if (!span_is(buf, f, i, 0)) return 0;
    return 1;
}

TEST(clean_frames_and_u8_seq_wrap)
{
    setup(KIN_DAMAGE_MARK, 4);
    uint32_t ts_eof = 0;
    for (uint32_t f = 0; f < 3; f++) { feed_frame(f); ts_eof = ts - 8262; }
    CHECK_EQ_INT(n_got, 3);
    CHECK_EQ_INT(sm.st.frames_complete, 3);
    CHECK_EQ_INT(sm.st.pkts_ok, 3 * 242);
    CHECK_EQ_INT(sm.st.pkts_lost, 0);
    CHECK_EQ_INT(sm.st.resyncs, 0);
    CHECK(frame_is(got_buf[0], 0) && frame_is(got_buf[1], 1) && frame_is(got_buf[2], 2));
    CHECK_EQ_INT(got[2].timestamp, ts_eof); /* the end-of-frame packet's */
    CHECK_EQ_INT(got[0].damaged, 0);
    CHECK_EQ_INT(got[1].frame_seq, 2);
    CHECK_EQ_INT(sm.state, KIN_SM_GAP);
}

TEST(start_mid_frame_hunts_for_sof)
{
    setup(KIN_DAMAGE_MARK, 4);
    feed(0, 100, 242, -1, -1);
    CHECK_EQ_INT(sm.state, KIN_SM_HUNT);
    CHECK_EQ_INT(sm.st.pkts_hunting, 142);
    CHECK_EQ_INT(n_got, 0);
    feed_frame(1);
    CHECK_EQ_INT(n_got, 1);
    CHECK(frame_is(got_buf[0], 1));
    CHECK_EQ_INT(sm.st.frames_dropped, 0);
}

TEST(one_lost_packet_mark_zero_fills_and_maps_rows)
{
    setup(KIN_DAMAGE_MARK, 1);
    feed(0, 0, 242, 10, 11);
    CHECK_EQ_INT(n_got, 1);
    CHECK_EQ_INT(sm.st.pkts_lost, 1);
    CHECK_EQ_INT(sm.st.frames_damaged, 1);
    CHECK_EQ_INT(got[0].damaged, 1);
    CHECK_EQ_INT(got[0].damaged_pkts, 1);
    CHECK(kin_pkt_damaged(&got[0], 10) && !kin_pkt_damaged(&got[0], 9) && !kin_pkt_damaged(&got[0], 11));
    CHECK(span_is(got_buf[0], 0, 10, 1)); /* zeros, not 0xCC from before */
    CHECK(span_is(got_buf[0], 0, 9, 0) && span_is(got_buf[0], 0, 11, 0));
    /* bytes 17480..19227 at 880 bytes per row: rows 19, 20, 21 */
    CHECK_EQ_INT(got[0].damaged_rows, 3);
    CHECK(kin_row_damaged(&got[0], 19) && kin_row_damaged(&got[0], 21) && !kin_row_damaged(&got[0], 18) &&
          !kin_row_damaged(&got[0], 22));
}

TEST(no_stale_bytes_when_a_slot_is_reused)
{
    setup(KIN_DAMAGE_MARK, 1);
    feed_frame(0);
    CHECK_EQ_INT(n_got, 1);
    t_release(got_buf[0]); /* consumer gives the slot back: it still holds frame 0 */
    feed(1, 0, 242, 50, 53);
    CHECK_EQ_INT(n_got, 2);
    CHECK(got_buf[1] == got_buf[0]);
    for (uint32_t i = 50; i < 53; i++) CHECK(span_is(got_buf[1], 1, i, 1));
    CHECK(span_is(got_buf[1], 1, 49, 0) && span_is(got_buf[1], 1, 53, 0));
    CHECK_EQ_INT(got[1].damaged_pkts, 3);
}

TEST(damaged_frame_dropped_under_drop_policy)
{
    setup(KIN_DAMAGE_DROP, 2);
    feed(0, 0, 242, 10, 11);
    feed_frame(1);
    CHECK_EQ_INT(n_got, 1);
    CHECK(frame_is(got_buf[0], 1));
    CHECK_EQ_INT(sm.st.frames_dropped, 1);
    CHECK_EQ_INT(sm.st.frames_complete, 1);
    CHECK_EQ_INT(sm.st.frames_damaged, 0);
}

TEST(burst_of_5_keeps_sync_6_resyncs)
{
    setup(KIN_DAMAGE_MARK, 4);
    feed(0, 0, 242, 100, 105);
    CHECK_EQ_INT(n_got, 1);
    CHECK_EQ_INT(got[0].damaged_pkts, 5);
    CHECK_EQ_INT(sm.st.resyncs, 0);
    feed(1, 0, 242, 100, 106);
    CHECK_EQ_INT(n_got, 1);
    CHECK_EQ_INT(sm.st.resyncs, 1);
    CHECK_EQ_INT(sm.st.frames_dropped, 1);
    CHECK_EQ_INT(sm.st.pkts_lost, 11);
    CHECK_EQ_INT(sm.st.pkts_hunting, 242 - 106);
    feed_frame(2);
    CHECK_EQ_INT(n_got, 2);
    CHECK(frame_is(got_buf[1], 2));
}

TEST(lost_end_of_frame_completes_by_skip)
{
    setup(KIN_DAMAGE_MARK, 4);
    feed(0, 0, 242, 240, 242);   /* last two packets lost */
    uint32_t ts_last = ts - 3 * 8262; /* packet 239's */
    CHECK_EQ_INT(n_got, 0);
    feed_frame(1);               /* its SOF shows the gap of 2: frame 0 ends there */
    CHECK_EQ_INT(n_got, 2);
    CHECK_EQ_INT(got[0].damaged_pkts, 2);
    CHECK(kin_pkt_damaged(&got[0], 240) && kin_pkt_damaged(&got[0], 241));
    CHECK_EQ_INT(got[0].timestamp, ts_last);
    CHECK(span_is(got_buf[0], 0, 241, 1));
    CHECK(frame_is(got_buf[1], 1));
    CHECK_EQ_INT(got[1].damaged, 0);
}

TEST(lost_start_of_frame_begins_damaged_frame)
{
    setup(KIN_DAMAGE_MARK, 4);
    feed_frame(0);
    feed(1, 0, 242, 0, 2); /* SOF and packet 1 lost: seen in GAP as a gap of 2 */
    CHECK_EQ_INT(n_got, 2);
    CHECK_EQ_INT(got[1].damaged_pkts, 2);
    CHECK(span_is(got_buf[1], 1, 0, 1) && span_is(got_buf[1], 1, 2, 0));
    CHECK_EQ_INT(sm.st.resyncs, 0);
}

TEST(sequence_jump_resyncs)
{
    setup(KIN_DAMAGE_MARK, 4);
    feed(0, 0, 120, -1, -1);
    seq += 77; /* jump */
    feed(0, 120, 242, -1, -1);
    CHECK_EQ_INT(sm.st.resyncs, 1);
    CHECK_EQ_INT(sm.st.frames_dropped, 1);
    CHECK_EQ_INT(n_got, 0);
    feed_frame(1);
    CHECK_EQ_INT(n_got, 1);
}

TEST(bad_magic_and_truncated_count_and_show_as_loss)
{
    setup(KIN_DAMAGE_MARK, 4);
    feed(0, 0, 30, -1, -1);
    uint32_t len = synth_packet(M, NULL, 0, 30, seq, ts, pkt);
    pkt[0] = 'X';
    kin_sm_packet(&sm, pkt, len, 0);
    seq++;
    len = synth_packet(M, NULL, 0, 31, seq, ts, pkt);
    kin_sm_packet(&sm, pkt, 7, 0); /* truncated header */
    seq++;
    len = synth_packet(M, NULL, 0, 32, seq, ts, pkt);
    kin_sm_packet(&sm, pkt, len, -EXDEV); /* USB error status */
    seq++;
    feed(0, 33, 242, -1, -1);
    CHECK_EQ_INT(sm.st.pkts_bad_magic, 1);
    CHECK_EQ_INT(sm.st.pkts_truncated, 1);
    CHECK_EQ_INT(sm.st.pkts_usb_err, 1);
    CHECK_EQ_INT(sm.st.pkts_lost, 3);
    CHECK_EQ_INT(n_got, 1);
    CHECK_EQ_INT(got[0].damaged_pkts, 3);
    CHECK(kin_pkt_damaged(&got[0], 30) && kin_pkt_damaged(&got[0], 32));
}

TEST(bad_flags_resync)
{
    setup(KIN_DAMAGE_MARK, 4);
    feed(0, 0, 50, -1, -1);
    uint32_t len = synth_packet(M, NULL, 0, 50, seq++, ts, pkt);
    pkt[3] = 0x82; /* a video flag on the depth stream */
    kin_sm_packet(&sm, pkt, len, 0);
    CHECK_EQ_INT(sm.st.pkts_bad_flag, 1);
    CHECK_EQ_INT(sm.state, KIN_SM_HUNT);
    CHECK_EQ_INT(sm.st.frames_dropped, 1);
    feed(0, 51, 242, -1, -1);
    CHECK_EQ_INT(n_got, 0);
    /* early end-of-frame flag */
    feed(1, 0, 100, -1, -1);
    len = synth_packet(M, NULL, 1, 241, seq++, ts, pkt); /* flag 0x75 at index 100 */
    kin_sm_packet(&sm, pkt, len, 0);
    CHECK_EQ_INT(sm.st.pkts_bad_flag, 2);
    CHECK_EQ_INT(sm.st.resyncs, 2);
    /* missing end flag: a middle packet where the last should be */
    feed(2, 0, 241, -1, -1);
    len = synth_packet(M, NULL, 2, 100, seq++, ts, pkt);
    kin_sm_packet(&sm, pkt, len, 0);
    CHECK_EQ_INT(sm.st.pkts_bad_flag, 3);
    CHECK_EQ_INT(n_got, 0);
    /* a start-of-frame in mid frame restarts at once */
    feed(3, 0, 60, -1, -1);
    feed_frame(4);
    CHECK_EQ_INT(n_got, 1);
    CHECK(frame_is(got_buf[0], 4));
}

TEST(long_and_short_packets)
{
    setup(KIN_DAMAGE_MARK, 4);
    feed(0, 0, 20, -1, -1);
    uint32_t len = synth_packet(M, NULL, 0, 20, seq++, ts, pkt);
    memset(pkt + len, 0x77, 60);
    kin_sm_packet(&sm, pkt, len + 60, 0); /* long: dropped, sync kept */
    len = synth_packet(M, NULL, 0, 21, seq++, ts, pkt);
    kin_sm_packet(&sm, pkt, 12 + 1000, 0); /* short: 1000 of 1748 bytes */
    feed(0, 22, 242, -1, -1);
    CHECK_EQ_INT(sm.st.pkts_long, 1);
    CHECK_EQ_INT(sm.st.pkts_short, 1);
    CHECK_EQ_INT(sm.st.resyncs, 0);
    CHECK_EQ_INT(n_got, 1);
    CHECK_EQ_INT(got[0].damaged_pkts, 2);
    CHECK(span_is(got_buf[0], 0, 20, 1));
    const uint8_t *b = got_buf[0] + 21 * 1748;
    CHECK(b[0] == synth_byte(0, 21, 0) && b[999] == synth_byte(0, 21, 999) && b[1000] == 0 && b[1747] == 0);
}

TEST(idle_zero_length_packets_ignored)
{
    setup(KIN_DAMAGE_MARK, 4);
    for (uint32_t i = 0; i < 242; i++) {
        uint32_t len = synth_packet(M, NULL, 0, i, seq++, ts, pkt);
        kin_sm_packet(&sm, pkt, len, 0);
        kin_sm_packet(&sm, pkt, 0, 0);
        kin_sm_packet(&sm, pkt, 0, 0);
    }
    CHECK_EQ_INT(sm.st.pkts_idle, 484);
    CHECK_EQ_INT(n_got, 1);
    CHECK_EQ_INT(got[0].damaged, 0);
    CHECK(frame_is(got_buf[0], 0));
}

TEST(device_gone_mid_frame)
{
    setup(KIN_DAMAGE_MARK, 4);
    feed(0, 0, 100, -1, -1);
    kin_sm_stop(&sm);
    CHECK_EQ_INT(sm.state, KIN_SM_STOPPED);
    CHECK_EQ_INT(sm.st.frames_dropped, 1);
    feed(0, 100, 242, -1, -1);
    feed_frame(1);
    CHECK_EQ_INT(n_got, 0);
    CHECK_EQ_INT(sm.st.pkts_ok, 100);
}

TEST(no_free_slot_counts_and_keeps_sync)
{
    setup(KIN_DAMAGE_MARK, 1);
    feed_frame(0);
    feed_frame(1); /* slot still held by the consumer */
    CHECK_EQ_INT(n_got, 1);
    CHECK_EQ_INT(sm.st.frames_no_slot, 1);
    CHECK_EQ_INT(sm.st.frames_dropped, 0); /* one lost frame, one counter */
    t_release(got_buf[0]);
    feed_frame(2);
    CHECK_EQ_INT(n_got, 2);
    CHECK(frame_is(got_buf[1], 2));
    CHECK_EQ_INT(sm.st.resyncs, 0);
}

TEST(video_stream_flags)
{
    M = kin_mode_get(KIN_VIDEO_BAYER);
    for (int i = 0; i < NSLOT; i++) slot_busy[i] = 0;
    n_slots_avail = 2;
    n_got = 0;
    struct kin_sm_sink s = { t_acquire, t_deliver, NULL };
    CHECK_EQ_INT(kin_sm_init(&sm, M, KIN_DAMAGE_MARK, &s), 0);
    kin_sm_start(&sm);
    CHECK_EQ_INT(sm.n_pkts, 162);
    CHECK_EQ_INT(sm.last_data, 12);
    feed_frame(0);
    CHECK_EQ_INT(n_got, 1);
    CHECK(frame_is(got_buf[0], 0));
}

int main(void)
{
    avb_log_set_level(AVB_LOG_ERROR);
    RUN(clean_frames_and_u8_seq_wrap);
    RUN(start_mid_frame_hunts_for_sof);
    RUN(one_lost_packet_mark_zero_fills_and_maps_rows);
    RUN(no_stale_bytes_when_a_slot_is_reused);
    RUN(damaged_frame_dropped_under_drop_policy);
    RUN(burst_of_5_keeps_sync_6_resyncs);
    RUN(lost_end_of_frame_completes_by_skip);
    RUN(lost_start_of_frame_begins_damaged_frame);
    RUN(sequence_jump_resyncs);
    RUN(bad_magic_and_truncated_count_and_show_as_loss);
    RUN(bad_flags_resync);
    RUN(long_and_short_packets);
    RUN(idle_zero_length_packets_ignored);
    RUN(device_gone_mid_frame);
    RUN(no_free_slot_counts_and_keeps_sync);
    RUN(video_stream_flags);
    return test_summary();
}

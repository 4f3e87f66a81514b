/* SPDX-License-Identifier: Apache-2.0 */
/* kin_stream.c — the packet state machine (contract in kin_stream.h). */
#include "kinect/kin_stream.h"

#include <errno.h>
#include <string.h>

#include "core/log.h"

/* Position in the frame: the low nibble of the flag (kin_wire.h), 0 for anything else. */
enum { POS_BAD = 0, POS_SOF = KIN_PKT_POS_SOF, POS_MID = KIN_PKT_POS_MID, POS_EOF = KIN_PKT_POS_EOF };

const char *kin_sm_state_name(enum kin_sm_state s)
{
    static const char *const names[] = { "STOPPED", "HUNT", "GAP", "FRAME" };
    return (unsigned)s < 4 ? names[s] : "?";
}

int kin_sm_init(struct kin_sm *sm, const struct kin_mode *m, uint8_t policy, const struct kin_sm_sink *sink)
{
    memset(sm, 0, sizeof *sm);
    uint32_t n = (m->frame_bytes + m->pkt_data - 1) / m->pkt_data;
    if (n < 2 || n > KIN_MAX_PKTS || !m->row_bytes || m->frame_bytes / m->row_bytes > KIN_MAX_ROWS) {
        LOG_E("kinect", "mode %s: %u packets / %u rows per frame exceed the limits", m->name, n,
              m->row_bytes ? m->frame_bytes / m->row_bytes : 0);
        return -EINVAL;
    }
    sm->flag_base = m->stream == KIN_STREAM_DEPTH ? KIN_PKT_STREAM_DEPTH : KIN_PKT_STREAM_VIDEO;
    sm->policy = policy;
    sm->stream = m->stream;
    sm->n_pkts = (uint16_t)n;
    sm->pkt_data = m->pkt_data;
    sm->last_data = (uint16_t)(m->frame_bytes - (n - 1) * m->pkt_data);
    sm->row_bytes = m->row_bytes;
    sm->rows = (uint16_t)(m->frame_bytes / m->row_bytes);
    sm->frame_bytes = m->frame_bytes;
    sm->sink = *sink;
    sm->state = KIN_SM_STOPPED;
    return 0;
}

int kin_sm_set_unpack11(struct kin_sm *sm, kin_sm_unpack_fn *unpack)
{
    if (sm->stream != KIN_STREAM_DEPTH || sm->row_bytes != KIN_DEPTH_W * 11 / 8 || sm->rows != KIN_DEPTH_H || !unpack) {
        LOG_E("kinect", "unpacked delivery: only for 11-bit 640x480 depth (row %u bytes, %u rows)", sm->row_bytes, sm->rows);
        return -EINVAL;
    }
    sm->unpack11 = unpack;
    return 0;
}

void kin_sm_start(struct kin_sm *sm)
{
    sm->buf = NULL;
    sm->carry_idx = 0;
    sm->idx = 0;
    sm->state = KIN_SM_HUNT;
}

static inline uint32_t span_len(const struct kin_sm *sm, unsigned i) { return i == sm->n_pkts - 1u ? sm->last_data : sm->pkt_data; }

/* Marks bytes [from, to) of packet i's span damaged (zero-filled when the frame may be delivered). */
static void damage(struct kin_sm *sm, unsigned i, uint32_t from)
{
    uint64_t bit = 1ull << (i & 63);
    if (!(sm->info.pkt_bitmap[i >> 6] & bit)) {
        sm->info.pkt_bitmap[i >> 6] |= bit;
        sm->info.damaged_pkts++;
    }
    if (sm->buf && sm->policy == KIN_DAMAGE_MARK && !sm->unpack11) /* unpacked: rows set at the end */
        memset(sm->buf + (size_t)i * sm->pkt_data + from, 0, span_len(sm, i) - from);
}

/* Starts a frame whose packets before start_idx are already lost. */
static void begin_frame(struct kin_sm *sm, unsigned start_idx)
{
    if (!sm->buf) sm->buf = sm->sink.acquire(sm->sink.ctx);
    memset(&sm->info, 0, sizeof sm->info);
    sm->info.frame_seq = ++sm->frames_started;
    sm->info.n_pkts = sm->n_pkts;
    sm->info.stream = sm->stream;
    sm->carry_idx = 0;
    for (unsigned i = 0; i < start_idx; i++) damage(sm, i, 0);
    sm->idx = (uint16_t)start_idx;
    sm->state = KIN_SM_FRAME;
}

/* Packet i's bytes [0, plen) of the packed frame, unpacked into the uint16 slot: the group split
 * with the previous packet (when that one was taken whole just before), the whole groups, and the
 * head of a group split with the next one kept in carry. Groups of damaged rows may come out wrong
 * here; none_rows overwrites those rows. */
static void unpack_into(struct kin_sm *sm, unsigned i, const uint8_t *pl, uint32_t plen, uint32_t want)
{
    enum { G = 11 };
    uint16_t *out = (uint16_t *)(void *)sm->buf;
    uint32_t off = i * sm->pkt_data, head = (G - off % G) % G, used = 0;
    if (head && plen >= head) {
        if (sm->carry_idx == i && sm->carry_n + head == G) {
            memcpy(sm->carry + sm->carry_n, pl, head);
            sm->unpack11(sm->carry, out + (size_t)(off / G) * 8, 1);
        }
        used = head;
    }
    sm->carry_idx = 0;
    if (plen < head) return;
    int groups = (int)((plen - used) / G);
    sm->unpack11(pl + used, out + (size_t)((off + used) / G) * 8, groups);
    used += (uint32_t)groups * G;
    if (plen == want && used < plen) { /* a group continues in packet i + 1 */
        sm->carry_n = (uint8_t)(plen - used);
        memcpy(sm->carry, pl + used, sm->carry_n);
        sm->carry_idx = (uint16_t)(i + 1);
    }
}

/* Unpacked delivery, damaged frame: every row in the row bitmap becomes "no reading". */
static void none_rows(struct kin_sm *sm)
{
    uint16_t *out = (uint16_t *)(void *)sm->buf;
    for (unsigned r = 0; r < sm->rows; r++) {
        if (!kin_row_damaged(&sm->info, r)) continue;
        uint16_t *row = out + (size_t)r * KIN_DEPTH_W;
        for (int x = 0; x < KIN_DEPTH_W; x++) row[x] = KIN_RAW_NONE;
    }
}

static void finish_frame(struct kin_sm *sm, uint32_t ts)
{
    struct kin_frame_info *f = &sm->info;
    f->timestamp = ts;
    for (unsigned i = sm->idx; i < sm->n_pkts; i++) damage(sm, i, 0); /* end never arrived */
    if (f->damaged_pkts) {
        f->damaged = 1;
        for (unsigned i = 0; i < sm->n_pkts; i++) {
            if (!kin_pkt_damaged(f, i)) continue;
            uint32_t a = i * sm->pkt_data / sm->row_bytes, b = (i * sm->pkt_data + span_len(sm, i) - 1) / sm->row_bytes;
            for (uint32_t r = a; r <= b && r < sm->rows; r++) {
                uint64_t bit = 1ull << (r & 63);
                if (!(f->row_bitmap[r >> 6] & bit)) { f->row_bitmap[r >> 6] |= bit; f->damaged_rows++; }
            }
        }
    }
    sm->state = KIN_SM_GAP;
    sm->idx = 0;
    if (!sm->buf) { sm->st.frames_no_slot++; return; } /* counted there only, never also as dropped */
    if (f->damaged && sm->policy == KIN_DAMAGE_DROP) { sm->st.frames_dropped++; return; } /* slot reused */
    if (f->damaged && sm->unpack11) none_rows(sm);
    if (f->damaged) sm->st.frames_damaged++; else sm->st.frames_complete++;
    sm->sink.deliver(sm->sink.ctx, sm->buf, f);
    sm->buf = NULL;
}

/* The frame in progress is lost; hunt for the next start (which may be this very packet). */
static void resync(struct kin_sm *sm)
{
    if (sm->state == KIN_SM_FRAME) sm->st.frames_dropped++;
    sm->st.resyncs++;
    sm->state = KIN_SM_HUNT;
    sm->idx = 0;
}

static void take(struct kin_sm *sm, int pos, const uint8_t *pl, uint32_t plen, uint8_t seq, uint32_t ts)
{
    unsigned i = sm->idx;
    uint32_t want = span_len(sm, i);
    if (plen > want) {
        sm->st.pkts_long++;
        damage(sm, i, 0);
    } else {
        if (sm->buf && sm->unpack11) unpack_into(sm, i, pl, plen, want);
        else if (sm->buf) memcpy(sm->buf + (size_t)i * sm->pkt_data, pl, plen);
        if (plen < want) { sm->st.pkts_short++; damage(sm, i, plen); }
        else sm->st.pkts_ok++;
    }
    sm->last_ts = ts;
    sm->expect_seq = (uint8_t)(seq + 1);
    sm->idx++;
    if (pos == POS_EOF) finish_frame(sm, ts);
}

static int expected_pos(const struct kin_sm *sm) { return sm->idx == 0 ? POS_SOF : sm->idx == sm->n_pkts - 1 ? POS_EOF : POS_MID; }

void kin_sm_packet(struct kin_sm *sm, const uint8_t *p, uint32_t len, int usb_status)
{
    if (sm->state == KIN_SM_STOPPED) return;
    if (usb_status) { sm->st.pkts_usb_err++; return; }
    if (len == 0) { sm->st.pkts_idle++; return; }
    if (len < KIN_PKT_HDR_BYTES) { sm->st.pkts_truncated++; return; }
    if (!kin_pkt_magic_ok(p)) { sm->st.pkts_bad_magic++; return; }
    struct kin_pkt_hdr h = kin_pkt_hdr_get(p); /* the length field (h.len) is not trusted: len is */
    uint8_t flag = h.flag, seq = h.seq;
    uint32_t ts = h.timestamp;
    int pos = (flag & KIN_PKT_STREAM_MASK) != sm->flag_base ? POS_BAD : (flag & KIN_PKT_POS_MASK);
    if (pos != POS_SOF && pos != POS_MID && pos != POS_EOF) pos = POS_BAD;
    const uint8_t *pl = p + KIN_PKT_HDR_BYTES;
    uint32_t plen = len - KIN_PKT_HDR_BYTES;

    switch (sm->state) {
    case KIN_SM_HUNT:
        if (pos == POS_BAD) sm->st.pkts_bad_flag++;
        if (pos != POS_SOF) { sm->st.pkts_hunting++; return; }
        begin_frame(sm, 0);
        take(sm, pos, pl, plen, seq, ts);
        return;
    case KIN_SM_GAP:
    case KIN_SM_FRAME: {
        uint8_t lost = (uint8_t)(seq - sm->expect_seq);
        if (lost > KIN_MAX_LOST_RUN) {
            sm->st.pkts_lost += lost;
            resync(sm);
            if (pos == POS_SOF) { begin_frame(sm, 0); take(sm, pos, pl, plen, seq, ts); }
            else sm->st.pkts_hunting++;
            return;
        }
        if (lost) {
            sm->st.pkts_lost += lost;
            unsigned at = sm->idx + lost;
            if (sm->state == KIN_SM_FRAME) {
                unsigned stop = at < sm->n_pkts ? at : sm->n_pkts;
                for (unsigned i = sm->idx; i < stop; i++) damage(sm, i, 0);
                sm->idx = (uint16_t)stop;
                if (at >= sm->n_pkts) { finish_frame(sm, sm->last_ts); at -= sm->n_pkts; }
            }
            if (sm->state == KIN_SM_GAP && at > 0) begin_frame(sm, at); /* next frame's head lost */
            else sm->idx = (uint16_t)at;
        }
        if (pos != expected_pos(sm)) {
            sm->st.pkts_bad_flag++;
            resync(sm);
            if (pos == POS_SOF) { begin_frame(sm, 0); take(sm, pos, pl, plen, seq, ts); }
            return;
        }
        if (sm->state == KIN_SM_GAP) begin_frame(sm, 0);
        take(sm, pos, pl, plen, seq, ts);
        return;
    }
    case KIN_SM_STOPPED:
        return;
    }
}

void kin_sm_stop(struct kin_sm *sm)
{
    if (sm->state == KIN_SM_FRAME) sm->st.frames_dropped++;
    sm->state = KIN_SM_STOPPED;
    sm->idx = 0;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* kin_stream.h — the iso packet state machine of one stream (pure: no USB, no allocation).
 *
 * Fed one iso packet at a time (12-byte header 'R','B', pad, flag, ?, u8 seq, BE16 length, LE32 time;
 * kin_wire.h, docs/reference/kinect-v1-protocol.md#iso-packet-header), it reassembles frames into
 * slots from a sink and accounts damage per frame.
 * States (one switch in kin_sm_packet):
 *   STOPPED  not streaming, everything ignored
 *   HUNT     not synced: discard until a start-of-frame packet (flag base|1)
 *   GAP      synced between frames: expects the next start-of-frame with seq = last + 1
 *   FRAME    inside a frame: packet idx 0 must be base|1, idx n-1 base|5, others base|2
 * Rules: zero-length packets (idle microframes) are ignored; < 12 bytes = truncated, bad magic and
 * packets with a USB error are dropped (the sequence gap shows them as lost). A seq gap of 1..5
 * marks those packets damaged and skips over them (possibly completing the frame, whose timestamp
 * is then the last packet seen); a gap > 5 or an out-of-place flag abandons the frame and hunts
 * (a start-of-frame packet that caused it starts the next frame at once). A payload longer than
 * expected is dropped (damaged, sync kept); a shorter one is copied and its rest damaged.
 * Damage: every damaged packet's span is zero-filled (policy MARK) so no byte of an earlier frame
 * survives, and the frame is delivered with pkt/row bitmaps; policy DROP never delivers a damaged
 * frame. A frame's timestamp is its end-of-frame packet's. The sink's acquire() may return NULL
 * (no free slot): the frame is then followed but not stored, and counted frames_no_slot.
 * Unpacked delivery (kin_sm_set_unpack11, 11-bit 640x480 depth only): slots hold 640x480 uint16 raw
 * values instead of the wire bytes; each packet's whole 11-byte groups are unpacked straight from
 * the packet (a group split between two packets is kept in `carry` and completed by the next one
 * when that one directly follows), and at the end of the frame every row a damaged span touches is
 * set to KIN_RAW_NONE (2047: "no reading") — exactly kin_depth_decode's raw output for the
 * zero-filled packed frame with the same bitmaps. Damage accounting and bitmaps are unchanged. */
#ifndef AVB_KIN_STREAM_H
#define AVB_KIN_STREAM_H
#include <stdint.h>
#include "kinect/kin_reg.h"
#include "kinect/kinect.h"

enum kin_sm_state { KIN_SM_STOPPED = 0, KIN_SM_HUNT, KIN_SM_GAP, KIN_SM_FRAME };

struct kin_sm_sink {
    uint8_t *(*acquire)(void *ctx); /* a slot of frame_bytes, or NULL */
    void (*deliver)(void *ctx, uint8_t *buf, const struct kin_frame_info *info);
    void *ctx;
};

/* groups x 11 bytes of 11-bit packed depth -> groups x 8 values, reading only those bytes
 * (kin_depth_unpack_groups; groups <= 0: nothing). */
typedef void kin_sm_unpack_fn(const uint8_t *in, uint16_t *out, int groups);

struct kin_sm {
    enum kin_sm_state state;
    uint8_t flag_base;      /* KIN_PKT_STREAM_DEPTH or KIN_PKT_STREAM_VIDEO */
    uint8_t policy;         /* enum kin_damage_policy */
    uint8_t stream;
    uint8_t expect_seq;
    uint16_t n_pkts, pkt_data, last_data, row_bytes, rows;
    uint16_t idx;           /* next packet index in the frame */
    uint32_t frame_bytes, last_ts, frames_started;
    uint8_t *buf;           /* slot being filled (kept across dropped frames) */
    kin_sm_unpack_fn *unpack11; /* kin_sm_set_unpack11: slots are uint16 raw values; NULL: wire bytes */
    uint8_t carry_n;        /* bytes in carry: the head of a group split at the end of packet carry_idx - 1 */
    uint16_t carry_idx;     /* the packet index that may complete carry (0: none) */
    uint8_t carry[12];
    struct kin_sm_sink sink;
    struct kin_frame_info info;
    struct kin_stream_stats st;
};

int kin_sm_init(struct kin_sm *sm, const struct kin_mode *mode, uint8_t policy, const struct kin_sm_sink *sink);
/* STOPPED -> HUNT. Forgets any slot in hand (the pool is reset around it). */
void kin_sm_start(struct kin_sm *sm);
/* Any state -> STOPPED; a frame in progress is counted dropped (device gone or stream stopped). */
void kin_sm_stop(struct kin_sm *sm);
/* Unpacked delivery (see above) with the given unpacker: slots must then hold KIN_SM_U16_BYTES.
 * 0, or -EINVAL (logged) when the mode is not 11-bit 640x480 depth. Before kin_sm_start. */
#define KIN_SM_U16_BYTES KIN_FRAME_U16_BYTES
int kin_sm_set_unpack11(struct kin_sm *sm, kin_sm_unpack_fn *unpack);
void kin_sm_packet(struct kin_sm *sm, const uint8_t *pkt, uint32_t len, int usb_status);
const char *kin_sm_state_name(enum kin_sm_state s);
#endif

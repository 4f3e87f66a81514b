/* SPDX-License-Identifier: Apache-2.0 */
/* kin_synth.h — test helper: cuts a frame into Kinect iso packets (12-byte 'RB' header,
 * docs/reference/kinect-v1-protocol.md#iso-packet-header). */
#ifndef KIN_SYNTH_H
#define KIN_SYNTH_H
#include <stdint.h>
#include <string.h>
#include "kinect/kinect.h"

/* Payload byte j of packet i of frame f: never 0, so zero-filled spans are recognisable. */
static inline uint8_t synth_byte(uint32_t f, uint32_t i, uint32_t j) { return (uint8_t)(1 + (f * 31 + i * 7 + j) % 251); }

static inline uint32_t synth_n_pkts(const struct kin_mode *m) { return (m->frame_bytes + m->pkt_data - 1) / m->pkt_data; }

/* Builds packet i of a frame into out (>= 12 + pkt_data bytes); data = NULL uses synth_byte.
 * Returns its length. */
static inline uint32_t synth_packet(const struct kin_mode *m, const uint8_t *data, uint32_t f, uint32_t i, uint8_t seq,
                                    uint32_t ts, uint8_t *out)
{
    uint32_t n = synth_n_pkts(m);
    uint32_t len = i == n - 1 ? m->frame_bytes - (n - 1) * m->pkt_data : m->pkt_data;
    uint8_t base = m->stream == KIN_STREAM_DEPTH ? 0x70 : 0x80;
    memset(out, 0, 12);
    out[0] = 'R'; out[1] = 'B';
    out[3] = (uint8_t)(base | (i == 0 ? 1 : i == n - 1 ? 5 : 2));
    out[5] = seq;
    avb_put_be16(out + 6, (uint16_t)(len + 12)); /* big-endian total length */
    avb_put_le32(out + 8, ts);
    for (uint32_t j = 0; j < len; j++) out[12 + j] = data ? data[i * m->pkt_data + j] : synth_byte(f, i, j);
    return len + 12;
}
#endif

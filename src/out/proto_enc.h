/* SPDX-License-Identifier: Apache-2.0 */
/* proto_enc.h — builds wire frames of the display protocol (proto.h, docs/protocol.md).
 *
 *   struct proto_enc e; proto_enc_init(&e, n_au, n_arkit);          (once)
 *   size_t n = proto_enc_faces(&e, t_us, faces, n_faces, wire);      (each processed frame)
 *   size_t n = proto_enc_status(&e, t_us, &status, wire);            (once a second)
 *   write(fd, wire, n);
 * wire holds PROTO_MAX_WIRE bytes; the result is the whole frame including its 0x00 delimiter.
 * The sequence number counts every frame built (both types) and wraps at 65536; a frame that is
 * built but not sent shows as a gap at the receiver, so build only what will be written.
 * Weights are given in q15 (0..32767 = 0..1; negative clamps to 0) and sent as u8: (w*255+16384)>>15.
 * No allocation, no OS calls, one thread per encoder. */
#ifndef AVB_PROTO_ENC_H
#define AVB_PROTO_ENC_H
#include <stdint.h>
#include "out/proto.h"

/* A face as the box knows it (filled by out_faces_from_result, out.h). */
struct proto_enc_face {
    uint16_t id;
    uint8_t flags;                  /* PROTO_F_* */
    int16_t yaw_cdeg, pitch_cdeg, roll_cdeg;
    int16_t t_mm[3];
    int16_t au_q15[PROTO_MAX_AU];   /* PROTO_AU order */
    int16_t arkit_q15[PROTO_ARKIT_N];
};

struct proto_enc {
    uint16_t seq;
    uint8_t n_au, n_arkit;
    uint8_t payload[PROTO_MAX_PAYLOAD + PROTO_CRC_BYTES];
};

/* n_au 0..PROTO_MAX_AU, n_arkit 0 or PROTO_ARKIT_N; -22 (EINVAL) otherwise. */
int proto_enc_init(struct proto_enc *e, int n_au, int n_arkit);
/* q15 weight -> wire u8. */
uint8_t proto_w_u8(int16_t w_q15);
/* At most PROTO_MAX_FACES faces are sent (the first ones). Returns the frame length. */
size_t proto_enc_faces(struct proto_enc *e, uint32_t t_us, const struct proto_enc_face *f, int n_faces, uint8_t *wire);
size_t proto_enc_status(struct proto_enc *e, uint32_t t_us, const struct proto_status *s, uint8_t *wire);
/* Frames the payload p[0..n) as the line carries it: COBS(p || crc16_be) 0x00. p needs n + 2 bytes
 * (the CRC is written after it). Returns the wire length. */
size_t proto_frame(uint8_t *p, size_t n, uint8_t *wire);
#endif

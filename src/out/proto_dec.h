/* SPDX-License-Identifier: Apache-2.0 */
/* proto_dec.h — streaming decoder of the display protocol, for the display controller.
 *
 *   static struct proto_dec d; proto_dec_init(&d);
 *   for each byte b from the UART:
 *       if (proto_dec_byte(&d, b) == 1) use(&d.msg);     (a checked frame: faces or status)
 *   d.st: frames, CRC errors, COBS errors, overlong, bad header, sequence gaps, frames lost.
 *
 * Bytes are collected up to the 0x00 delimiter (at most PROTO_MAX_WIRE - 1 of them: a longer run
 * is an overlong frame, dropped up to the next 0x00), then COBS-decoded, the CRC-16 checked and
 * the header and the length checked against each other: version 1, a known type, n_faces <=
 * PROTO_MAX_FACES, n_au <= PROTO_MAX_AU, n_arkit 0 or 52, and the payload exactly as long as those
 * counts say. Any failure drops the frame and counts it; the decoder is in sync again at the next
 * 0x00, so one damaged frame never costs more than itself and its neighbour. An empty frame (two
 * 0x00 in a row, e.g. the box's resync byte after it opens the port) is ignored and counted.
 * Sequence: after the first good frame, seq != last + 1 counts a gap and the missing frames.
 * Portable C99: no allocation (the struct holds everything, about 1.3 KB), no OS calls, no stdio;
 * one decoder per byte stream. proto_parse is the frame check alone (payload without COBS). */
#ifndef AVB_PROTO_DEC_H
#define AVB_PROTO_DEC_H
#include <stddef.h>
#include <stdint.h>
#include "out/proto.h"

struct proto_dec_stats {
    uint32_t bytes, frames, faces_frames, status_frames;
    uint32_t empty;          /* 0x00 0x00: empty frames, ignored */
    uint32_t crc_errors;     /* COBS fine, CRC wrong */
    uint32_t cobs_errors;    /* a code byte pointing past the frame */
    uint32_t overlong;       /* more than PROTO_MAX_WIRE - 1 bytes before a 0x00 */
    uint32_t bad_header;     /* CRC fine but version, type, counts or length wrong */
    uint32_t seq_gaps, frames_lost;
};

/* proto_parse results (negative: the frame is rejected). */
enum { PROTO_E_SHORT = -1, PROTO_E_VERSION = -2, PROTO_E_TYPE = -3, PROTO_E_COUNTS = -4, PROTO_E_LENGTH = -5 };

struct proto_dec {
    uint8_t buf[PROTO_MAX_WIRE];
    uint16_t len;
    uint8_t overflow;
    uint8_t have_seq;
    uint16_t last_seq;
    uint16_t payload_len;    /* of the last good frame: buf[0..payload_len) is its payload */
    struct proto_dec_stats st;
    struct proto_msg msg;    /* the message, valid when proto_dec_byte returned 1 (until the next byte) */
};

void proto_dec_init(struct proto_dec *d);
/* One received byte. Returns 1 when d->msg holds a new checked message, 0 otherwise. */
int proto_dec_byte(struct proto_dec *d, uint8_t b);
/* Checks and decodes one payload (CRC already removed and checked). 0 or PROTO_E_*. */
int proto_parse(const uint8_t *p, size_t n, struct proto_msg *m);
#endif

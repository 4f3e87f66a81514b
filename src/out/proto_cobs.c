/* SPDX-License-Identifier: Apache-2.0 */
/* proto_cobs.c — CRC-16/CCITT-FALSE and COBS (Cheshire & Baker 1999) for the wire protocol.
 * Portable C99: no allocation, no OS calls (builds for a microcontroller as is). */
#include "out/proto.h"

/* Nibble table of the 0x1021 polynomial: 16 entries, two steps per byte (small for an MCU). */
static const uint16_t crc_nib[16] = {
    0x0000, 0x1021, 0x2042, 0x3063, 0x4084, 0x50A5, 0x60C6, 0x70E7,
    0x8108, 0x9129, 0xA14A, 0xB16B, 0xC18C, 0xD1AD, 0xE1CE, 0xF1EF,
};

uint16_t proto_crc16(uint16_t crc, const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        crc = (uint16_t)((crc << 4) ^ crc_nib[((crc >> 12) ^ (p[i] >> 4)) & 15u]);
        crc = (uint16_t)((crc << 4) ^ crc_nib[((crc >> 12) ^ (p[i] & 15u)) & 15u]);
    }
    return crc;
}

size_t proto_cobs_encode(const uint8_t *in, size_t n, uint8_t *out)
{
    size_t code_at = 0, o = 1;
    uint8_t code = 1;
    for (size_t i = 0; i < n; i++) {
        if (in[i] == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
            continue;
        }
        out[o++] = in[i];
        if (++code == 0xFF) {           /* 254 data bytes: a full block without an implied zero */
            out[code_at] = code;
            code_at = o++;
            code = 1;
        }
    }
    out[code_at] = code;
    return o;
}

long proto_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t cap)
{
    size_t i = 0, o = 0;
    while (i < n) {
        uint8_t code = in[i++];
        if (code == 0) return -1;
        size_t run = (size_t)code - 1;
        if (i + run > n) return -1;     /* the code points past the end of the frame */
        if (o + run > cap) return -1;
        for (size_t k = 0; k < run; k++) {
            if (in[i] == 0) return -1;
            out[o++] = in[i++];
        }
        /* An implied zero follows unless the block was full or this is the end of the frame. */
        if (code != 0xFF && i < n) {
            if (o >= cap) return -1;
            out[o++] = 0;
        }
    }
    return (long)o;
}

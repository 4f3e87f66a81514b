/* SPDX-License-Identifier: Apache-2.0 */
/* osc.h — an OSC 1.0 encoder (messages and bundles) into caller buffers.
 *
 *   uint8_t m[256]; int n = osc_msg(m, sizeof m, "/VMC/Ext/Blend/Val", "sf", "Joy", 0.75);
 *   -> 2f564d43 2f457874 2f426c65 6e642f56 616c0000 | 2c736600 | 4a6f7900 | 3f400000 (36 bytes)
 *   struct osc_bundle b; osc_bundle_init(&b, buf, 1472, OSC_TT_IMMEDIATE);
 *   osc_bundle_add(&b, m, n);        -1 when the element does not fit (start a new bundle)
 *
 * Encoding (OSC 1.0): strings NUL-terminated and padded with NULs to a multiple of 4; the type tag
 * string starts with ','; int32 ('i') and float32 ('f') big-endian; a bundle is "#bundle\0", a
 * 64-bit NTP timetag (1 = immediately), then elements each prefixed by their int32 size.
 * Tags supported: i (int), f (double argument, sent as float32), s (const char *).
 * No allocation, no OS calls; results are -1 when the buffer is too small or a tag is unknown. */
#ifndef AVB_OSC_H
#define AVB_OSC_H
#include <stddef.h>
#include <stdint.h>

#define OSC_TT_IMMEDIATE 1ull

int osc_msg(uint8_t *out, size_t cap, const char *addr, const char *tags, ...);

struct osc_bundle {
    uint8_t *buf;
    size_t cap, len;
    int elements;
};
void osc_bundle_init(struct osc_bundle *b, uint8_t *buf, size_t cap, uint64_t timetag);
int osc_bundle_add(struct osc_bundle *b, const uint8_t *msg, size_t n);
#endif

/* SPDX-License-Identifier: Apache-2.0 */
/* bytes.h — loads and stores of fixed-width integers at unaligned byte addresses in a stated byte
 * order (wire formats, file formats), and AVB_COUNTOF for the element count of an array.
 *
 * Threads: pure functions, any thread. Memory: none. Errors: none (the caller checks lengths).
 * Every multi-byte field of a wire or file format is read and written through these, never by
 * casting a byte pointer, so the code is independent of host byte order and alignment.
 * Worked example: bytes { 0x34, 0x12 } -> avb_le16 = 0x1234, avb_be16 = 0x3412;
 * avb_put_be16(p, 1760) writes { 0x06, 0xE0 } (the length field of a Kinect depth packet).
 * C and C++ (header-only, static inline). */
#ifndef AVB_CORE_BYTES_H
#define AVB_CORE_BYTES_H
#include <stddef.h>
#include <stdint.h>

static inline uint16_t avb_le16(const uint8_t *p) { return (uint16_t)(p[0] | (unsigned)p[1] << 8); }
static inline uint32_t avb_le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t avb_le64(const uint8_t *p) { return (uint64_t)avb_le32(p) | (uint64_t)avb_le32(p + 4) << 32; }
static inline uint16_t avb_be16(const uint8_t *p) { return (uint16_t)((unsigned)p[0] << 8 | p[1]); }
static inline uint32_t avb_be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | (uint32_t)p[3];
}
static inline uint64_t avb_be64(const uint8_t *p) { return (uint64_t)avb_be32(p) << 32 | (uint64_t)avb_be32(p + 4); }

static inline void avb_put_le16(uint8_t *p, uint16_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
static inline void avb_put_le32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24);
}
static inline void avb_put_le64(uint8_t *p, uint64_t v) { avb_put_le32(p, (uint32_t)v); avb_put_le32(p + 4, (uint32_t)(v >> 32)); }
static inline void avb_put_be16(uint8_t *p, uint16_t v) { p[0] = (uint8_t)(v >> 8); p[1] = (uint8_t)v; }
static inline void avb_put_be32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24); p[1] = (uint8_t)(v >> 16); p[2] = (uint8_t)(v >> 8); p[3] = (uint8_t)v;
}
static inline void avb_put_be64(uint8_t *p, uint64_t v) { avb_put_be32(p, (uint32_t)(v >> 32)); avb_put_be32(p + 4, (uint32_t)v); }

/* Number of elements of an array (a size_t constant expression). In C a pointer argument is a
 * compile error (GCC/Clang: the bit-field width turns negative), so it cannot silently give
 * sizeof(pointer) / sizeof(element). Example: static const int t[7]; AVB_COUNTOF(t) == 7. */
#if defined(__cplusplus) || !defined(__GNUC__)
#define AVB_COUNTOF(a) (sizeof(a) / sizeof((a)[0]))
#else
#define AVB_COUNTOF(a)                                                                                          \
    (sizeof(a) / sizeof((a)[0]) +                                                                               \
     0 * sizeof(struct { int avb_countof_needs_an_array : __builtin_types_compatible_p(__typeof__(a),          \
                                                                                       __typeof__(&(a)[0])) ? -1 : 1; }))
#endif
#endif

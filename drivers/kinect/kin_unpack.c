/* SPDX-License-Identifier: Apache-2.0 */
/* kin_unpack.c — MSB-first bit unpacking and the GRBG bilinear demosaic (see kin_unpack.h). */
#include "kinect/kin_unpack.h"

#include <errno.h>
#include <string.h>

#include "core/log.h"

static int check_len(const char *what, size_t in_len, size_t n, unsigned bits, unsigned group)
{
    if (n % group) {
        LOG_E("kinect", "%s: %zu pixels is not a multiple of %u", what, n, group);
        return -EINVAL;
    }
    if (in_len < n * bits / 8) {
        LOG_E("kinect", "%s: input %zu bytes < %zu needed for %zu pixels", what, in_len, n * bits / 8, n);
        return -EINVAL;
    }
    return 0;
}

void kin_unpack11_groups(const uint8_t *in, uint16_t *out, size_t groups)
{
    for (size_t g = 0; g < groups; g++, in += 11, out += 8) {
        /* 88 bits = 8 x 11, MSB-first: a 64-bit big-endian high word and a 24-bit low word */
        uint64_t hi;
        memcpy(&hi, in, 8); /* one load */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
        hi = __builtin_bswap64(hi);
#endif
        uint32_t lo = (uint32_t)in[8] << 16 | (uint32_t)in[9] << 8 | in[10];
        out[0] = (uint16_t)(hi >> 53);
        out[1] = (uint16_t)(hi >> 42 & 0x7FF);
        out[2] = (uint16_t)(hi >> 31 & 0x7FF);
        out[3] = (uint16_t)(hi >> 20 & 0x7FF);
        out[4] = (uint16_t)(hi >> 9 & 0x7FF);
        out[5] = (uint16_t)(((hi & 0x1FF) << 2 | lo >> 22) & 0x7FF);
        out[6] = (uint16_t)(lo >> 11 & 0x7FF);
        out[7] = (uint16_t)(lo & 0x7FF);
    }
}

int kin_unpack11(const uint8_t *in, size_t in_len, uint16_t *out, size_t n)
{
    int r = check_len("unpack11", in_len, n, 11, 8);
    if (r) return r;
    kin_unpack11_groups(in, out, n / 8);
    return 0;
}

/* One 10-bit group: 5 bytes, MSB-first -> 4 values of 10 bits. */
static inline void unpack10_group(const uint8_t *in, uint16_t v[4])
{
    uint64_t w = (uint64_t)in[0] << 32 | (uint64_t)in[1] << 24 | (uint64_t)in[2] << 16 | (uint64_t)in[3] << 8 | in[4];
    for (int k = 0; k < 4; k++) v[k] = (uint16_t)(w >> (30 - 10 * k) & 0x3FF);
}

int kin_unpack10(const uint8_t *in, size_t in_len, uint16_t *out, size_t n)
{
    int r = check_len("unpack10", in_len, n, 10, 4);
    if (r) return r;
    for (size_t g = 0; g < n / 4; g++) unpack10_group(in + 5 * g, out + 4 * g);
    return 0;
}

int kin_ir10_to_8(const uint8_t *in, size_t in_len, uint8_t *out, size_t n)
{
    int r = check_len("ir10_to_8", in_len, n, 10, 4);
    if (r) return r;
    for (size_t g = 0; g < n / 4; g++) {
        uint16_t v[4];
        unpack10_group(in + 5 * g, v);
        for (int k = 0; k < 4; k++) out[4 * g + k] = (uint8_t)(v[k] >> 2); /* the top 8 of 10 bits */
    }
    return 0;
}

/* Average of the pixels above and below (rows mirrored at the borders). */
static inline unsigned vavg(const uint8_t *up, const uint8_t *dn, int x) { return (unsigned)(up[x] + dn[x]) >> 1; }

/* The bilinear demosaic of kin_bayer_to_rgb, one pixel at a time, written as RGB24 (rgb) or as its
 * BT.601 luma (grey): the rules live here once, for both. */
static int bayer_ref(const char *what, const uint8_t *in, int w, int h, uint8_t *rgb, uint8_t *grey)
{
    if (w < 2 || h < 2 || (w & 1) || (h & 1)) {
        LOG_E("kinect", "%s: bad size %dx%d (even, >= 2 needed)", what, w, h);
        return -EINVAL;
    }
    for (int y = 0; y < h; y++) {
        const uint8_t *cur = in + (size_t)y * w;
        const uint8_t *up = in + (size_t)(y > 0 ? y - 1 : 1) * w;
        const uint8_t *dn = in + (size_t)(y < h - 1 ? y + 1 : h - 2) * w;
        for (int x = 0; x < w; x++) {
            int xl = x > 0 ? x - 1 : 1, xr = x < w - 1 ? x + 1 : w - 2;
            unsigned c = cur[x];
            unsigned hs = (unsigned)(cur[xl] + cur[xr]) >> 1;        /* left/right */
            unsigned vs = vavg(up, dn, x);                           /* up/down */
            unsigned ds = (vavg(up, dn, xl) + vavg(up, dn, xr)) >> 1; /* diagonals */
            unsigned cross = (hs + vs) >> 1;                         /* 4 neighbours */
            unsigned r, g, b;
            if (!(y & 1)) {
                if (!(x & 1)) { r = hs; g = c; b = vs; }     /* G on an R row */
                else { r = c; g = cross; b = ds; }          /* R */
            } else {
                if (!(x & 1)) { r = ds; g = cross; b = c; } /* B */
                else { r = vs; g = c; b = hs; }             /* G on a B row */
            }
            size_t i = (size_t)y * w + x;
            if (rgb) { rgb[3 * i] = (uint8_t)r; rgb[3 * i + 1] = (uint8_t)g; rgb[3 * i + 2] = (uint8_t)b; }
            else grey[i] = (uint8_t)((77 * r + 150 * g + 29 * b + 128) >> 8);
        }
    }
    return 0;
}

int kin_bayer_to_rgb(const uint8_t *in, uint8_t *rgb, int w, int h) { return bayer_ref("bayer_to_rgb", in, w, h, rgb, NULL); }

int kin_bayer_to_grey(const uint8_t *in, uint8_t *grey, int w, int h) { return bayer_ref("bayer_to_grey", in, w, h, NULL, grey); }

/* SPDX-License-Identifier: Apache-2.0 */
/* pv_png.c — PNG writer in plain C (see pv_io.h): RGB888, 8 bits per channel, no interlace.
 *
 * Each row gets the PNG filter (None, Sub, Up, Average, Paeth) with the smallest sum of |signed bytes|
 * (the heuristic of the PNG specification, 12.8); the filtered rows are compressed as one zlib
 * stream (RFC 1950) holding one deflate block with the fixed Huffman codes (RFC 1951 3.2.6) and
 * LZ77 matches found through hash chains over 3-byte prefixes (window 32 KiB, lengths 3..258).
 * Chunk CRCs come from core/crc32.h. Outside the real-time loop: the two work buffers are taken
 * from the heap for the call and freed before it returns. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/crc32.h"
#include "core/log.h"
#include "preview/pv_io.h"

#define M "preview"
#define WIN_SIZE   32768u           /* deflate window (RFC 1951: distances 1..32768) */
#define HASH_BITS  15
#define HASH_SIZE  (1u << HASH_BITS)
#define CHAIN_MAX  48               /* candidates tried per position: speed vs. size */
#define MATCH_MIN  3
#define MATCH_MAX  258

struct bits {
    uint8_t *p;
    size_t n, cap;
    uint32_t acc;
    int nacc;
    int full;                       /* 1 when cap was too small (cannot happen with the bound below) */
};

static void bits_put(struct bits *b, uint32_t v, int n)
{
    b->acc |= v << b->nacc;
    b->nacc += n;
    while (b->nacc >= 8) {
        if (b->n < b->cap) b->p[b->n++] = (uint8_t)b->acc; else b->full = 1;
        b->acc >>= 8;
        b->nacc -= 8;
    }
}

/* Huffman codes go MSB first into the LSB-first deflate bit stream. */
static void bits_put_rev(struct bits *b, uint32_t code, int n)
{
    uint32_t r = 0;
    for (int i = 0; i < n; i++) r |= ((code >> i) & 1u) << (n - 1 - i);
    bits_put(b, r, n);
}

static void put_lit(struct bits *b, int v)
{
    if (v < 144) bits_put_rev(b, 0x30u + (uint32_t)v, 8);
    else if (v < 256) bits_put_rev(b, 0x190u + (uint32_t)(v - 144), 9);
    else if (v < 280) bits_put_rev(b, (uint32_t)(v - 256), 7);
    else bits_put_rev(b, 0xc0u + (uint32_t)(v - 280), 8);
}

static const uint16_t len_base[29] = { 3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31,
                                       35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258 };
static const uint8_t len_extra[29] = { 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2,
                                       3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0 };
static const uint16_t dist_base[30] = { 1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193,
                                        257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145,
                                        8193, 12289, 16385, 24577 };
static const uint8_t dist_extra[30] = { 0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6,
                                        7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13 };

static void put_match(struct bits *b, unsigned len, unsigned dist)
{
    int i = 28;
    while (len_base[i] > len) i--;
    put_lit(b, 257 + i);
    bits_put(b, len - len_base[i], len_extra[i]);
    int d = 29;
    while (dist_base[d] > dist) d--;
    bits_put_rev(b, (uint32_t)d, 5);
    bits_put(b, dist - dist_base[d], dist_extra[d]);
}

static uint32_t hash3(const uint8_t *p)
{
    return ((uint32_t)p[0] << 16 | (uint32_t)p[1] << 8 | p[2]) * 2654435761u >> (32 - HASH_BITS);
}

/* One final fixed-Huffman block of src[0..n). head/prev: HASH_SIZE and WIN_SIZE entries. */
static void deflate_fixed(struct bits *b, const uint8_t *src, size_t n, int32_t *head, int32_t *prev)
{
    for (size_t i = 0; i < HASH_SIZE; i++) head[i] = -1;
    bits_put(b, 1, 1);              /* BFINAL */
    bits_put(b, 1, 2);              /* BTYPE 01: fixed codes */
    size_t i = 0;
    while (i < n) {
        unsigned best = 0, best_d = 0;
        if (i + MATCH_MIN <= n) {
            uint32_t h = hash3(src + i);
            int32_t c = head[h];
            unsigned limit = n - i < MATCH_MAX ? (unsigned)(n - i) : MATCH_MAX;
            for (int k = 0; k < CHAIN_MAX && c >= 0 && i - (size_t)c <= WIN_SIZE; k++) {
                const uint8_t *a = src + c, *q = src + i;
                unsigned l = 0;
                while (l < limit && a[l] == q[l]) l++;
                if (l > best) { best = l; best_d = (unsigned)(i - (size_t)c); if (l == limit) break; }
                c = prev[c % WIN_SIZE];
            }
        }
        size_t step = best >= MATCH_MIN ? best : 1;
        if (best >= MATCH_MIN) put_match(b, best, best_d); else put_lit(b, src[i]);
        for (size_t j = i; j < i + step && j + MATCH_MIN <= n; j++) {
            uint32_t h = hash3(src + j);
            prev[j % WIN_SIZE] = head[h];
            head[h] = (int32_t)j;
        }
        i += step;
    }
    put_lit(b, 256);                /* end of block */
    if (b->nacc) bits_put(b, 0, 8 - b->nacc);
}

static uint32_t adler32(const uint8_t *p, size_t n)
{
    uint32_t a = 1, s = 0;
    while (n) {
        size_t k = n < 5552 ? n : 5552; /* largest run without overflow before the modulo (zlib's NMAX) */
        n -= k;
        while (k--) { a += *p++; s += a; }
        a %= 65521u;
        s %= 65521u;
    }
    return s << 16 | a;
}

static int paeth(int a, int b, int c)
{
    int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

static int predict(int f, int a, int b, int c)
{
    /* PNG filter types: 0 None, 1 Sub, 2 Up, 3 Average, 4 Paeth */
    return f == 0 ? 0 : f == 1 ? a : f == 2 ? b : f == 3 ? (a + b) >> 1 : paeth(a, b, c);
}

/* Filters row y of im into out (1 + 3w bytes: the filter type, then the bytes). The neighbours:
 * a = left pixel's byte, b = the byte above, c = above-left (0 outside the image). */
static void filter_row(const struct pv_image *im, int y, uint8_t *out)
{
    const size_t n = (size_t)im->w * 3;
    const uint8_t *cur = im->rgb + (size_t)y * (size_t)im->stride;
    const uint8_t *up = y ? cur - im->stride : NULL;
    unsigned long best_sum = ~0ul;
    int best = 0;
    for (int f = 0; f < 5; f++) {
        unsigned long sum = 0;
        for (size_t x = 0; x < n; x++) {
            int a = x >= 3 ? cur[x - 3] : 0, b = up ? up[x] : 0, c = up && x >= 3 ? up[x - 3] : 0;
            uint8_t v = (uint8_t)(cur[x] - predict(f, a, b, c));
            sum += v < 128 ? v : 256u - v;
        }
        if (sum < best_sum) { best_sum = sum; best = f; }
    }
    out[0] = (uint8_t)best;
    for (size_t x = 0; x < n; x++) {
        int a = x >= 3 ? cur[x - 3] : 0, b = up ? up[x] : 0, c = up && x >= 3 ? up[x - 3] : 0;
        out[1 + x] = (uint8_t)(cur[x] - predict(best, a, b, c));
    }
}

static void be32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24); p[1] = (uint8_t)(v >> 16); p[2] = (uint8_t)(v >> 8); p[3] = (uint8_t)v;
}

static int put_chunk(FILE *f, const char type[4], const uint8_t *data, size_t n)
{
    uint8_t hdr[8], tail[4];
    be32(hdr, (uint32_t)n);
    memcpy(hdr + 4, type, 4);
    be32(tail, avb_crc32(avb_crc32(0, type, 4), data, n));
    return fwrite(hdr, 1, 8, f) == 8 && (!n || fwrite(data, 1, n, f) == n) && fwrite(tail, 1, 4, f) == 4 ? 0 : -EIO;
}

int pv_png_write(const char *path, const struct pv_image *im)
{
    if (!im || !im->rgb || im->w <= 0 || im->h <= 0 || im->stride < im->w * 3 || im->w > 16384 || im->h > 16384) {
        LOG_E(M, "%s: bad image for PNG (w %d h %d stride %d)", path, im ? im->w : 0, im ? im->h : 0,
              im ? im->stride : 0);
        return -EINVAL;
    }
    const size_t row = 1 + (size_t)im->w * 3, raw_n = row * (size_t)im->h;
    /* Fixed codes spend at most 9 bits per input byte; + zlib header, adler32, block bits. */
    const size_t cap = 2 + raw_n + raw_n / 8 + 64 + 4;
    uint8_t *raw = malloc(raw_n), *z = malloc(cap);
    int32_t *tab = malloc((HASH_SIZE + WIN_SIZE) * sizeof *tab);
    int r = 0;
    if (!raw || !z || !tab) { LOG_E(M, "%s: out of memory for PNG", path); r = -ENOMEM; goto out; }
    for (int y = 0; y < im->h; y++) filter_row(im, y, raw + (size_t)y * row);
    struct bits b = { z, 0, cap, 0, 0, 0 };
    bits_put(&b, 0x78, 8);          /* CMF: deflate, 32 KiB window */
    bits_put(&b, 0x01, 8);          /* FLG: (0x78 * 256 + 0x01) % 31 == 0, no dictionary */
    deflate_fixed(&b, raw, raw_n, tab, tab + HASH_SIZE);
    uint32_t ad = adler32(raw, raw_n);
    for (int k = 24; k >= 0; k -= 8) bits_put(&b, (ad >> k) & 0xffu, 8);
    if (b.full) { LOG_E(M, "%s: PNG buffer bound exceeded", path); r = -EOVERFLOW; goto out; }
    FILE *f = fopen(path, "wb");
    if (!f) { r = -errno; LOG_E(M, "%s: %s", path, strerror(errno)); goto out; }
    static const uint8_t sig[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n' };
    uint8_t ihdr[13];
    be32(ihdr, (uint32_t)im->w);
    be32(ihdr + 4, (uint32_t)im->h);
    ihdr[8] = 8;                    /* bit depth */
    ihdr[9] = 2;                    /* colour type 2: RGB */
    ihdr[10] = ihdr[11] = ihdr[12] = 0; /* deflate, adaptive filtering, no interlace */
    if (fwrite(sig, 1, 8, f) != 8 || put_chunk(f, "IHDR", ihdr, 13) || put_chunk(f, "IDAT", z, b.n) ||
        put_chunk(f, "IEND", NULL, 0))
        r = -EIO;
    if (fclose(f) && !r) r = -EIO;
    if (r) LOG_E(M, "%s: PNG write failed", path);
out:
    free(raw);
    free(z);
    free(tab);
    return r;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* cap_frames.c — depth packing, GRBG re-mosaicking and frame-file sequences (see cap_frames.h). */
#include "capture/cap_frames.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/log.h"

#define NPIX (CAP_FRAME_W * CAP_FRAME_H)
#define DEPTH16_BYTES (NPIX * 2)
#define RGB_BYTES (NPIX * 3)
#define SCRATCH_BYTES (RGB_BYTES + 64)
#define DEPTH_MAX 2047 /* 11 bits; 2047 = no reading */

void cap_depth_pack11(const uint16_t *px, uint8_t *packed)
{
    memset(packed, 0, CAP_DEPTH_FRAME_BYTES);
    for (size_t i = 0; i < NPIX; i++) {
        size_t bit = i * 11, byte = bit / 8;
        uint32_t w = (uint32_t)(px[i] & 0x7FFu) << (24 - 11 - bit % 8); /* in a 24-bit MSB-first window */
        packed[byte] |= (uint8_t)(w >> 16);
        packed[byte + 1] |= (uint8_t)(w >> 8);
        if (byte + 2 < CAP_DEPTH_FRAME_BYTES) packed[byte + 2] |= (uint8_t)w;
    }
}

void cap_depth_unpack11(const uint8_t *packed, uint16_t *px)
{
    for (size_t i = 0; i < NPIX; i++) {
        size_t bit = i * 11, byte = bit / 8;
        unsigned shift = (unsigned)(bit % 8);
        uint32_t w = (uint32_t)packed[byte] << 16 | (uint32_t)packed[byte + 1] << 8 |
                     (byte + 2 < CAP_DEPTH_FRAME_BYTES ? packed[byte + 2] : 0);
        px[i] = (uint16_t)((w >> (24 - 11 - shift)) & 0x7FFu);
    }
}

void cap_rgb_to_bayer(const uint8_t *rgb, uint8_t *bayer)
{
    for (int y = 0; y < CAP_FRAME_H; y++)
        for (int x = 0; x < CAP_FRAME_W; x++) {
            int c = (y & 1) ? ((x & 1) ? 1 : 2) : ((x & 1) ? 0 : 1); /* GRBG: 0 R, 1 G, 2 B */
            bayer[y * CAP_FRAME_W + x] = rgb[(y * CAP_FRAME_W + x) * 3 + c];
        }
}

/* ------------------------------------------------------------------ sequences */
struct cap_frame_seq {
    enum cap_frame_kind kind;
    char **names;
    size_t n, cap;
    uint8_t *scratch; /* one file's bytes */
    uint16_t *px;     /* 640x480 depth values */
};

static int add_name(struct cap_frame_seq *q, const char *dir, const char *name)
{
    if (q->n == q->cap) {
        size_t nc = q->cap ? 2 * q->cap : 16;
        char **nn = realloc(q->names, nc * sizeof *nn);
        if (!nn) return -ENOMEM;
        q->names = nn;
        q->cap = nc;
    }
    size_t len = (dir ? strlen(dir) + 1 : 0) + strlen(name) + 1;
    char *s = malloc(len);
    if (!s) return -ENOMEM;
    if (dir && name[0] != '/') snprintf(s, len, "%s/%s", dir, name);
    else snprintf(s, len, "%s", name);
    q->names[q->n++] = s;
    return 0;
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

static int read_lines(struct cap_frame_seq *q, const char *file, const char *dir, const char *prefix)
{
    FILE *f = fopen(file, "r");
    if (!f) {
        int e = errno;
        LOG_E("capture", "%s: cannot open list: %s", file, strerror(e));
        return -e;
    }
    char line[PATH_MAX];
    int rc = 0;
    while (!rc && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = 0;
        if (!line[0] || line[0] == '#') continue;
        if (prefix && strncmp(line, prefix, strlen(prefix))) continue;
        rc = add_name(q, dir, line);
    }
    fclose(f);
    return rc;
}

static int scan_dir(struct cap_frame_seq *q, const char *dir)
{
    char index[PATH_MAX];
    snprintf(index, sizeof index, "%s/INDEX.txt", dir);
    struct stat st;
    if (stat(index, &st) == 0) /* fakenect recording */
        return read_lines(q, index, dir, q->kind == CAP_FRAMES_DEPTH ? "d-" : "r-");
    DIR *d = opendir(dir);
    if (!d) {
        int e = errno;
        LOG_E("capture", "%s: cannot open directory: %s", dir, strerror(e));
        return -e;
    }
    struct dirent *de;
    int rc = 0;
    size_t first = q->n;
    while (!rc && (de = readdir(d))) {
        if (de->d_name[0] == '.') continue;
        char p[PATH_MAX];
        snprintf(p, sizeof p, "%s/%s", dir, de->d_name);
        if (stat(p, &st) == 0 && S_ISREG(st.st_mode)) rc = add_name(q, dir, de->d_name);
    }
    closedir(d);
    if (q->n > first) qsort(q->names + first, q->n - first, sizeof *q->names, cmp_str); /* names may be NULL when empty */
    return rc;
}

static int add_spec(struct cap_frame_seq *q, const char *spec)
{
    struct stat st;
    if (stat(spec, &st) != 0) {
        int e = errno;
        LOG_E("capture", "%s: %s", spec, strerror(e));
        return -e;
    }
    if (S_ISDIR(st.st_mode)) return scan_dir(q, spec);
    size_t n = strlen(spec);
    if (n > 4 && (!strcmp(spec + n - 4, ".txt") || !strcmp(spec + n - 4, ".lst"))) {
        char dir[PATH_MAX];
        snprintf(dir, sizeof dir, "%s", spec);
        char *slash = strrchr(dir, '/');
        if (slash) *slash = 0;
        return read_lines(q, spec, slash ? dir : NULL, NULL);
    }
    return add_name(q, NULL, spec);
}

int cap_frame_seq_open(const char *spec, enum cap_frame_kind kind, struct cap_frame_seq **out)
{
    *out = NULL;
    struct cap_frame_seq *q = calloc(1, sizeof *q);
    if (!q) return -ENOMEM;
    q->kind = kind;
    q->scratch = malloc(SCRATCH_BYTES);
    q->px = malloc(DEPTH16_BYTES);
    int rc = q->scratch && q->px ? 0 : -ENOMEM;
    char *copy = rc ? NULL : strdup(spec);
    if (!rc && !copy) rc = -ENOMEM;
    for (char *save = NULL, *tok = copy ? strtok_r(copy, ",", &save) : NULL; !rc && tok; tok = strtok_r(NULL, ",", &save))
        rc = add_spec(q, tok);
    free(copy);
    if (!rc && q->n == 0) {
        LOG_E("capture", "%s: no frame files found", spec);
        rc = -ENOENT;
    }
    if (rc) {
        cap_frame_seq_close(q);
        return rc;
    }
    *out = q;
    return 0;
}

size_t cap_frame_seq_count(const struct cap_frame_seq *q) { return q->n; }
const char *cap_frame_seq_name(const struct cap_frame_seq *q, size_t i) { return i < q->n ? q->names[i] : NULL; }

void cap_frame_seq_close(struct cap_frame_seq *q)
{
    if (!q) return;
    for (size_t i = 0; i < q->n; i++) free(q->names[i]);
    free(q->names);
    free(q->scratch);
    free(q->px);
    free(q);
}

/* Parses "Pn W H MAX<ws>"; returns the header length or -1. */
static int pnm_header(const uint8_t *b, size_t n, char magic, unsigned *w, unsigned *h, unsigned *maxv)
{
    if (n < 3 || b[0] != 'P' || b[1] != (uint8_t)magic) return -1;
    size_t i = 2;
    unsigned v[3];
    for (int k = 0; k < 3; k++) {
        while (i < n && (b[i] == ' ' || b[i] == '\t' || b[i] == '\n' || b[i] == '\r' || b[i] == '#')) {
            if (b[i] == '#') while (i < n && b[i] != '\n') i++;
            else i++;
        }
        if (i >= n || b[i] < '0' || b[i] > '9') return -1;
        unsigned long x = 0;
        while (i < n && b[i] >= '0' && b[i] <= '9' && x < 1000000) x = x * 10 + (unsigned)(b[i++] - '0');
        v[k] = (unsigned)x;
    }
    if (i >= n) return -1;
    i++; /* exactly one whitespace before the raster */
    *w = v[0]; *h = v[1]; *maxv = v[2];
    return (int)i;
}

static int bad(const char *file, const char *what)
{
    LOG_E("capture", "%s: %s", file, what);
    return -EINVAL;
}

static int convert(struct cap_frame_seq *q, const char *file, size_t n, uint8_t *dst)
{
    const uint8_t *b = q->scratch;
    unsigned w = 0, h = 0, maxv = 0;
    char why[160];
    int hl;
    if (q->kind == CAP_FRAMES_DEPTH) {
        const uint8_t *raw16 = NULL;
        if ((hl = pnm_header(b, n, '5', &w, &h, &maxv)) >= 0) {
            if (w != CAP_FRAME_W || h != CAP_FRAME_H || maxv != 65535) {
                snprintf(why, sizeof why, "PGM header says %ux%u maxval %u, expected 640x480 maxval 65535 (fakenect depth)", w, h, maxv);
                return bad(file, why);
            }
            if (n - (size_t)hl != DEPTH16_BYTES) {
                snprintf(why, sizeof why, "PGM raster is %zu bytes, expected %d", n - (size_t)hl, DEPTH16_BYTES);
                return bad(file, why);
            }
            raw16 = b + hl;
        } else if (n == CAP_DEPTH_FRAME_BYTES) {
            memcpy(dst, b, CAP_DEPTH_FRAME_BYTES);
            return 0;
        } else if (n == DEPTH16_BYTES) {
            raw16 = b;
        } else {
            snprintf(why, sizeof why, "%zu bytes: not a depth frame (PGM P5 640 480 65535, raw packed %u or raw 16-bit %d bytes)",
                     n, CAP_DEPTH_FRAME_BYTES, DEPTH16_BYTES);
            return bad(file, why);
        }
        uint16_t *px = q->px;
        memcpy(px, raw16, DEPTH16_BYTES); /* host byte order, as fakenect writes it */
        for (size_t i = 0; i < NPIX; i++)
            if (px[i] > DEPTH_MAX) {
                snprintf(why, sizeof why, "pixel (%zu,%zu) value %u exceeds the 11-bit maximum %d",
                         i % CAP_FRAME_W, i / CAP_FRAME_W, px[i], DEPTH_MAX);
                return bad(file, why);
            }
        cap_depth_pack11(px, dst);
        return 0;
    }
    if (q->kind == CAP_FRAMES_BAYER) {
        if ((hl = pnm_header(b, n, '5', &w, &h, &maxv)) >= 0) {
            if (w != CAP_FRAME_W || h != CAP_FRAME_H || maxv != 255 || n - (size_t)hl != CAP_BAYER_FRAME_BYTES) {
                snprintf(why, sizeof why, "PGM %ux%u maxval %u with %zu raster bytes, expected 640x480 maxval 255 (307200)", w, h, maxv, n - (size_t)hl);
                return bad(file, why);
            }
            memcpy(dst, b + hl, CAP_BAYER_FRAME_BYTES);
            return 0;
        }
        if (n != CAP_BAYER_FRAME_BYTES) {
            snprintf(why, sizeof why, "%zu bytes: not a raw 640x480 GRBG Bayer frame (%u bytes) nor PGM P5 640 480 255", n, CAP_BAYER_FRAME_BYTES);
            return bad(file, why);
        }
        memcpy(dst, b, CAP_BAYER_FRAME_BYTES);
        return 0;
    }
    const uint8_t *rgb = NULL;
    if ((hl = pnm_header(b, n, '6', &w, &h, &maxv)) >= 0) {
        if (w != CAP_FRAME_W || h != CAP_FRAME_H || maxv != 255 || n - (size_t)hl != RGB_BYTES) {
            snprintf(why, sizeof why, "PPM %ux%u maxval %u with %zu raster bytes, expected 640x480 maxval 255 (%d)", w, h, maxv, n - (size_t)hl, RGB_BYTES);
            return bad(file, why);
        }
        rgb = b + hl;
    } else if (n == RGB_BYTES) {
        rgb = b;
    } else {
        snprintf(why, sizeof why, "%zu bytes: not an RGB frame (PPM P6 640 480 255 or raw RGB24 %d bytes)", n, RGB_BYTES);
        return bad(file, why);
    }
    cap_rgb_to_bayer(rgb, dst);
    return 0;
}

int cap_frame_seq_load(struct cap_frame_seq *q, uint32_t index, uint8_t *dst)
{
    const char *file = q->names[index % q->n];
    FILE *f = fopen(file, "rb");
    if (!f) {
        int e = errno;
        LOG_E("capture", "%s: cannot open frame: %s", file, strerror(e));
        return -e;
    }
    size_t n = fread(q->scratch, 1, SCRATCH_BYTES, f);
    int err = ferror(f);
    fclose(f);
    if (err) return bad(file, "read error");
    if (n == SCRATCH_BYTES) return bad(file, "larger than any 640x480 frame file");
    return convert(q, file, n, dst);
}

int cap_frame_seq_source(void *ctx, enum cap_stream s, uint32_t index, uint8_t *dst, size_t len)
{
    struct cap_frame_seq **seqs = ctx;
    struct cap_frame_seq *q = seqs[s];
    if (!q || len != cap_frame_bytes(s)) {
        LOG_E("capture", "frame source: no %s sequence or wrong frame size %zu", s == CAP_STREAM_DEPTH ? "depth" : "video", len);
        return -EINVAL;
    }
    return cap_frame_seq_load(q, index, dst);
}

/* SPDX-License-Identifier: Apache-2.0 */
/* lm_model.c — loads and validates the converted landmark blob (layout in lm_blob.h).
 * One read of the whole file into arena memory, then every check that inference relies on:
 * magic, version, sizes (truncation), CRC32, counts against the stack bounds, section placement,
 * node/anchor index ranges and the fixed-point overflow bound. Nothing is allocated afterwards. */
#include "landmarks/lm_internal.h"
#include "core/log.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define MOD "landmarks"

size_t lm_blob_section_bytes(const struct lm_blob_header *h, int s)
{
    size_t P2 = 2u * h->points, C = h->cascades, T = h->trees, K = h->pool;
    size_t L = (size_t)1 << h->depth;
    int fl = (h->flags & LM_BLOB_FLOAT) != 0;
    switch (s) {
    case LM_SEC_MEAN_Q24:   return P2 * 4;
    case LM_SEC_ANCHOR:     return C * K;
    case LM_SEC_DELTA_Q24:  return C * K * 2 * 4;
    case LM_SEC_ACC_SHIFT:  return C;
    case LM_SEC_TREE:       return C * T * L * 4;
    case LM_SEC_LEAF_Q:     return C * T * L * P2 * 2;
    case LM_SEC_MEAN_F:     return fl ? P2 * 4 : 0;
    case LM_SEC_DELTA_F:    return fl ? C * K * 2 * 4 : 0;
    case LM_SEC_LEAF_F:     return fl ? C * T * L * P2 * 4 : 0;
    default:                return 0;
    }
}

static const char *const sec_name[LM_SEC_COUNT] = {
    "mean_q24", "anchor", "delta_q24", "acc_shift", "tree", "leaf_q", "mean_f", "delta_f", "leaf_f"
};

/* Header checks that need no payload; *why names the field. */
static int check_header(const struct lm_blob_header *h, uint64_t actual, const char *path)
{
    static const uint16_t one = 1;
    if (*(const uint8_t *)&one != 1) {
        LOG_E(MOD, "%s: big-endian hosts are not supported by the blob format", path);
        return -ENOTSUP;
    }
    if (memcmp(h->magic, LM_BLOB_MAGIC, 8) != 0) {
        LOG_E(MOD, "%s: bad magic (not an avatarbox landmark blob; rebuild build/models/lm68.bin)", path);
        return -EBADMSG;
    }
    if (h->version != LM_BLOB_VERSION) {
        LOG_E(MOD, "%s: field version: blob version %u, this build reads version %u (rebuild the blob)",
              path, h->version, LM_BLOB_VERSION);
        return -EPROTO;
    }
    if (h->header_bytes != LM_BLOB_HEADER) {
        LOG_E(MOD, "%s: field header_bytes: %u, expected %u", path, h->header_bytes, LM_BLOB_HEADER);
        return -EBADMSG;
    }
    if (h->file_bytes != actual) {
        LOG_E(MOD, "%s: field file_bytes: header says %u bytes, file has %llu (%s)", path, h->file_bytes,
              (unsigned long long)actual, actual < h->file_bytes ? "truncated" : "trailing garbage");
        return -EBADMSG;
    }
    if (h->points != LM_POINTS) {
        LOG_E(MOD, "%s: field points: %u, this build needs %d", path, h->points, LM_POINTS);
        return -ERANGE;
    }
    if (h->cascades < 1 || h->cascades > LM_MAX_CASCADES || h->trees < 1 || h->trees > LM_MAX_TREES ||
        h->depth < 1 || h->depth > LM_MAX_DEPTH || h->pool < 1 || h->pool > LM_MAX_POOL) {
        LOG_E(MOD, "%s: counts out of range: cascades %u (1..%d), trees %u (1..%d), depth %u (1..%d), "
              "pool %u (1..%d)", path, h->cascades, LM_MAX_CASCADES, h->trees, LM_MAX_TREES, h->depth,
              LM_MAX_DEPTH, h->pool, LM_MAX_POOL);
        return -ERANGE;
    }
    if (h->flags & ~LM_BLOB_FLOAT) {
        LOG_E(MOD, "%s: field flags: unknown bits 0x%x", path, h->flags);
        return -EBADMSG;
    }
    uint64_t prev_end = LM_BLOB_HEADER;
    for (int s = 0; s < LM_SEC_COUNT; s++) {
        size_t n = lm_blob_section_bytes(h, s);
        if (n == 0) {
            if (h->offset[s] != 0) {
                LOG_E(MOD, "%s: section %s: offset %u but the section is absent", path, sec_name[s], h->offset[s]);
                return -EBADMSG;
            }
            continue;
        }
        uint64_t off = h->offset[s];
        if (off % LM_BLOB_ALIGN || off < prev_end || off + n > actual) {
            LOG_E(MOD, "%s: section %s: offset %llu size %zu misplaced (align %u, after %llu, file %llu)",
                  path, sec_name[s], (unsigned long long)off, n, LM_BLOB_ALIGN,
                  (unsigned long long)prev_end, (unsigned long long)actual);
            return -EBADMSG;
        }
        prev_end = off + n;
    }
    return 0;
}

/* Index and range checks on the payload: inference indexes with these values unchecked. */
static int check_payload(const struct lm_model *m, const char *path)
{
    const size_t ntree = (size_t)m->cascades * m->trees;
    for (size_t t = 0; t < ntree; t++) {
        const uint32_t *w = m->tree + t * m->leaves;
        for (int i = 0; i < m->nodes; i++)
            if (LM_NODE_I1(w[i]) >= m->pool || LM_NODE_I2(w[i]) >= m->pool) {
                LOG_E(MOD, "%s: tree word %zu (cascade %zu tree %zu node %d): index %d/%d >= pool %d", path,
                      t * m->leaves + i, t / m->trees, t % m->trees, i, LM_NODE_I1(w[i]), LM_NODE_I2(w[i]), m->pool);
                return -EBADMSG;
            }
        if (w[m->nodes] & 0x0FFFFFFFu) {
            LOG_E(MOD, "%s: tree word %zu (cascade %zu tree %zu): the last word carries a leaf shift only, "
                  "bits 0..27 are 0x%07x", path, t * m->leaves + m->nodes, t / m->trees, t % m->trees,
                  (unsigned)(w[m->nodes] & 0x0FFFFFFFu));
            return -EBADMSG;
        }
    }
    for (size_t i = 0; i < (size_t)m->cascades * m->pool; i++)
        if (m->anchor[i] >= m->points) {
            LOG_E(MOD, "%s: anchor %zu: landmark %u >= %d", path, i, m->anchor[i], m->points);
            return -EBADMSG;
        }
    /* Bounds. Mean within +-2 box units (the integer similarity's int64 sums rely on it); the
     * accumulator of cascade c: T * 32768 * 2^d_l < 2^31 for every leaf (d_l = q_c - s_l). The shape itself
     * saturates at +-32 box units in lm_fit_fixed, so it needs no bound here. */
    double mean_max = 0;
    for (int i = 0; i < 2 * m->points; i++)
        if (fabs(m->mean_q24[i] / 16777216.0) > mean_max)
            mean_max = fabs(m->mean_q24[i] / 16777216.0);
    if (mean_max >= 2.0) {                 /* dlib's mean shape spans 0.03..1.07 box units */
        LOG_E(MOD, "%s: mean shape reaches %.2f box units (limit 2: the integer similarity bound)", path, mean_max);
        return -ERANGE;
    }
    const size_t per_c = (size_t)m->trees * m->leaves;
    for (int c = 0; c < m->cascades; c++) {
        const int q = m->acc_shift[c];
        int dmax = 0;
        for (size_t l = 0; l < per_c; l++) {
            int d = LM_LEAF_D(m->tree[c * per_c + l]);
            dmax = d > dmax ? d : dmax;
        }
        if (q > 30 || dmax > q || (double)m->trees * ldexp(32768.0, dmax) >= 2147483648.0) {
            LOG_E(MOD, "%s: cascade %d: acc_shift %d, leaf shift below it up to %d: breaks the int32 "
                  "accumulator bound (trees x 2^15 x 2^d < 2^31, d <= acc_shift)", path, c, q, dmax);
            return -EBADMSG;
        }
    }
    return 0;
}

static void derive(struct lm_model *m);

/* The similarity divides by the mean shape's spread: refuse a degenerate (collapsed) mean. */
static int check_spread(struct lm_model *m, const char *path)
{
    derive(m);
    if (m->d_q24 < 1024 || (m->mean_f && !(m->from_ss > 1e-9))) {
        LOG_E(MOD, "%s: mean shape is degenerate (spread %lld in Q24): no similarity is defined", path,
              (long long)m->d_q24);
        return -EBADMSG;
    }
    return 0;
}

static void derive(struct lm_model *m)
{
    int64_t sx = 0, sy = 0;
    for (int i = 0; i < m->points; i++) {
        sx += m->mean_q24[2 * i];
        sy += m->mean_q24[2 * i + 1];
    }
    /* centroid in Q24, rounded */
    int64_t cx = (sx + m->points / 2) / m->points, cy = (sy + m->points / 2) / m->points;
    int64_t d = 0;
    for (int i = 0; i < 2 * m->points; i++) {
        int64_t v = (int64_t)m->mean_q24[i] - ((i & 1) ? cy : cx);
        m->from_c_q24[i] = (int32_t)v;
        d += v * v;                                   /* Q48; 68 points of |v| < 2^25: < 2^57 */
    }
    m->d_q24 = d >> 24;                               /* > 0: checked by check_spread() */
    if (m->mean_f) {
        double mx = 0, my = 0, ss = 0;
        for (int i = 0; i < m->points; i++) {
            mx += (double)m->mean_f[2 * i];
            my += (double)m->mean_f[2 * i + 1];
        }
        mx /= m->points;
        my /= m->points;
        for (int i = 0; i < m->points; i++) {
            m->from_c[2 * i] = (double)m->mean_f[2 * i] - mx;
            m->from_c[2 * i + 1] = (double)m->mean_f[2 * i + 1] - my;
            ss += m->from_c[2 * i] * m->from_c[2 * i] + m->from_c[2 * i + 1] * m->from_c[2 * i + 1];
        }
        m->from_ss = ss;
    }
}

static int read_header(FILE *f, const char *path, struct lm_blob_header *h, uint64_t *size)
{
    long pos = -1;
    if (fseek(f, 0, SEEK_END) != 0 || (pos = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        LOG_E(MOD, "%s: cannot seek: %s", path, strerror(errno));
        return -EIO;
    }
    *size = (uint64_t)pos;
    if (*size < LM_BLOB_HEADER || fread(h, LM_BLOB_HEADER, 1, f) != 1) {
        LOG_E(MOD, "%s: truncated: %llu bytes, a header alone is %u", path, (unsigned long long)*size, LM_BLOB_HEADER);
        return -EBADMSG;
    }
    return 0;
}

int lm_model_arena_bytes(const char *path, size_t *bytes)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        LOG_E(MOD, "%s: %s", path, strerror(errno));
        return errno == ENOENT ? -ENOENT : -EIO;
    }
    struct lm_blob_header h;
    uint64_t size;
    int rc = read_header(f, path, &h, &size);
    fclose(f);
    if (rc == 0)
        rc = check_header(&h, size, path);
    if (rc == 0)
        *bytes = (size_t)size + sizeof(struct lm_model) + 2 * LM_BLOB_ALIGN;
    return rc;
}

int lm_model_load(const char *path, struct avb_arena *arena, struct lm_model **out)
{
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) {
        int e = errno;
        LOG_E(MOD, "%s: %s (the blob is made by `make`: build/models/lm68.bin)", path, strerror(e));
        return e == ENOENT ? -ENOENT : -EIO;
    }
    struct lm_blob_header h;
    uint64_t size;
    int rc = read_header(f, path, &h, &size);
    if (rc == 0)
        rc = check_header(&h, size, path);
    if (rc) {
        fclose(f);
        return rc;
    }
    struct lm_model *m = AVB_ARENA_NEW(arena, struct lm_model, 1, "lm_model");
    uint8_t *blob = avb_arena_alloc(arena, (size_t)size, LM_BLOB_ALIGN, "lm_blob");
    if (!m || !blob) {
        LOG_E(MOD, "%s: arena '%s' too small for the %llu-byte blob (see lm_model_arena_bytes)", path,
              arena->name ? arena->name : "?", (unsigned long long)size);
        fclose(f);
        return -ENOMEM;
    }
    /* Read in 512 KiB chunks and CRC each while it is still in L2: one pass over DRAM instead of
     * two (measured: 55 ms instead of 73 ms for the 33 MB blob into pre-touched memory). */
    memcpy(blob, &h, LM_BLOB_HEADER);
    uint32_t crc = avb_crc32(0, blob + LM_BLOB_CRC_FROM, LM_BLOB_HEADER - LM_BLOB_CRC_FROM);
    for (size_t off = LM_BLOB_HEADER; off < (size_t)size;) {
        size_t n = (size_t)size - off < (512u << 10) ? (size_t)size - off : (512u << 10);
        if (fread(blob + off, 1, n, f) != n) {
            LOG_E(MOD, "%s: short read at byte %zu (%s)", path, off,
                  ferror(f) ? strerror(errno) : "file shrank while loading");
            fclose(f);
            return -EIO;
        }
        crc = avb_crc32(crc, blob + off, n);
        off += n;
    }
    fclose(f);
    if (crc != h.crc32) {
        LOG_E(MOD, "%s: field crc32: stored 0x%08x, computed 0x%08x (corrupt blob; rebuild it)", path, h.crc32, crc);
        return -EBADMSG;
    }
    m->points = h.points;
    m->cascades = h.cascades;
    m->trees = h.trees;
    m->depth = h.depth;
    m->pool = h.pool;
    m->nodes = (1 << h.depth) - 1;
    m->leaves = 1 << h.depth;
    m->crc32 = crc;
    m->bytes = (size_t)size;
    m->mean_q24 = (const int32_t *)(blob + h.offset[LM_SEC_MEAN_Q24]);
    m->anchor = blob + h.offset[LM_SEC_ANCHOR];
    m->delta_q24 = (const int32_t *)(blob + h.offset[LM_SEC_DELTA_Q24]);
    m->acc_shift = blob + h.offset[LM_SEC_ACC_SHIFT];
    m->tree = (const uint32_t *)(blob + h.offset[LM_SEC_TREE]);
    m->leaf_q = (const int16_t *)(blob + h.offset[LM_SEC_LEAF_Q]);
    if (h.flags & LM_BLOB_FLOAT) {
        m->mean_f = (const float *)(blob + h.offset[LM_SEC_MEAN_F]);
        m->delta_f = (const float *)(blob + h.offset[LM_SEC_DELTA_F]);
        m->leaf_f = (const float *)(blob + h.offset[LM_SEC_LEAF_F]);
    }
    rc = check_payload(m, path);
    if (rc == 0)
        rc = check_spread(m, path);
    if (rc)
        return rc;
    *out = m;
    return 0;
}

int lm_model_has_float(const struct lm_model *m)
{
    return m && m->leaf_f != NULL;
}

void lm_model_info(const struct lm_model *m, struct lm_model_info *info)
{
    info->points = m->points;
    info->cascades = m->cascades;
    info->trees = m->trees;
    info->depth = m->depth;
    info->pool = m->pool;
    info->crc32 = m->crc32;
    info->bytes = m->bytes;
}

/* Logs what is wrong, naming fn: NULL pointers, the image view (1..32767, stride >= w), the box. */
static int check_args(const struct lm_model *m, const struct avb_grey *g, const struct lm_box *box,
                      const struct lm_shape *out, const char *fn)
{
    const uint8_t *img = g ? g->px : NULL;
    if (!m || !img || !box || !out) {
        LOG_E(MOD, "%s: NULL argument (model %p, img %p, box %p, out %p)", fn, (const void *)m,
              (const void *)img, (const void *)box, (const void *)out);
        return -EINVAL;
    }
    const int w = g->w, h = g->h, stride = g->stride;
    if (w < 1 || h < 1 || w > 32767 || h > 32767 || stride < w) {
        LOG_E(MOD, "%s: image %dx%d stride %d invalid (1..32767, stride >= w)", fn, w, h, stride);
        return -EINVAL;
    }
    if (box->right < box->left || box->bottom < box->top || box->left < -32767 || box->top < -32767 ||
        box->right > 32767 || box->bottom > 32767) {
        LOG_E(MOD, "%s: box (%d,%d)-(%d,%d) invalid (inclusive corners, right >= left, within +-32767)",
              fn, box->left, box->top, box->right, box->bottom);
        return -EINVAL;
    }
    return 0;
}

int lm_fit_fixed(const struct lm_model *m, const struct avb_grey *g, const struct lm_box *box, struct lm_shape *out)
{
    int rc = check_args(m, g, box, out, "lm_fit_fixed");
    if (rc == 0)
        lm_fixed_shape(m, g, box, out);
    return rc;
}

int lm_fit_float(const struct lm_model *m, const struct avb_grey *g, const struct lm_box *box, struct lm_shape *out)
{
    int rc = check_args(m, g, box, out, "lm_fit_float");
    if (rc == 0 && !m->leaf_f) {
        LOG_E(MOD, "lm_fit_float: the model has no float section (load lm68_ref.bin, not lm68.bin)");
        rc = -ENOTSUP;
    }
    if (rc == 0)
        lm_float_shape(m, g, box, out);
    return rc;
}

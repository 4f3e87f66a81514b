/* SPDX-License-Identifier: Apache-2.0 */
/* lm_blob_write.c — quantises a float ERT model into the blob of lm_blob.h (build time only:
 * used by src/host/tools/lm_convert.c and by the tests that build small synthetic models).
 * Quantisation (documented in docs/landmarks.md):
 *   mean   -> Q24 int32, round to nearest (|mean| < 2 box units, checked at load).
 *   delta  -> Q24 int32, round to nearest; |delta| must be < 1 box unit (sample positions need
 *             ~1e-7 box precision: a 1e-5 error already flips ~1% of nearest-pixel features).
 *   thresh -> floor(thresh), clamped to [-256, 256] (intensity differences lie in [-255, 255], so
 *             the clamp changes no decision); exact for integer pixel values. Packed with the two
 *             pool indices and the leaf shifts into one TREE line per tree (lm_blob.h).
 *   leaves -> per leaf vector l: s_nat = the largest s <= 30 with max|leaf| * 2^s <= 32767; per
 *             cascade c: q_c = s_min + log2 headroom so that T * 32768 * 2^(q_c - s_min) < 2^31 (the
 *             int32 accumulator cannot overflow), and s_l = min(s_nat, q_c); leaf_q = round(leaf *
 *             2^s_l). Example: the largest leaf 0.0605 gets s = 19 (0.0605 -> 31719); a typical leaf
 *             of max 0.0009 gets s = 25 (step 3e-8 box units). The cascade-wide single scale lost
 *             ~6 bits on typical leaves and, through flipped pixel samples, cost 0.4% of the IOD. */
#include "landmarks/lm_blob.h"
#include "core/bytes.h"
#include "core/log.h"
#include "core/progress.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MOD "lm_blob"

static size_t align_up(size_t v) { return (v + LM_BLOB_ALIGN - 1) / LM_BLOB_ALIGN * LM_BLOB_ALIGN; }

static void putf(uint8_t *p, float f) { uint32_t u; memcpy(&u, &f, 4); avb_put_le32(p, u); }

static void progress_bar(struct avb_progress *p, const char *what, size_t done, size_t total)
{
    if (p) avb_progress_set(p, what, done, total);
}

static int check_counts(const struct lm_blob_src *s)
{
    if (s->points < 1 || s->points > 255 || s->cascades < 1 || s->cascades > LM_MAX_CASCADES ||
        s->trees < 1 || s->trees > LM_MAX_TREES || s->depth < 1 || s->depth > LM_MAX_DEPTH ||
        s->pool < 1 || s->pool > LM_MAX_POOL) {
        LOG_E(MOD, "counts out of range: points %d, cascades %d, trees %d, depth %d, pool %d",
              s->points, s->cascades, s->trees, s->depth, s->pool);
        return -ERANGE;
    }
    return 0;
}

int lm_blob_write(const char *path, const struct lm_blob_src *s, int with_float, struct avb_progress *progress)
{
    int rc = check_counts(s);
    if (rc)
        return rc;
    struct lm_blob_header h;
    memset(&h, 0, sizeof h);
    memcpy(h.magic, LM_BLOB_MAGIC, 8);
    h.version = LM_BLOB_VERSION;
    h.header_bytes = LM_BLOB_HEADER;
    h.points = (uint16_t)s->points;
    h.cascades = (uint16_t)s->cascades;
    h.trees = (uint16_t)s->trees;
    h.depth = (uint16_t)s->depth;
    h.pool = (uint16_t)s->pool;
    h.flags = with_float ? LM_BLOB_FLOAT : 0;
    size_t off = LM_BLOB_HEADER;
    for (int i = 0; i < LM_SEC_COUNT; i++) {
        size_t n = lm_blob_section_bytes(&h, i);
        if (!n)
            continue;
        off = align_up(off);
        h.offset[i] = (uint32_t)off;
        off += n;
    }
    if (off > 0xFFFFFFFFu) {
        LOG_E(MOD, "%s: blob of %zu bytes exceeds the 4 GiB format limit", path, off);
        return -EFBIG;
    }
    h.file_bytes = (uint32_t)off;
    const int P2 = 2 * s->points, C = s->cascades, T = s->trees, K = s->pool;
    const int N = (1 << s->depth) - 1, L = 1 << s->depth;
    uint8_t *b = calloc(1, off);
    uint32_t *tw = calloc((size_t)C * T * L, sizeof *tw);       /* TREE words; leaf shifts added below */
    if (!b || !tw) {
        free(b);
        free(tw);
        return -ENOMEM;
    }
    rc = -ERANGE;

    for (int i = 0; i < P2; i++) {
        double v = rint((double)s->mean[i] * 16777216.0);            /* Q24 */
        if (!(fabs(v) < 2147483647.0)) {
            LOG_E(MOD, "mean shape value %d = %g out of the Q24 range", i, (double)s->mean[i]);
            goto out;
        }
        avb_put_le32(b + h.offset[LM_SEC_MEAN_Q24] + 4 * i, (uint32_t)(int32_t)v);
        if (with_float)
            putf(b + h.offset[LM_SEC_MEAN_F] + 4 * i, s->mean[i]);
    }
    for (int i = 0; i < C * K; i++) {
        if (s->anchor[i] >= (uint32_t)s->points) {
            LOG_E(MOD, "cascade %d pool %d: anchor %u >= %d points", i / K, i % K, s->anchor[i], s->points);
            goto out;
        }
        b[h.offset[LM_SEC_ANCHOR] + i] = (uint8_t)s->anchor[i];
        for (int k = 0; k < 2; k++) {
            float d = s->delta[2 * i + k];
            double q = rint((double)d * 16777216.0);                   /* Q24 */
            if (!(fabs(q) < 16777216.0)) {
                LOG_E(MOD, "cascade %d pool %d: delta %c = %g outside (-1, 1) box units", i / K, i % K,
                      k ? 'y' : 'x', (double)d);
                goto out;
            }
            avb_put_le32(b + h.offset[LM_SEC_DELTA_Q24] + 4 * (2 * i + k), (uint32_t)(int32_t)q);
            if (with_float)
                putf(b + h.offset[LM_SEC_DELTA_F] + 4 * (2 * i + k), d);
        }
    }
    for (int i = 0; i < C * T * N; i++) {
        uint32_t i1 = s->split_idx[2 * i], i2 = s->split_idx[2 * i + 1];
        float t = s->split_thr[i];
        if (i1 >= (uint32_t)K || i2 >= (uint32_t)K || isnan(t)) {
            LOG_E(MOD, "cascade %d tree %d node %d: index %u/%u (pool %d) or threshold %g invalid",
                  i / (T * N), i / N % T, i % N, i1, i2, K, (double)t);
            goto out;
        }
        double ft = floor((double)t);
        ft = ft < -256 ? -256 : ft > 256 ? 256 : ft;
        tw[(size_t)(i / N) * L + i % N] = lm_tree_word(i1, i2, (int)ft, 0);
    }
    size_t per_c = (size_t)T * L * P2;
    uint8_t lsh[LM_MAX_TREES * 16];
    if (T * L > (int)sizeof lsh) {
        LOG_E(MOD, "%d trees x %d leaves exceed the writer's %zu-leaf table", T, L, sizeof lsh);
        goto out;
    }
    for (int c = 0; c < C; c++) {
        const float *lf = s->leaf + per_c * c;
        for (size_t i = 0; i < per_c; i++) {
            if (!isfinite(lf[i])) {
                LOG_E(MOD, "cascade %d tree %zu leaf %zu value %zu is not finite", c, i / ((size_t)L * P2),
                      i / P2 % L, i % P2);
                goto out;
            }
        }
        int smin = 30;
        for (int l = 0; l < T * L; l++) {
            double lmax = 0;
            for (int e = 0; e < P2; e++)
                lmax = fabs(lf[(size_t)l * P2 + e]) > lmax ? fabs(lf[(size_t)l * P2 + e]) : lmax;
            int sh = 30;
            while (sh > 0 && rint(lmax * ldexp(1.0, sh)) > 32767.0)
                sh--;
            if (rint(lmax * ldexp(1.0, sh)) > 32767.0) {
                LOG_E(MOD, "cascade %d tree %d leaf %d: magnitude %g >= 32767 box units", c, l / L, l % L, lmax);
                goto out;
            }
            lsh[l] = (uint8_t)sh;
            smin = sh < smin ? sh : smin;
        }
        int q = smin;
        while (q < 30 && (double)T * ldexp(32768.0, q + 1 - smin) < 2147483648.0)
            q++;
        if ((double)T * ldexp(32768.0, q - smin) >= 2147483648.0) {
            LOG_E(MOD, "cascade %d: %d trees are too many for the int32 accumulator", c, T);
            goto out;
        }
        b[h.offset[LM_SEC_ACC_SHIFT] + c] = (uint8_t)q;
        uint8_t *q16 = b + h.offset[LM_SEC_LEAF_Q] + 2 * per_c * c;
        for (int l = 0; l < T * L; l++) {
            int sh = lsh[l] < q ? lsh[l] : q;
            tw[(size_t)c * T * L + l] |= (uint32_t)(q - sh) << 28;     /* d_l <= 7: the bound above */
            for (int e = 0; e < P2; e++)
                avb_put_le16(q16 + 2 * ((size_t)l * P2 + e), (uint16_t)(int)rint(ldexp((double)lf[(size_t)l * P2 + e], sh)));
        }
        if (with_float) {
            uint8_t *fp = b + h.offset[LM_SEC_LEAF_F] + 4 * per_c * c;
            for (size_t i = 0; i < per_c; i++)
                putf(fp + 4 * i, lf[i]);
        }
        progress_bar(progress, "quantise", (size_t)c + 1, (size_t)C);
    }
    for (size_t i = 0; i < (size_t)C * T * L; i++)
        avb_put_le32(b + h.offset[LM_SEC_TREE] + 4 * i, tw[i]);
    h.crc32 = 0;
    memcpy(b, &h, LM_BLOB_HEADER);
    h.crc32 = avb_crc32(0, b + LM_BLOB_CRC_FROM, off - LM_BLOB_CRC_FROM);
    memcpy(b, &h, LM_BLOB_HEADER);

    FILE *f = fopen(path, "wb");
    if (!f) {
        LOG_E(MOD, "%s: %s", path, strerror(errno));
        rc = -errno;
        goto out;
    }
    size_t chunk = 1u << 22, done = 0;
    while (done < off) {
        size_t n = off - done < chunk ? off - done : chunk;
        if (fwrite(b + done, 1, n, f) != n)
            break;
        done += n;
        progress_bar(progress, "write", done, off);
    }
    if (fclose(f) != 0 || done != off) {
        LOG_E(MOD, "%s: write failed after %zu of %zu bytes", path, done, off);
        remove(path);
        rc = -EIO;
        goto out;
    }
    rc = 0;
out:
    free(tw);
    free(b);
    return rc;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* det_model.c — checks a face-cascade blob (det_blob.h) and unpacks it into arena memory. */
#include "detect/det_internal.h"
#include "core/arena_file.h"
#include "core/log.h"
#include <errno.h>
#include <string.h>

#define MOD "detect"

static int check_header(const uint32_t *h, size_t len, const char *name)
{
    if (h[DET_H_MAGIC] != DET_BLOB_MAGIC) {
        LOG_E(MOD, "%s: bad magic 0x%08x (want \"AVFC\"): not a face-cascade blob", name, h[DET_H_MAGIC]);
        return -EINVAL;
    }
    if (h[DET_H_VERSION] != DET_BLOB_VERSION) {
        LOG_E(MOD, "%s: version %u, this build reads %u (rebuild the model)", name, h[DET_H_VERSION],
              DET_BLOB_VERSION);
        return -EINVAL;
    }
    if (h[DET_H_HDR_BYTES] != DET_BLOB_HDR_BYTES) {
        LOG_E(MOD, "%s: header_bytes %u != %u", name, h[DET_H_HDR_BYTES], DET_BLOB_HDR_BYTES);
        return -EINVAL;
    }
    if (h[DET_H_LEAF_FRAC] != DET_BLOB_LEAF_FRAC || h[DET_H_NODE_FRAC] != DET_BLOB_NODE_FRAC) {
        LOG_E(MOD, "%s: Q formats leaf %u / node %u, want %d / %d", name, h[DET_H_LEAF_FRAC],
              h[DET_H_NODE_FRAC], DET_BLOB_LEAF_FRAC, DET_BLOB_NODE_FRAC);
        return -EINVAL;
    }
    if (h[DET_H_WIN_W] < 4 || h[DET_H_WIN_W] > 64 || h[DET_H_WIN_H] < 4 || h[DET_H_WIN_H] > 64) {
        LOG_E(MOD, "%s: window %ux%u outside 4..64", name, h[DET_H_WIN_W], h[DET_H_WIN_H]);
        return -EINVAL;
    }
    const uint32_t lim = 1u << 20; /* sanity bound on every count (alt2 has 2094 nodes) */
    for (int i = DET_H_STAGES; i <= DET_H_FEATURES; i++)
        if (h[i] == 0 || h[i] > lim) {
            LOG_E(MOD, "%s: header count %d is %u (want 1..%u)", name, i, h[i], lim);
            return -EINVAL;
        }
    uint64_t want = (uint64_t)h[DET_H_STAGES] * DET_BLOB_STAGE_BYTES + (uint64_t)h[DET_H_TREES] * DET_BLOB_TREE_BYTES +
                    (uint64_t)h[DET_H_NODES] * DET_BLOB_NODE_BYTES + (uint64_t)h[DET_H_LEAVES] * DET_BLOB_LEAF_BYTES +
                    (uint64_t)h[DET_H_FEATURES] * DET_BLOB_FEAT_BYTES + (uint64_t)h[DET_H_NODES] * h[DET_H_CAT_WORDS] * 4u;
    if (h[DET_H_CAT_WORDS] != ((h[DET_H_FLAGS] & DET_BLOB_FLAG_LBP) ? DET_BLOB_LBP_WORDS : 0u)) {
        LOG_E(MOD, "%s: cat_words %u does not match the feature type (%s)", name, h[DET_H_CAT_WORDS],
              (h[DET_H_FLAGS] & DET_BLOB_FLAG_LBP) ? "LBP" : "Haar");
        return -EINVAL;
    }
    if (want != h[DET_H_PAYLOAD]) {
        LOG_E(MOD, "%s: payload_bytes %u does not match the counts (%llu)", name, h[DET_H_PAYLOAD],
              (unsigned long long)want);
        return -EINVAL;
    }
    if (len < DET_BLOB_HDR_BYTES + (uint64_t)h[DET_H_PAYLOAD]) {
        LOG_E(MOD, "%s: truncated: %zu bytes, the header announces %u", name, len,
              DET_BLOB_HDR_BYTES + h[DET_H_PAYLOAD]);
        return -ENODATA;
    }
    if (len > DET_BLOB_HDR_BYTES + (uint64_t)h[DET_H_PAYLOAD]) {
        LOG_E(MOD, "%s: %zu bytes, the header announces %u (trailing data)", name, len,
              DET_BLOB_HDR_BYTES + h[DET_H_PAYLOAD]);
        return -EINVAL;
    }
    if (h[DET_H_FLAGS] & ~(DET_BLOB_FLAG_TILTED | DET_BLOB_FLAG_LBP)) {
        LOG_E(MOD, "%s: unknown flags 0x%x", name, h[DET_H_FLAGS]);
        return -EINVAL;
    }
    if (h[DET_H_FLAGS] & DET_BLOB_FLAG_TILTED) {
        LOG_E(MOD, "%s: tilted features are not supported by this evaluator", name);
        return -ENOTSUP;
    }
    return 0;
}

/* Structural checks of the unpacked model: every index stays inside its table. */
static int check_model(const struct det_model *m, const char *name)
{
    uint32_t t = 0, nd = 0, lf = 0;
    for (uint32_t s = 0; s < m->n_stages; s++) {
        if (m->stages[s].n_trees == 0 || m->stages[s].n_trees > m->n_trees - t) {
            LOG_E(MOD, "%s: stage %u: n_trees %u overruns the %u trees", name, s, m->stages[s].n_trees, m->n_trees);
            return -EINVAL;
        }
        t += m->stages[s].n_trees;
    }
    if (t != m->n_trees) {
        LOG_E(MOD, "%s: stages use %u trees, header says %u", name, t, m->n_trees);
        return -EINVAL;
    }
    for (uint32_t i = 0; i < m->n_trees; i++) {
        int n = m->tree_nodes[i];
        if (n == 0 || (uint32_t)n > m->n_nodes - nd) {
            LOG_E(MOD, "%s: tree %u: %d nodes overrun the node table", name, i, n);
            return -EINVAL;
        }
        for (int k = 0; k < n; k++) {
            const struct det_src_node *q = &m->nodes[nd + k];
            int32_t c[2] = { q->left, q->right };
            for (int j = 0; j < 2; j++)
                if ((c[j] > 0 && (c[j] <= k || c[j] >= n)) || (c[j] <= 0 && c[j] < -n)) {
                    LOG_E(MOD, "%s: tree %u node %d: child %d outside the tree", name, i, k, c[j]);
                    return -EINVAL;
                }
            if (q->feature >= m->n_features) {
                LOG_E(MOD, "%s: tree %u node %d: feature %u >= %u", name, i, k, q->feature, m->n_features);
                return -EINVAL;
            }
        }
        nd += (uint32_t)n;
        lf += (uint32_t)n + 1;
    }
    if (nd != m->n_nodes || lf != m->n_leaves) {
        LOG_E(MOD, "%s: trees use %u nodes / %u leaves, header says %u / %u", name, nd, lf, m->n_nodes, m->n_leaves);
        return -EINVAL;
    }
    /* A stage's score is an int32 sum of one leaf per tree: the worst case must fit. */
    uint32_t lv = 0;
    t = 0;
    for (uint32_t s = 0; s < m->n_stages; s++) {
        int64_t worst = 0;
        for (uint32_t k = 0; k < m->stages[s].n_trees; k++, t++) {
            int64_t big = 0;
            for (uint32_t j = 0; j <= m->tree_nodes[t]; j++, lv++) {
                int64_t v = m->leaves_q22[lv];
                if (v < 0) v = -v;
                if (v > big) big = v;
            }
            worst += big;
        }
        if (worst > INT32_MAX) {
            LOG_E(MOD, "%s: stage %u: leaf values sum to %lld, beyond the int32 score", name, s, (long long)worst);
            return -EINVAL;
        }
    }
    for (uint32_t f = 0; f < m->n_features && m->lbp; f++) {
        const struct det_rect *rc = &m->features[f].r[0];
        if (m->features[f].n_rects != 1 || rc->w == 0 || rc->h == 0 || rc->x + 3 * rc->w > m->win_w ||
            rc->y + 3 * rc->h > m->win_h) {
            LOG_E(MOD, "%s: LBP feature %u (%u,%u cells %ux%u) leaves the %dx%d window", name, f, rc->x, rc->y,
                  rc->w, rc->h, m->win_w, m->win_h);
            return -EINVAL;
        }
    }
    for (uint32_t f = 0; f < m->n_features && !m->lbp; f++) {
        const struct det_feature *ft = &m->features[f];
        if (ft->n_rects < 2 || ft->n_rects > 3) {
            LOG_E(MOD, "%s: feature %u: %d rectangles", name, f, ft->n_rects);
            return -EINVAL;
        }
        for (int r = 0; r < ft->n_rects; r++) {
            const struct det_rect *rc = &ft->r[r];
            if (rc->w == 0 || rc->h == 0 || rc->x + rc->w > m->win_w || rc->y + rc->h > m->win_h ||
                rc->weight == 0 || rc->weight < -8 || rc->weight > 8) {
                LOG_E(MOD, "%s: feature %u rect %d (%u,%u %ux%u weight %d) outside the %dx%d window or weight range",
                      name, f, r, rc->x, rc->y, rc->w, rc->h, (int)rc->weight, m->win_w, m->win_h);
                return -EINVAL;
            }
        }
    }
    return 0;
}

int det_model_load(const void *blob, size_t len, const char *name,
                       struct avb_arena *a, struct det_model **out)
{
    const uint8_t *b = blob;
    uint32_t h[DET_H_WORDS];
    int rc;
    *out = NULL;
    if (!name) name = "face cascade";
    if (!blob || len < DET_BLOB_HDR_BYTES) {
        LOG_E(MOD, "%s: truncated: %zu bytes, a header alone is %u", name, len, DET_BLOB_HDR_BYTES);
        return -ENODATA;
    }
    for (int i = 0; i < DET_H_WORDS; i++) h[i] = det_rd32(b + 4 * i);
    if ((rc = check_header(h, len, name))) return rc;
    uint32_t crc = avb_crc32(0, b, DET_BLOB_HDR_BYTES - 4);
    crc = avb_crc32(crc, b + DET_BLOB_HDR_BYTES, h[DET_H_PAYLOAD]);
    if (crc != h[DET_H_CRC]) {
        LOG_E(MOD, "%s: CRC32 0x%08x, header says 0x%08x (corrupt file)", name, crc, h[DET_H_CRC]);
        return -EBADMSG;
    }
    struct det_model *m = AVB_ARENA_NEW(a, struct det_model, 1, "det model");
    if (!m) return -ENOMEM;
    m->win_w = (int)h[DET_H_WIN_W];
    m->win_h = (int)h[DET_H_WIN_H];
    m->n_stages = h[DET_H_STAGES];
    m->n_trees = h[DET_H_TREES];
    m->n_nodes = h[DET_H_NODES];
    m->n_leaves = h[DET_H_LEAVES];
    m->n_features = h[DET_H_FEATURES];
    m->lbp = (h[DET_H_FLAGS] & DET_BLOB_FLAG_LBP) != 0;
    m->stages = AVB_ARENA_NEW(a, struct det_stage, m->n_stages, "det stages");
    m->tree_nodes = AVB_ARENA_NEW(a, uint8_t, m->n_trees, "det trees");
    m->nodes = AVB_ARENA_NEW(a, struct det_src_node, m->n_nodes, "det nodes");
    m->leaves_q22 = AVB_ARENA_NEW(a, int32_t, m->n_leaves, "det leaves");
    m->features = AVB_ARENA_NEW(a, struct det_feature, m->n_features, "det features");
    if (m->lbp) m->subsets = AVB_ARENA_NEW(a, uint32_t, (size_t)m->n_nodes * DET_BLOB_LBP_WORDS, "det subsets");
    if (!m->stages || !m->tree_nodes || !m->nodes || !m->leaves_q22 || !m->features || (m->lbp && !m->subsets))
        return -ENOMEM;
    const uint8_t *p = b + DET_BLOB_HDR_BYTES;
    for (uint32_t i = 0; i < m->n_stages; i++, p += DET_BLOB_STAGE_BYTES) {
        m->stages[i].thr_q22 = (int32_t)det_rd32(p);
        m->stages[i].n_trees = det_rd32(p + 4);
    }
    for (uint32_t i = 0; i < m->n_trees; i++, p += DET_BLOB_TREE_BYTES) {
        uint32_t n = det_rd32(p);
        if (n == 0 || n > 64) {
            LOG_E(MOD, "%s: tree %u has %u nodes (want 1..64)", name, i, n);
            return -EINVAL;
        }
        m->tree_nodes[i] = (uint8_t)n;
    }
    for (uint32_t i = 0; i < m->n_nodes; i++, p += DET_BLOB_NODE_BYTES) {
        m->nodes[i].left = (int32_t)det_rd32(p);
        m->nodes[i].right = (int32_t)det_rd32(p + 4);
        m->nodes[i].feature = det_rd32(p + 8);
        m->nodes[i].thr_q28 = (int32_t)det_rd32(p + 12);
    }
    for (uint32_t i = 0; i < m->n_leaves; i++, p += DET_BLOB_LEAF_BYTES) m->leaves_q22[i] = (int32_t)det_rd32(p);
    for (uint32_t i = 0; i < m->n_features; i++, p += DET_BLOB_FEAT_BYTES) {
        struct det_feature *f = &m->features[i];
        f->n_rects = (int)det_rd32(p);
        if (det_rd32(p + 4)) {
            LOG_E(MOD, "%s: feature %u is tilted: not supported by this evaluator", name, i);
            return -ENOTSUP;
        }
        for (int r = 0; r < 3; r++) {
            uint32_t g = det_rd32(p + 8 + 8 * r);
            f->r[r].x = (uint8_t)g;
            f->r[r].y = (uint8_t)(g >> 8);
            f->r[r].w = (uint8_t)(g >> 16);
            f->r[r].h = (uint8_t)(g >> 24);
            f->r[r].weight = (int32_t)det_rd32(p + 12 + 8 * r);
        }
    }
    for (uint32_t i = 0; m->lbp && i < m->n_nodes * DET_BLOB_LBP_WORDS; i++, p += 4) m->subsets[i] = det_rd32(p);
    if ((rc = check_model(m, name))) return rc;
    *out = m;
    LOG_I(MOD, "%s: %s %dx%d window, %u stages, %u trees, %u nodes, %u features", name, m->lbp ? "LBP" : "Haar",
          m->win_w, m->win_h, m->n_stages, m->n_trees, m->n_nodes, m->n_features);
    return 0;
}

int det_model_load_file(const char *path, struct avb_arena *a, struct det_model **out)
{
    struct avb_file_bytes f;
    *out = NULL;
    /* The raw file bytes are only needed while unpacking; they stay in the arena (init time). */
    int rc = avb_arena_read_file(a, path, 64 << 20, 16, MOD, "run make to build the model", &f);
    return rc ? rc : det_model_load(f.p, f.len, path, a, out);
}

void det_model_window(const struct det_model *m, int *win_w, int *win_h)
{
    *win_w = m->win_w;
    *win_h = m->win_h;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* hog_model.c — checks and unpacks the HOG blob (layout in hog_blob.h) into the arena. Every value
 * the scan indexes with or divides by is checked here; errors name the field. */
#include "detect/hog_internal.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "core/arena_file.h"
#include "core/log.h"

#define MOD "hog"

static int bad(const char *name, const char *field, const char *why, long long v)
{
    LOG_E(MOD, "%s: field %s: %s (%lld)", name, field, why, v);
    return -EINVAL;
}

static int check_header(const uint32_t *h, size_t len, const char *name)
{
    if (h[HOG_H_MAGIC] != HOG_BLOB_MAGIC) return bad(name, "magic", "not a HOG detector blob (AVHG)", h[HOG_H_MAGIC]);
    if (h[HOG_H_VERSION] != HOG_BLOB_VERSION) return bad(name, "version", "this build reads version 1", h[HOG_H_VERSION]);
    if (h[HOG_H_HDR_BYTES] != HOG_BLOB_HDR_BYTES) return bad(name, "header_bytes", "expected 80", h[HOG_H_HDR_BYTES]);
    uint64_t want = (uint64_t)HOG_BLOB_HDR_BYTES + h[HOG_H_PAYLOAD];
    if (len < want) {
        LOG_E(MOD, "%s: truncated: %zu bytes, the header announces %llu", name, len, (unsigned long long)want);
        return -ENODATA;
    }
    if (len > want) return bad(name, "payload_bytes", "trailing bytes after the payload", (long long)(len - want));
    if (h[HOG_H_FILTERS] < 1 || h[HOG_H_FILTERS] > HOG_MAX_FILTERS) return bad(name, "n_filters", "outside 1..16", h[HOG_H_FILTERS]);
    if (h[HOG_H_PLANES] != HOG_PLANES) return bad(name, "planes", "not 31 fHOG planes", h[HOG_H_PLANES]);
    if (h[HOG_H_FILT_ROWS] < 1 || h[HOG_H_FILT_ROWS] > HOG_MAX_FILT) return bad(name, "filt_rows", "outside 1..32", h[HOG_H_FILT_ROWS]);
    if (h[HOG_H_FILT_COLS] < 1 || h[HOG_H_FILT_COLS] > HOG_MAX_FILT) return bad(name, "filt_cols", "outside 1..32", h[HOG_H_FILT_COLS]);
    if (h[HOG_H_CELL] != 8) {
        LOG_E(MOD, "%s: field cell_size: %u, only 8 px cells are supported", name, h[HOG_H_CELL]);
        return -ENOTSUP;
    }
    if (h[HOG_H_PYR_N] < 4 || h[HOG_H_PYR_N] > 64) {
        LOG_E(MOD, "%s: field pyr_n: pyramid_down<%u> not supported (4..64)", name, h[HOG_H_PYR_N]);
        return -ENOTSUP;
    }
    if (h[HOG_H_MIN_LAYER_W] < 1 || h[HOG_H_MIN_LAYER_H] < 1 || h[HOG_H_MIN_LAYER_W] > 4096 || h[HOG_H_MIN_LAYER_H] > 4096)
        return bad(name, "min_layer", "outside 1..4096", h[HOG_H_MIN_LAYER_W]);
    if (h[HOG_H_MAX_LEVELS] < 1) return bad(name, "max_levels", "zero", 0);
    if (h[HOG_H_W_FRAC] > 15) return bad(name, "w_frac", "outside 0..15", h[HOG_H_W_FRAC]);
    if (h[HOG_H_WIN_W] < 1 || h[HOG_H_WIN_H] < 1 || h[HOG_H_WIN_W] > 4096 || h[HOG_H_WIN_H] > 4096)
        return bad(name, "window", "outside 1..4096", h[HOG_H_WIN_W]);
    return 0;
}

int hog_model_load(const void *blob, size_t len, const char *name,
                       struct avb_arena *a, struct hog_model **out)
{
    *out = NULL;
    const uint8_t *b = blob;
    if (len < HOG_BLOB_HDR_BYTES) {
        LOG_E(MOD, "%s: truncated: %zu bytes, a header is %u", name, len, HOG_BLOB_HDR_BYTES);
        return -ENODATA;
    }
    uint32_t h[HOG_H_WORDS];
    for (int k = 0; k < HOG_H_WORDS; k++) h[k] = hog_rd32(b + 4 * k);
    int r = check_header(h, len, name);
    if (r) return r;
    uint32_t crc = avb_crc32(0, b, 4 * HOG_H_CRC);
    crc = avb_crc32(crc, b + HOG_BLOB_HDR_BYTES, h[HOG_H_PAYLOAD]);
    if (crc != h[HOG_H_CRC]) {
        LOG_E(MOD, "%s: field crc32: 0x%08x, the content gives 0x%08x (damaged file; rebuild it)", name, h[HOG_H_CRC], crc);
        return -EBADMSG;
    }
    const int nf = (int)h[HOG_H_FILTERS], rows = (int)h[HOG_H_FILT_ROWS], cols = (int)h[HOG_H_FILT_COLS];
    const uint32_t n_terms = h[HOG_H_TERMS];
    const size_t term_bytes = 4 + 4 * (size_t)(rows + cols);
    const size_t fixed_elems = (size_t)nf * rows * cols * HOG_PLANES_PAD;
    const uint64_t need = 16 + 16ull * nf + (uint64_t)n_terms * term_bytes + 2ull * fixed_elems;
    if (n_terms > (uint32_t)nf * HOG_PLANES * HOG_MAX_FILT || need != h[HOG_H_PAYLOAD])
        return bad(name, "payload_bytes", "does not match the counts of filters and terms", h[HOG_H_PAYLOAD]);
    struct hog_model *m = AVB_ARENA_NEW(a, struct hog_model, 1, "hog model");
    struct hog_term *terms = AVB_ARENA_NEW(a, struct hog_term, n_terms ? n_terms : 1, "hog terms");
    float *tv = AVB_ARENA_NEW(a, float, (size_t)n_terms * (rows + cols) + 1, "hog term values");
    int16_t *wq = avb_arena_alloc(a, fixed_elems * 2, 64, "hog fixed filters");
    if (!m || !terms || !tv || !wq) return -ENOMEM;
    m->n_filters = nf;
    m->rows = rows;
    m->cols = cols;
    m->cell = (int)h[HOG_H_CELL];
    m->padding = (int)h[HOG_H_PADDING];
    m->win_w = (int)h[HOG_H_WIN_W];
    m->win_h = (int)h[HOG_H_WIN_H];
    m->pyr_n = (int)h[HOG_H_PYR_N];
    m->min_w = (int)h[HOG_H_MIN_LAYER_W];
    m->min_h = (int)h[HOG_H_MIN_LAYER_H];
    m->max_levels = h[HOG_H_MAX_LEVELS];
    m->w_frac = (int)h[HOG_H_W_FRAC];
    const uint8_t *p = b + HOG_BLOB_HDR_BYTES;
    m->iou_thresh = hog_rdf64(p);
    m->cov_thresh = hog_rdf64(p + 8);
    if (!(m->iou_thresh >= 0 && m->iou_thresh <= 1)) return bad(name, "nms.iou_thresh", "outside 0..1", 0);
    if (!(m->cov_thresh >= 0 && m->cov_thresh <= 1)) return bad(name, "nms.covered_thresh", "outside 0..1", 0);
    p += 16;
    uint32_t sum = 0;
    for (int i = 0; i < nf; i++, p += 16) {
        m->f[i].thresh = hog_rdf64(p);
        m->f[i].n_terms = (int)hog_rd32(p + 8);
        if (!isfinite(m->f[i].thresh) || fabs(m->f[i].thresh) > 1000) return bad(name, "filter.thresh", "not finite or |t| > 1000", i);
        if (hog_rd32(p + 8) > HOG_PLANES * HOG_MAX_FILT || hog_rd32(p + 12) != 0)
            return bad(name, "filter.n_terms", "out of range or reserved word set, filter", i);
        sum += hog_rd32(p + 8);
    }
    if (sum != n_terms) return bad(name, "n_terms", "the filters' term counts do not add up to the header's", sum);
    uint32_t t = 0;
    for (int i = 0; i < nf; i++) {
        m->f[i].terms = terms + t;
        int last = -1;
        for (int j = 0; j < m->f[i].n_terms; j++, t++, p += term_bytes) {
            uint32_t plane = hog_rd32(p);
            if (plane >= HOG_PLANES || (int)plane < last) {
                LOG_E(MOD, "%s: field term.plane: %u (filter %d term %d): not a plane or not ascending", name, plane, i, j);
                return -EINVAL;
            }
            last = (int)plane;
            float *v = tv + (size_t)t * (rows + cols);
            for (int k = 0; k < rows + cols; k++) {
                v[k] = hog_rdf32(p + 4 + 4 * (size_t)k);
                if (!isfinite(v[k]) || fabsf(v[k]) > 1e6f) {
                    LOG_E(MOD, "%s: field term.values: filter %d term %d value %d not finite or huge", name, i, j, k);
                    return -EINVAL;
                }
            }
            terms[t].plane = (int)plane;
            terms[t].col = v;
            terms[t].row = v + rows;
        }
    }
    for (size_t k = 0; k < fixed_elems; k++) {
        wq[k] = (int16_t)(uint16_t)(p[2 * k] | p[2 * k + 1] << 8);
        if (k % HOG_PLANES_PAD == HOG_PLANES && wq[k] != 0) return bad(name, "fixed.w_q", "padding plane 31 not zero", (long long)k);
        if (wq[k] == INT16_MIN) return bad(name, "fixed.w_q", "-32768 (the range is +-32767)", (long long)k);
    }
    for (int i = 0; i < nf; i++) m->f[i].w_q = wq + (size_t)i * rows * cols * HOG_PLANES_PAD;
    *out = m;
    return 0;
}

int hog_model_load_file(const char *path, struct avb_arena *a, struct hog_model **out)
{
    struct avb_file_bytes f;
    *out = NULL;
    int rc = avb_arena_read_file(a, path, 16 << 20, 16, MOD, "run make to build the model", &f);
    return rc ? rc : hog_model_load(f.p, f.len, path, a, out);
}

int hog_model_filters(const struct hog_model *m) { return m->n_filters; }

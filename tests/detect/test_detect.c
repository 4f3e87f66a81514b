/* SPDX-License-Identifier: Apache-2.0 */
/* test_detect — the detector's C-side contract: blob checks (truncated, CRC, magic, version,
 * structure, tilted), the evaluator on a hand-made cascade with known answers, grouping, the
 * dlib box map, argument checks and a sealed arena in the steady state. */
#include "detect/det_internal.h"
#include "core/arena.h"
#include "core/log.h"
#include "../support/test.h"
#include <errno.h>
#include "core/bytes.h"

#define MODEL "build/models/face_cascade.bin"

static uint8_t g_mem[16 << 20];

static size_t read_file(const char *path, uint8_t *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    size_t n = fread(buf, 1, cap, f);
    fclose(f);
    return n;
}

static void fix_crc(uint8_t *b, size_t len)
{
    uint32_t crc = avb_crc32(0, b, DET_BLOB_HDR_BYTES - 4);
    crc = avb_crc32(crc, b + DET_BLOB_HDR_BYTES, len - DET_BLOB_HDR_BYTES);
    det_wr32(b + 4 * DET_H_CRC, crc);
}

/* Captures error lines so a test can check that the message names the field. */
static char g_last_log[512];
static void capture(void *ctx, int level, const char *line, int len)
{
    (void)ctx; (void)level;
    snprintf(g_last_log, sizeof g_last_log, "%.*s", len, line);
}

TEST(crc32_vector)
{
    CHECK_EQ_INT(avb_crc32(0, "123456789", 9), 0xCBF43926u);
    uint32_t c = avb_crc32(0, "1234", 4);
    CHECK_EQ_INT(avb_crc32(c, "56789", 5), 0xCBF43926u); /* chainable */
}

static uint8_t g_blob[256 << 10];
static size_t g_blob_len;

TEST(real_blob_loads)
{
    g_blob_len = read_file(MODEL, g_blob, sizeof g_blob);
    if (!g_blob_len) SKIP(MODEL " not built (opencv-data missing?)");
    struct avb_arena a;
    avb_arena_init(&a, "t", g_mem, sizeof g_mem);
    struct det_model *m;
    CHECK_EQ_INT(det_model_load(g_blob, g_blob_len, "blob", &a, &m), 0);
    CHECK(m != NULL);
    if (!m) return;
    int w, h;
    det_model_window(m, &w, &h);
    CHECK_EQ_INT(w, 20);
    CHECK_EQ_INT(h, 20);
    CHECK_EQ_INT(m->n_stages, 20);   /* haarcascade_frontalface_alt2: 20 stages */
    CHECK_EQ_INT(m->n_trees, 1047);  /* 1047 two-node trees */
    CHECK_EQ_INT(m->n_nodes, 2094);
    CHECK_EQ_INT(m->n_features, 2094);
    /* First stage threshold 0.3506923 - 1e-5 in Q22 and first node threshold 0.0043272 in Q28. */
    CHECK_NEAR(m->stages[0].thr_q22 / 4194304.0, 0.35069230 - 1e-5, 1e-6);
    CHECK_NEAR(m->nodes[0].thr_q28 / 268435456.0, 4.3272329494357109e-03, 1e-8);
    CHECK_EQ_INT(m->features[0].r[1].weight, 2);
}

static int load_copy(const uint8_t *b, size_t len)
{
    static uint8_t mem[4 << 20];
    struct avb_arena a;
    avb_arena_init(&a, "t", mem, sizeof mem);
    struct det_model *m;
    g_last_log[0] = 0;
    avb_log_set_sink(capture, NULL);
    int rc = det_model_load(b, len, "blob", &a, &m);
    avb_log_set_sink(NULL, NULL);
    return rc;
}

TEST(blob_errors)
{
    if (!g_blob_len) SKIP(MODEL " not built");
    static uint8_t b[256 << 10];
    size_t n = g_blob_len;
    memcpy(b, g_blob, n);
    CHECK_EQ_INT(load_copy(b, n), 0);
    CHECK_EQ_INT(load_copy(b, n - 1), -ENODATA); /* truncated by one byte */
    CHECK(strstr(g_last_log, "truncated") != NULL);
    CHECK_EQ_INT(load_copy(b, 10), -ENODATA);
    CHECK_EQ_INT(load_copy(b, n / 2), -ENODATA);
    b[n - 7] ^= 0x10; /* a bit in the last feature */
    CHECK_EQ_INT(load_copy(b, n), -EBADMSG);
    CHECK(strstr(g_last_log, "CRC32") != NULL);
    memcpy(b, g_blob, n);
    b[0] = 'X';
    CHECK_EQ_INT(load_copy(b, n), -EINVAL);
    CHECK(strstr(g_last_log, "magic") != NULL);
    memcpy(b, g_blob, n);
    det_wr32(b + 4 * DET_H_VERSION, 2);
    CHECK_EQ_INT(load_copy(b, n), -EINVAL);
    CHECK(strstr(g_last_log, "version") != NULL);
    memcpy(b, g_blob, n);
    b[n] = 0;
    CHECK_EQ_INT(load_copy(b, n + 1), -EINVAL); /* trailing data */
    /* Structural: node 0's right child pointing back at itself, CRC made valid again. */
    memcpy(b, g_blob, n);
    uint32_t ns = det_rd32(b + 4 * DET_H_STAGES), nt = det_rd32(b + 4 * DET_H_TREES);
    size_t node0 = DET_BLOB_HDR_BYTES + ns * DET_BLOB_STAGE_BYTES + nt * DET_BLOB_TREE_BYTES;
    det_wr32(b + node0 + 4, 0u); /* right = 0 is a leaf: legal */
    fix_crc(b, n);
    CHECK_EQ_INT(load_copy(b, n), 0);
    det_wr32(b + node0 + 4, 5u); /* right = 5 in a 2-node tree */
    fix_crc(b, n);
    CHECK_EQ_INT(load_copy(b, n), -EINVAL);
    CHECK(strstr(g_last_log, "child") != NULL);
    memcpy(b, g_blob, n);
    det_wr32(b + node0 + 8, 99999u); /* feature index out of range */
    fix_crc(b, n);
    CHECK_EQ_INT(load_copy(b, n), -EINVAL);
    memcpy(b, g_blob, n);
    det_wr32(b + 4 * DET_H_FLAGS, DET_BLOB_FLAG_TILTED);
    fix_crc(b, n);
    CHECK_EQ_INT(load_copy(b, n), -ENOTSUP);
    memcpy(b, g_blob, n);
    det_wr32(b + 4 * DET_H_STAGES, ns + 1); /* counts no longer match payload_bytes */
    fix_crc(b, n);
    CHECK_EQ_INT(load_copy(b, n), -EINVAL);
    CHECK(strstr(g_last_log, "payload_bytes") != NULL);
}

/* A hand-made 8x8 cascade: one stage, one stump on "top half brighter than bottom half"
 * (rects: whole window weight -1, top half weight 2, i.e. top - bottom), threshold 0.1 in
 * normalised units, leaves -1 / +1, stage threshold 0. */
static size_t make_tiny_blob(uint8_t *b)
{
    uint32_t w[DET_H_WORDS] = { 0 };
    uint8_t *p = b + DET_BLOB_HDR_BYTES;
#define PUT(v) do { det_wr32(p, (uint32_t)(v)); p += 4; } while (0)
    PUT(0); PUT(1);                               /* stage: thr 0, 1 tree */
    PUT(1);                                       /* tree: 1 node */
    PUT(0); PUT(-1); PUT(0); PUT(26843546);       /* node: left leaf 0, right leaf 1, feature 0, 0.1 Q28 */
    PUT(-(1 << 22)); PUT(1 << 22);                /* leaves -1, +1 */
    PUT(2); PUT(0);                               /* feature: 2 rects */
    PUT(0 | 0 << 8 | 8 << 16 | 8 << 24); PUT(-1); /* 0,0 8x8 weight -1 */
    PUT(0 | 0 << 8 | 8 << 16 | 4 << 24); PUT(2);  /* 0,0 8x4 weight 2 */
    PUT(0); PUT(0);
#undef PUT
    w[DET_H_MAGIC] = DET_BLOB_MAGIC; w[DET_H_VERSION] = DET_BLOB_VERSION; w[DET_H_HDR_BYTES] = DET_BLOB_HDR_BYTES;
    w[DET_H_WIN_W] = 8; w[DET_H_WIN_H] = 8; w[DET_H_STAGES] = 1; w[DET_H_TREES] = 1; w[DET_H_NODES] = 1;
    w[DET_H_LEAVES] = 2; w[DET_H_FEATURES] = 1; w[DET_H_LEAF_FRAC] = DET_BLOB_LEAF_FRAC;
    w[DET_H_NODE_FRAC] = DET_BLOB_NODE_FRAC;
    w[DET_H_PAYLOAD] = (uint32_t)(p - b - DET_BLOB_HDR_BYTES);
    for (int i = 0; i < DET_H_WORDS; i++) det_wr32(b + 4 * i, w[i]);
    fix_crc(b, (size_t)(p - b));
    return (size_t)(p - b);
}

static uint8_t g_img[64 * 48];

/* Double-precision reference of the tiny cascade at factor 1 with OpenCV's scan rule (step 2,
 * one extra step after a stage-0 rejection); returns the hit count and fills hx/hy. */
static int tiny_reference(const uint8_t *img, int w, int h, int *hx, int *hy, int max)
{
    int n = 0;
    for (int y = 0; y + 8 <= h; y += 2)
        for (int x = 0; x + 8 <= w; x += 2) {
            double s = 0, q = 0, top = 0, all = 0;
            for (int j = 1; j < 7; j++)
                for (int i = 1; i < 7; i++) {
                    double v = img[(y + j) * w + x + i];
                    s += v;
                    q += v * v;
                }
            for (int j = 0; j < 8; j++)
                for (int i = 0; i < 8; i++) {
                    all += img[(y + j) * w + x + i];
                    if (j < 4) top += img[(y + j) * w + x + i];
                }
            double nf2 = 36 * q - s * s;
            if (!(nf2 > 0) || 36 / sqrt(nf2) >= 0.1) continue; /* flat window: refused */
            double f = (2 * top - all) / sqrt(nf2);
            if (f < 0.1) { x += 2; continue; } /* leaf -1 < stage threshold 0: stage 0 rejects */
            if (n < max) { hx[n] = x; hy[n] = y; }
            n++;
        }
    return n;
}

/* The tiny cascade of make_tiny_blob (kept in b) loaded into a fresh arena over g_mem. */
static struct det_model *tiny_model(struct avb_arena *a, uint8_t b[512])
{
    size_t n = make_tiny_blob(b);
    avb_arena_init(a, "t", g_mem, sizeof g_mem);
    struct det_model *m = NULL;
    CHECK_EQ_INT(det_model_load(b, n, "tiny", a, &m), 0);
    return m;
}

TEST(tiny_cascade_known_windows)
{
    uint8_t b[512];
    struct avb_arena a;
    struct det_model *m = tiny_model(&a, b);
    struct det *d;
    CHECK_EQ_INT(det_init(m, &a, 64, 48, &d), 0);
    avb_arena_seal(&a); /* the steady state must not allocate */
    struct det_params p;
    det_params_default(&p, m);
    p.min_neighbors = 0; /* raw hits */
    p.max_size = 8;      /* factor 1 only: step 2 */
    struct det_box out[256];
    struct det_stats st;
    /* Mid grey with a bright-over-dark 8x8 patch at (20, 12), then a pseudo-random texture. */
    for (int pass = 0; pass < 3; pass++) {
        uint32_t seed = 12345;
        for (int i = 0; i < 64 * 48; i++) {
            seed = seed * 1103515245u + 12345u;
            g_img[i] = pass == 2 ? (uint8_t)(seed >> 24) : 100;
        }
        for (int y = 0; y < 8; y++)
            for (int x = 0; x < 8; x++)
                g_img[(12 + y) * 64 + 20 + x] = (uint8_t)((y < 4) == (pass != 1) ? 200 : 20);
        int hx[256], hy[256];
        int want = tiny_reference(g_img, 64, 48, hx, hy, 256);
        int k = det_detect(d, &(struct avb_grey){ g_img, 64, 48, 64 }, NULL, &p, out, 256, &st);
        NOTE("pass %d: reference %d hits, ours %d, %u windows", pass, want, k, st.windows);
        CHECK_EQ_INT(k, want);
        CHECK_EQ_INT(st.scales, 1);
        CHECK_EQ_INT(st.sweep_done, 1);
        for (int i = 0; i < k && i < want; i++) {
            int found = 0;
            for (int j = 0; j < want; j++) found |= out[i].x == hx[j] && out[i].y == hy[j] && out[i].w == 8;
            CHECK(found);
        }
        if (pass == 0) {
            CHECK(want >= 1);
            CHECK_EQ_INT(det_run_window(d, 20, 12), 1);
            CHECK_EQ_INT(det_run_window(d, 0, 0), -1); /* flat: refused before the cascade */
        }
        if (pass == 1) CHECK_EQ_INT(det_run_window(d, 20, 12), 0); /* upside down: stage 0 rejects */
        if (pass == 2) CHECK(want > 5);                              /* texture: many hits */
    }
}

TEST(group_rectangles)
{
    uint8_t b[512];
    struct avb_arena a;
    struct det_model *m = tiny_model(&a, b);
    struct det *d;
    CHECK_EQ_INT(det_init(m, &a, 64, 48, &d), 0);
    /* Five similar 100x100 hits (edges within 0.1 * (100 + 100) = 20), two lone ones, and a
     * 4-hit group of small boxes inside the big group. */
    const struct det_cand c[] = {
        { 100, 100, 100, 100 }, { 104, 102, 100, 100 }, { 98, 99, 102, 102 }, { 101, 97, 100, 100 },
        { 103, 104, 98, 98 }, { 400, 100, 50, 50 }, { 10, 300, 40, 40 },
        { 130, 130, 30, 30 }, { 131, 130, 30, 30 }, { 130, 131, 30, 30 }, { 131, 131, 30, 30 },
    };
    memcpy(d->cand, c, sizeof c);
    d->n_cand = AVB_COUNTOF(c);
    struct det_box out[8];
    int k = det_group(d, 3, out, 8);
    CHECK_EQ_INT(k, 1); /* the small group (4 hits, inside a 5-hit group) is dropped: 5 > max(3, 4) */
    CHECK_EQ_INT(out[0].x, 101); /* mean 506 / 5 = 101.2 */
    CHECK_EQ_INT(out[0].y, 100); /* 502 / 5 = 100.4 */
    CHECK_EQ_INT(out[0].w, 100); /* 500 / 5 */
    CHECK_EQ_INT(out[0].neighbors, 5);
    memcpy(d->cand, c, sizeof c);
    d->n_cand = AVB_COUNTOF(c);
    k = det_group(d, 4, out, 8); /* groups need > 4 hits: the small one (4) is gone anyway */
    CHECK_EQ_INT(k, 1);
    memcpy(d->cand, c, sizeof c);
    d->n_cand = AVB_COUNTOF(c);
    k = det_group(d, 5, out, 8);
    CHECK_EQ_INT(k, 0);
    /* Transitivity: a chain of boxes each similar to the next forms one group. */
    for (int i = 0; i < 6; i++) d->cand[i] = (struct det_cand){ 100 + 15 * i, 100, 100, 100 };
    d->n_cand = 6;
    k = det_group(d, 3, out, 8);
    CHECK_EQ_INT(k, 1);
    CHECK_EQ_INT(out[0].x, 138); /* mean of 100..175 step 15 = 137.5 -> 138 */
}

TEST(dlib_box_map)
{
    struct det_box h = { 100, 200, 120, 120, 5, 0 }, o;
    det_box_to_dlib(NULL, &h, &o); /* NULL model: the Haar map */
    CHECK_EQ_INT(o.x, 104); /* + 0.035 * 120 = 4.2 */
    CHECK_EQ_INT(o.y, 217); /* + 0.139 * 120 = 16.68 */
    CHECK_EQ_INT(o.w, 111); /* 0.926 * 120 = 111.12 */
    CHECK_EQ_INT(o.h, 111);
    CHECK_EQ_INT(o.neighbors, 5);
    struct det_box h2 = { 0, 0, 200, 200, 1, 0 };
    det_box_to_dlib(NULL, &h2, &o);
    CHECK_EQ_INT(o.x, 7);   /* 7.0 */
    CHECK_EQ_INT(o.y, 28);  /* 27.8 */
    CHECK_EQ_INT(o.w, 185); /* 185.2 */
}

TEST(bad_arguments)
{
    uint8_t b[512];
    struct avb_arena a;
    struct det_model *m = tiny_model(&a, b);
    struct det *d;
    avb_log_set_sink(capture, NULL);
    CHECK_EQ_INT(det_init(m, &a, 4, 4, &d), -EINVAL); /* smaller than the window */
    CHECK_EQ_INT(det_init(m, &a, 32, 24, &d), 0);
    struct det_params p;
    det_params_default(&p, m);
    struct det_box out[4];
    CHECK_EQ_INT(det_detect(d, &(struct avb_grey){ g_img, 64, 48, 64 }, NULL, &p, out, 4, NULL), -EINVAL); /* > max */
    CHECK_EQ_INT(det_detect(d, &(struct avb_grey){ g_img, 32, 24, 16 }, NULL, &p, out, 4, NULL), -EINVAL); /* stride < w */
    p.scale_q24 = 1u << 24;
    CHECK_EQ_INT(det_detect(d, &(struct avb_grey){ g_img, 32, 24, 64 }, NULL, &p, out, 4, NULL), -EINVAL); /* scale 1 */
    det_params_default(&p, m);
    static const uint16_t zmap[24 * 32];
    struct avb_depth dp = { zmap, 32, 24, 32 };
    uint32_t fx = p.fx_q4;
    p.fx_q4 = 0; /* depth without a focal length */
    CHECK_EQ_INT(det_detect(d, &(struct avb_grey){ g_img, 32, 24, 64 }, &dp, &p, out, 4, NULL), -EINVAL);
    p.fx_q4 = fx;
    avb_log_set_sink(NULL, NULL);
    CHECK_EQ_INT(det_detect(d, &(struct avb_grey){ g_img, 32, 24, 64 }, NULL, &p, out, 4, NULL) >= 0, 1);
    struct det_model *m2;
    avb_log_set_sink(capture, NULL);
    CHECK_EQ_INT(det_model_load_file("/nonexistent/face.bin", &a, &m2), -ENOENT);
    CHECK(strstr(g_last_log, "/nonexistent/face.bin") != NULL);
    avb_log_set_sink(NULL, NULL);
}

/* The LBP blob: loads, LBP counts; its flag without subsets, or subsets on a Haar blob, refused. */
TEST(lbp_blob)
{
    static uint8_t b[64 << 10];
    size_t n = read_file("build/models/face_cascade_lbp.bin", b, sizeof b);
    if (!n) SKIP("build/models/face_cascade_lbp.bin not built");
    struct avb_arena a;
    avb_arena_init(&a, "t", g_mem, sizeof g_mem);
    struct det_model *m;
    CHECK_EQ_INT(det_model_load(b, n, "lbp", &a, &m), 0);
    if (!m) return;
    CHECK_EQ_INT(m->lbp, 1);
    CHECK_EQ_INT(m->win_w, 45);      /* lbpcascade_frontalface_improved: 45x45, 19 stages */
    CHECK_EQ_INT(m->n_stages, 19);
    CHECK_EQ_INT(m->n_nodes, 149);   /* stumps */
    CHECK_EQ_INT(m->subsets[0], 0xFFFFFFFFu); /* first subset word -1 */
    CHECK_EQ_INT(m->subsets[2], (uint32_t)-17409);
    struct det *d;
    CHECK_EQ_INT(det_init(m, &a, 320, 240, &d), 0);
    det_wr32(b + 4 * DET_H_CAT_WORDS, 0);
    fix_crc(b, n);
    CHECK_EQ_INT(load_copy(b, n), -EINVAL);
    CHECK(strstr(g_last_log, "cat_words") != NULL);
    if (g_blob_len) {
        static uint8_t h[256 << 10];
        memcpy(h, g_blob, g_blob_len);
        det_wr32(h + 4 * DET_H_CAT_WORDS, 8);
        fix_crc(h, g_blob_len);
        CHECK_EQ_INT(load_copy(h, g_blob_len), -EINVAL);
    }
}

int main(void)
{
    avb_log_set_level(AVB_LOG_WARN);
    RUN(crc32_vector);
    RUN(real_blob_loads);
    RUN(blob_errors);
    RUN(tiny_cascade_known_windows);
    RUN(group_rectangles);
    RUN(dlib_box_map);
    RUN(bad_arguments);
    RUN(lbp_blob);
    return test_summary();
}

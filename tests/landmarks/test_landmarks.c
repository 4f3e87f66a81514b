/* SPDX-License-Identifier: Apache-2.0 */
/* test_landmarks — the landmark stage without dlib: CRC, blob writer/loader errors, hand-computed
 * inference on tiny synthetic models (both paths), fixed-vs-float agreement on a random model, and
 * the converted 68-point blob (counts, load time, compact blob refusing the float path). */
#include "../support/test.h"
#include "lm_testdata.h"
#include "landmarks/lm_internal.h"
#include "core/clock.h"
#include <errno.h>
#include <pthread.h>
#include <unistd.h>
#include "core/bytes.h"

/* Per-process scratch directory: concurrent `make test` runs in one tree do not share files. */
static char syn_dir[200];
#define SYN_DIR syn_dir
static uint8_t arena_mem[4 << 20];

TEST(crc32_check_value)
{
    CHECK_EQ_INT(avb_crc32(0, "123456789", 9), 0xCBF43926u);          /* the CRC-32/ISO-HDLC check value */
    CHECK_EQ_INT(avb_crc32(avb_crc32(0, "1234", 4), "56789", 5), 0xCBF43926u);
    static uint8_t big[1000];
    for (int i = 0; i < 1000; i++)
        big[i] = (uint8_t)(i * 7);
    uint32_t a = avb_crc32(0, big, 1000), b = avb_crc32(avb_crc32(0, big, 3), big + 3, 997);
    CHECK_EQ_INT(a, b);                                               /* unaligned head + slicing body */
}

/* A synthetic model: mean shape on a 17 x 4 grid in the unit box; C cascades of T trees. */
struct syn {
    float mean[2 * LM_POINTS];
    uint32_t anchor[4 * 64];
    float delta[4 * 64 * 2];
    uint32_t split[4 * 32 * 15 * 2];
    float thr[4 * 32 * 15];
    float leaf[4 * 32 * 16 * 2 * LM_POINTS];
    struct lm_blob_src src;
};

static void syn_init(struct syn *s, int cascades, int trees, int depth, int pool)
{
    memset(s, 0, sizeof *s);
    for (int i = 0; i < LM_POINTS; i++) {
        s->mean[2 * i] = 0.1f + 0.05f * (float)(i % 17);
        s->mean[2 * i + 1] = 0.2f + 0.2f * (float)(i / 17);
    }
    s->src = (struct lm_blob_src){ .points = LM_POINTS, .cascades = cascades, .trees = trees, .depth = depth,
        .pool = pool, .mean = s->mean, .anchor = s->anchor, .delta = s->delta, .split_idx = s->split,
        .split_thr = s->thr, .leaf = s->leaf };
}

static int load_blob(const char *path, struct avb_arena *a, struct lm_model **m)
{
    avb_arena_init(a, "test", arena_mem, sizeof arena_mem);
    return lm_model_load(path, a, m);
}

static const char *syn_path(const char *name)
{
    static char p[512];
    snprintf(p, sizeof p, "%s/%s", SYN_DIR, name);
    return p;
}

/* One cascade, one depth-1 tree: f(point 0) - f(point 1) > 10 ? x += 0.1 : x -= 0.1. */
TEST(one_split_chooses_leaf)
{
    static struct syn s;
    syn_init(&s, 1, 1, 1, 2);
    s.anchor[0] = 0; s.anchor[1] = 1;                 /* deltas 0: sample exactly at points 0 and 1 */
    s.split[0] = 0; s.split[1] = 1; s.thr[0] = 10.5f; /* floor -> 10: diff 11 goes left, 10 right */
    for (int e = 0; e < 2 * LM_POINTS; e += 2) {
        s.leaf[e] = 0.1f;
        s.leaf[2 * LM_POINTS + e] = -0.1f;
    }
    CHECK_EQ_INT(lm_blob_write(syn_path("one.bin"), &s.src, 1, NULL), 0);
    struct avb_arena a;
    struct lm_model *m;
    CHECK_EQ_INT(load_blob(syn_path("one.bin"), &a, &m), 0);
    if (!m)
        return;
    static uint8_t img[100 * 100];
    struct lm_box box = { 10, 20, 50, 60 };            /* 41 x 41, scale 40 */
    /* point 0 at (0.1, 0.2) -> pixel (14, 28); point 1 at (0.15, 0.2) -> (16, 28) */
    for (int diff = 10; diff <= 11; diff++) {
        memset(img, 100, sizeof img);
        img[28 * 100 + 14] = (uint8_t)(100 + diff);
        struct lm_shape fx, fl;
        CHECK_EQ_INT(lm_fit_fixed(m, &(struct avb_grey){ img, 100, 100, 100 }, &box, &fx), 0);
        CHECK_EQ_INT(lm_fit_float(m, &(struct avb_grey){ img, 100, 100, 100 }, &box, &fl), 0);
        double dx = diff == 11 ? 0.1 : -0.1;
        for (int j = 0; j < LM_POINTS; j++) {
            double x = 10 + 40 * ((double)s.mean[2 * j] + dx), y = 20 + 40 * (double)s.mean[2 * j + 1];
            CHECK_NEAR(fx.q8[j].x, x * 256, 1.0);
            CHECK_NEAR(fx.q8[j].y, y * 256, 1.0);
            CHECK_NEAR(fl.q8[j].x, x * 256, 1.0);
            CHECK_EQ_INT(fx.px[j].x, (int)floor(x + 0.5));
            CHECK_EQ_INT(fl.px[j].x, (int)floor(x + 0.5));
            CHECK_EQ_INT(fl.px[j].y, (int)floor(y + 0.5));
        }
    }
    /* a pool point outside the image reads 0: box moved so point 1 is off-image at x < 0 */
    struct lm_box off = { -16, 20, 24, 60 };          /* point 1 -> x = -10, point 0 -> x = -12 */
    memset(img, 100, sizeof img);
    struct lm_shape fx;
    CHECK_EQ_INT(lm_fit_fixed(m, &(struct avb_grey){ img, 100, 100, 100 }, &off, &fx), 0);
    CHECK_NEAR(fx.q8[0].x, (-16 + 40 * (0.1 - 0.1)) * 256, 1.0);   /* 0 - 0 > 10 false: right leaf */
}

/* Cascade 0 scales the shape x2 about its centroid; cascade 1 samples at anchor 0 + sR * (0.1, 0)
 * = point 0 + (0.2, 0): the similarity must have found a = 2, b = 0. */
TEST(similarity_moves_pool_points)
{
    static struct syn s;
    syn_init(&s, 2, 1, 1, 2);
    double cx = 0, cy = 0;
    for (int i = 0; i < LM_POINTS; i++) {
        cx += s.mean[2 * i];
        cy += s.mean[2 * i + 1];
    }
    cx /= LM_POINTS;
    cy /= LM_POINTS;
    for (int i = 0; i < LM_POINTS; i++) {                 /* both leaves of cascade 0: mean - centroid */
        for (int l = 0; l < 2; l++) {
            s.leaf[l * 2 * LM_POINTS + 2 * i] = (float)(s.mean[2 * i] - cx);
            s.leaf[l * 2 * LM_POINTS + 2 * i + 1] = (float)(s.mean[2 * i + 1] - cy);
        }
    }
    s.anchor[2] = 0; s.delta[4] = 0.1f;                   /* cascade 1, feature 0: point 0 + (0.1, 0) */
    s.anchor[3] = 0; s.delta[6] = -0.1f;                  /* feature 1: point 0 - (0.1, 0) */
    s.split[2] = 0; s.split[3] = 1; s.thr[1] = 50.0f;
    for (int e = 0; e < 2 * LM_POINTS; e += 2)
        s.leaf[2 * 2 * 2 * LM_POINTS / 2 + e + 1] = 0.05f;   /* cascade 1 left leaf: y += 0.05 */
    CHECK_EQ_INT(lm_blob_write(syn_path("sim.bin"), &s.src, 1, NULL), 0);
    struct avb_arena a;
    struct lm_model *m;
    CHECK_EQ_INT(load_blob(syn_path("sim.bin"), &a, &m), 0);
    if (!m)
        return;
    static uint8_t img[300 * 300];
    struct lm_box box = { 50, 50, 150, 150 };           /* point 0 ends at (20, 40) after cascade 0 */
    double p0x = 2 * s.mean[0] - cx, p0y = 2 * s.mean[1] - cy;      /* point 0 after cascade 0 */
    for (int bright = 0; bright < 2; bright++) {
        memset(img, 0, sizeof img);
        if (bright) {                                    /* light the pixel at p0 + (0.2, 0) only */
            int px = (int)floor(50 + 100 * (p0x + 0.2) + 0.5), py = (int)floor(50 + 100 * p0y + 0.5);
            img[py * 300 + px] = 255;
        } else {                                         /* decoy at p0 + (0.1, 0): a = 1 would see it */
            int px = (int)floor(50 + 100 * (p0x + 0.1) + 0.5), py = (int)floor(50 + 100 * p0y + 0.5);
            img[py * 300 + px] = 255;
        }
        struct lm_shape fx, fl;
        CHECK_EQ_INT(lm_fit_fixed(m, &(struct avb_grey){ img, 300, 300, 300 }, &box, &fx), 0);
        CHECK_EQ_INT(lm_fit_float(m, &(struct avb_grey){ img, 300, 300, 300 }, &box, &fl), 0);
        double y0 = 50 + 100 * (p0y + (bright ? 0.05 : 0.0));
        CHECK_NEAR(fx.q8[0].y / 256.0, y0, 0.01);
        CHECK_NEAR(fl.q8[0].y / 256.0, y0, 0.01);
        CHECK_NEAR(fx.q8[0].x / 256.0, 50 + 100 * p0x, 0.01);
    }
}

static uint32_t rng = 12345;
static uint32_t rnd(void) { rng = rng * 1664525u + 1013904223u; return rng >> 8; }
static float frnd(float lo, float hi) { return lo + (hi - lo) * (float)(rnd() & 0xFFFF) / 65535.0f; }

/* T = 32: whole groups of the walk (8 trees) and of the sum (4 rows); T = 29: the rest paths too. */
static void random_model_case(int T, const char *name)
{
    static struct syn s;
    const int C = 4, D = 4, K = 64, N = 15, L = 16;
    syn_init(&s, C, T, D, K);
    for (int i = 0; i < C * K; i++) {
        s.anchor[i] = rnd() % LM_POINTS;
        s.delta[2 * i] = frnd(-0.2f, 0.2f);
        s.delta[2 * i + 1] = frnd(-0.2f, 0.2f);
    }
    for (int i = 0; i < C * T * N; i++) {
        s.split[2 * i] = rnd() % K;
        s.split[2 * i + 1] = rnd() % K;
        s.thr[i] = frnd(-64, 64);
    }
    for (int i = 0; i < C * T * L * 2 * LM_POINTS; i++)
        s.leaf[i] = frnd(-0.01f, 0.01f);
    CHECK_EQ_INT(lm_blob_write(syn_path(name), &s.src, 1, NULL), 0);
    struct avb_arena a;
    struct lm_model *m;
    CHECK_EQ_INT(load_blob(syn_path(name), &a, &m), 0);
    if (!m)
        return;
    static uint8_t img[240 * 320];
    for (size_t i = 0; i < sizeof img; i++)
        img[i] = (uint8_t)(128 + 100 * sin((double)(i % 320) * 0.21) * cos((double)(i / 320) * 0.17));
    int exact = 0, total = 0;
    double maxd = 0;
    for (int f = 0; f < 20; f++) {
        int sz = 40 + (int)(rnd() % 160);
        struct lm_box box = { (int)(rnd() % 200) - 20, (int)(rnd() % 120) - 20, 0, 0 };
        box.right = box.left + sz;
        box.bottom = box.top + sz;
        struct lm_shape fx, fl;
        CHECK_EQ_INT(lm_fit_fixed(m, &(struct avb_grey){ img, 320, 240, 320 }, &box, &fx), 0);
        CHECK_EQ_INT(lm_fit_float(m, &(struct avb_grey){ img, 320, 240, 320 }, &box, &fl), 0);
        for (int j = 0; j < LM_POINTS; j++) {
            double d = hypot(fx.q8[j].x - fl.q8[j].x, fx.q8[j].y - fl.q8[j].y) / 256.0;
            maxd = d > maxd ? d : maxd;
            exact += fx.px[j].x == fl.px[j].x && fx.px[j].y == fl.px[j].y;
            total++;
        }
    }
    NOTE("random model, %d trees per cascade: fixed vs float max %.4f px, integer points equal %d/%d", T, maxd,
         exact, total);
    CHECK(maxd < 0.02);
    CHECK(exact >= total * 99 / 100);
}

TEST(fixed_matches_float_on_random_model)
{
    random_model_case(32, "rand32.bin");
    random_model_case(29, "rand29.bin");
}

/* The leaf-sum kernel (SSE2 / NEON / C, whichever this build has) against an int64 sum, on random
 * rows, the int16 extremes and every shift 0..13 (lengths 136 and 13: the vector body and its tail). */
TEST(rows4_kernel_is_exact)
{
    static int16_t rows[4][136];
    int32_t acc[136];
    int64_t ref[136];
    int bad = 0;
    for (int trial = 0; trial < 200; trial++) {
        const int n = trial % 2 ? 136 : 13;
        uint8_t d[4];
        for (int k = 0; k < 4; k++) {
            d[k] = (uint8_t)((trial + 3 * k) % 14);
            for (int e = 0; e < n; e++)
                rows[k][e] = trial < 4 ? (int16_t)(trial % 2 ? -32768 : 32767) : (int16_t)(rnd() & 0xFFFF);
        }
        for (int e = 0; e < n; e++) {
            acc[e] = (int32_t)(rnd() & 0xFFFFF) - 0x80000;
            ref[e] = acc[e];
            for (int k = 0; k < 4; k++)
                ref[e] += (int64_t)rows[k][e] * ((int64_t)1 << d[k]); /* a multiply: a negative value shifted left is undefined */
        }
        const int16_t *const r[4] = { rows[0], rows[1], rows[2], rows[3] };
        lm_rows4(acc, r, d, n);
        for (int e = 0; e < n; e++)
            bad += acc[e] != ref[e];
    }
    NOTE("lm_rows4 (%s): %d mismatches", LM_ROWS4_NAME, bad);
    CHECK_EQ_INT(bad, 0);
}

/* Two threads fitting on one shared model give exactly the single-threaded results (no hidden
 * state in the model or the fit). */
struct mt_job { const struct lm_model *m; const uint8_t *img; struct lm_shape out[16]; };
static void *mt_run(void *arg)
{
    struct mt_job *j = arg;
    for (int r = 0; r < 20; r++)
        for (int f = 0; f < 16; f++) {
            struct lm_box box = { 10 + 7 * f, 5 + 3 * f, 10 + 7 * f + 60 + 4 * f, 5 + 3 * f + 60 + 4 * f };
            lm_fit_fixed(j->m, &(struct avb_grey){ j->img, 320, 240, 320 }, &box, &j->out[f]);
        }
    return NULL;
}

TEST(fit_is_thread_safe_on_shared_model)
{
    struct avb_arena a;
    struct lm_model *m;
    CHECK_EQ_INT(load_blob(syn_path("rand32.bin"), &a, &m), 0);     /* written by the random test */
    if (!m)
        return;
    static uint8_t img[240 * 320];
    for (size_t i = 0; i < sizeof img; i++)
        img[i] = (uint8_t)(i * 2654435761u >> 24);
    static struct mt_job single, t1, t2;
    single.m = t1.m = t2.m = m;
    single.img = t1.img = t2.img = img;
    mt_run(&single);
    pthread_t a1, a2;
    CHECK_EQ_INT(pthread_create(&a1, NULL, mt_run, &t1), 0);
    CHECK_EQ_INT(pthread_create(&a2, NULL, mt_run, &t2), 0);
    pthread_join(a1, NULL);
    pthread_join(a2, NULL);
    CHECK(memcmp(&single.out, &t1.out, sizeof single.out) == 0);
    CHECK(memcmp(&single.out, &t2.out, sizeof single.out) == 0);
    int moved = 0;                                /* the faces differ, so the check is not vacuous */
    for (int f = 1; f < 16; f++)
        moved += single.out[f].q8[0].x != single.out[0].q8[0].x;
    CHECK(moved >= 14);
}

static int write_bytes(const char *path, const uint8_t *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    size_t w = fwrite(b, 1, n, f);
    fclose(f);
    return w == n ? 0 : -1;
}

static void reseal_crc(uint8_t *b, size_t n)
{
    struct lm_blob_header h;
    memcpy(&h, b, sizeof h);
    h.crc32 = avb_crc32(0, b + LM_BLOB_CRC_FROM, n - LM_BLOB_CRC_FROM);
    memcpy(b, &h, sizeof h);
}

TEST(loader_rejects_bad_blobs)
{
    static struct syn s;
    syn_init(&s, 1, 2, 2, 4);
    CHECK_EQ_INT(lm_blob_write(syn_path("good.bin"), &s.src, 0, NULL), 0);
    FILE *f = fopen(syn_path("good.bin"), "rb");
    static uint8_t good[1 << 16], bad[1 << 16];
    size_t n = f ? fread(good, 1, sizeof good, f) : 0;
    if (f)
        fclose(f);
    CHECK(n > LM_BLOB_HEADER);
    struct avb_arena a;
    struct lm_model *m;
    CHECK_EQ_INT(load_blob(syn_path("good.bin"), &a, &m), 0);
    CHECK(m != NULL && !lm_model_has_float(m));
    size_t need = 0;
    CHECK_EQ_INT(lm_model_arena_bytes(syn_path("good.bin"), &need), 0);
    CHECK(need >= n);
    CHECK_EQ_INT(load_blob(syn_path("does-not-exist.bin"), &a, &m), -ENOENT);
    char p[512];                                  /* own copy: syn_path() reuses one buffer */
    snprintf(p, sizeof p, "%s", syn_path("bad.bin"));

    CHECK_EQ_INT(write_bytes(p, good, n - 1), 0);                          /* truncated */
    CHECK_EQ_INT(load_blob(p, &a, &m), -EBADMSG);
    CHECK(m == NULL);
    CHECK_EQ_INT(write_bytes(p, good, 100), 0);                            /* shorter than a header */
    CHECK_EQ_INT(load_blob(p, &a, &m), -EBADMSG);

    memcpy(bad, good, n); bad[n - 3] ^= 0x40;                              /* payload bit flip */
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -EBADMSG);

    memcpy(bad, good, n); bad[0] = 'X';                                    /* magic */
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -EBADMSG);

    memcpy(bad, good, n); bad[8] = 1;                                      /* version 1 (6-byte nodes) */
    reseal_crc(bad, n);
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -EPROTO);

    memcpy(bad, good, n); bad[8] = LM_BLOB_VERSION + 1;                    /* a later version */
    reseal_crc(bad, n);
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -EPROTO);

    struct lm_blob_header h;
    memcpy(bad, good, n); memcpy(&h, bad, sizeof h); h.points = 67; memcpy(bad, &h, sizeof h);
    reseal_crc(bad, n);
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -ERANGE);

    memcpy(bad, good, n); memcpy(&h, bad, sizeof h); h.pool = 5000; memcpy(bad, &h, sizeof h);
    reseal_crc(bad, n);
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -ERANGE);

    memcpy(bad, good, n); memcpy(&h, bad, sizeof h);                       /* node index i1 >= pool */
    bad[h.offset[LM_SEC_TREE]] = 4;
    reseal_crc(bad, n);
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -EBADMSG);

    memcpy(bad, good, n); memcpy(&h, bad, sizeof h);                       /* node index i2 >= pool */
    bad[h.offset[LM_SEC_TREE] + 1] |= 0x08;                                /* bit 11: i2 += 4 */
    reseal_crc(bad, n);
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -EBADMSG);

    memcpy(bad, good, n); memcpy(&h, bad, sizeof h);                       /* node bits in the shift-only word */
    bad[h.offset[LM_SEC_TREE] + 4 * 3] = 1;                                /* depth 2: word 3 is the last */
    reseal_crc(bad, n);
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -EBADMSG);

    memcpy(bad, good, n); memcpy(&h, bad, sizeof h);                       /* leaf shift breaks the int32 bound */
    bad[h.offset[LM_SEC_TREE] + 3] |= 0xF0;                                /* d = 15: 2 x 2^15 x 2^15 >= 2^31 */
    reseal_crc(bad, n);
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -EBADMSG);

    memcpy(bad, good, n); memcpy(&h, bad, sizeof h);                       /* anchor >= points */
    bad[h.offset[LM_SEC_ANCHOR]] = 68;
    reseal_crc(bad, n);
    CHECK_EQ_INT(write_bytes(p, bad, n), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -EBADMSG);

    static uint8_t small[4096];                                            /* arena too small */
    struct avb_arena sa;
    avb_arena_init(&sa, "small", small, sizeof small);
    CHECK_EQ_INT(lm_model_load(syn_path("good.bin"), &sa, &m), -ENOMEM);

    /* the integer similarity needs a spread-out mean shape within +-2 box units */
    float keep0 = s.mean[0];
    s.mean[0] = 3.0f;
    CHECK_EQ_INT(lm_blob_write(p, &s.src, 0, NULL), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -ERANGE);
    s.mean[0] = keep0;
    static float keep[2 * LM_POINTS];
    memcpy(keep, s.mean, sizeof keep);
    for (int i = 0; i < 2 * LM_POINTS; i++)
        s.mean[i] = 0.5f;                                                  /* all points collapsed */
    CHECK_EQ_INT(lm_blob_write(p, &s.src, 1, NULL), 0);
    CHECK_EQ_INT(load_blob(p, &a, &m), -EBADMSG);
    memcpy(s.mean, keep, sizeof keep);

    /* writer refuses what the loader could not handle */
    s.anchor[0] = 70;
    CHECK_EQ_INT(lm_blob_write(p, &s.src, 0, NULL), -ERANGE);
    s.anchor[0] = 0;
    s.delta[0] = 1.5f;
    CHECK_EQ_INT(lm_blob_write(p, &s.src, 0, NULL), -ERANGE);
}

TEST(fit_rejects_bad_arguments)
{
    static struct syn s;
    syn_init(&s, 1, 1, 1, 2);
    CHECK_EQ_INT(lm_blob_write(syn_path("args.bin"), &s.src, 0, NULL), 0);
    struct avb_arena a;
    struct lm_model *m;
    CHECK_EQ_INT(load_blob(syn_path("args.bin"), &a, &m), 0);
    static uint8_t img[64 * 64];
    struct lm_shape out;
    struct lm_box box = { 10, 10, 40, 40 }, inv = { 40, 10, 10, 40 };
    CHECK_EQ_INT(lm_fit_fixed(m, &(struct avb_grey){ img, 64, 64, 64 }, &box, &out), 0);
    CHECK_EQ_INT(lm_fit_fixed(m, &(struct avb_grey){ img, 64, 64, 63 }, &box, &out), -EINVAL);   /* stride < w */
    CHECK_EQ_INT(lm_fit_fixed(m, &(struct avb_grey){ img, 64, 64, 64 }, &inv, &out), -EINVAL);   /* right < left */
    CHECK_EQ_INT(lm_fit_fixed(m, &(struct avb_grey){ NULL, 64, 64, 64 }, &box, &out), -EINVAL);
    CHECK_EQ_INT(lm_fit_float(m, &(struct avb_grey){ img, 64, 64, 64 }, &box, &out), -ENOTSUP); /* compact blob */
}

TEST(real_blob_loads_fast)
{
    const char *path = lmt_blob_path();
    size_t need = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        SKIP("build/models/lm68.bin absent (make builds it from libdlib-data)");
    fclose(f);
    CHECK_EQ_INT(lm_model_arena_bytes(path, &need), 0);
    void *mem = malloc(need);
    if (!mem)
        SKIP("no memory for the blob");
    memset(mem, 0xA5, need);          /* pre-touched, as the appliance's locked arena is at init */
    struct avb_arena a;
    avb_arena_init(&a, "lm", mem, need);
    struct lm_model *m = NULL;
    uint64_t t0 = avb_now_ns();
    CHECK_EQ_INT(lm_model_load(path, &a, &m), 0);
    uint64_t t1 = avb_now_ns();
    avb_arena_seal(&a);
    if (m) {
        struct lm_model_info in;
        lm_model_info(m, &in);
        NOTE("lm68.bin: %zu bytes, crc 0x%08x, loaded in %.1f ms (arena %zu bytes)", in.bytes, in.crc32,
             (double)(t1 - t0) / 1e6, need);
        CHECK_EQ_INT(in.points, 68);
        CHECK_EQ_INT(in.cascades, 15);
        CHECK_EQ_INT(in.trees, 500);
        CHECK_EQ_INT(in.depth, 4);
        CHECK_EQ_INT(in.pool, 500);
        /* mean shape facts (docs/reference/dlib-model-format.md#what-the-real-file-holds): point 0 x = 0.029446, chin 8 y = 1.0697 */
        CHECK_NEAR(m->mean_q24[0] / 16777216.0, 0.029446, 1e-5);
        CHECK_NEAR(m->mean_q24[17] / 16777216.0, 1.069708, 1e-5);
        for (int c = 0; c < 15; c++)
            CHECK(m->acc_shift[c] >= 19 && m->acc_shift[c] <= 30);
        CHECK(m->acc_shift[0] - LM_LEAF_D(m->tree[0]) >= 19);             /* leaf 0's s_l */
        /* tree words decode to what the writer packed: node 0 of the first tree in range */
        CHECK(LM_NODE_I1(m->tree[0]) < 500 && LM_NODE_I2(m->tree[0]) < 500);
        CHECK(LM_NODE_THR(m->tree[0]) >= -256 && LM_NODE_THR(m->tree[0]) <= 256);
        /* a flat image: every feature equal, the fit stays near the mean shape inside the box */
        static uint8_t img[240 * 320];
        memset(img, 128, sizeof img);
        struct lm_box box = { 100, 60, 199, 159 };
        struct lm_shape out;
        CHECK_EQ_INT(lm_fit_fixed(m, &(struct avb_grey){ img, 320, 240, 320 }, &box, &out), 0);
        for (int j = 0; j < LM_POINTS; j++) {
            double u = (out.q8[j].x / 256.0 - 100) / 99, v = (out.q8[j].y / 256.0 - 60) / 99;
            CHECK_NEAR(u, m->mean_q24[2 * j] / 16777216.0, 0.25);
            CHECK_NEAR(v, m->mean_q24[2 * j + 1] / 16777216.0, 0.25);
        }
        CHECK_EQ_INT(lm_fit_float(m, &(struct avb_grey){ img, 320, 240, 320 }, &box, &out), -ENOTSUP);
    }
    free(mem);
}

/* Our dlib-format parser: truncation and corrupt fields fail with a message, and no blob is written. */
TEST(converter_rejects_bad_input)
{
    FILE *in = fopen(lmt_dat_path(), "rb");
    if (!in)
        SKIP("dlib model .dat absent (Debian libdlib-data)");
    static uint8_t head[65536];
    size_t n = fread(head, 1, sizeof head, in);
    fclose(in);
    CHECK_EQ_INT(n, sizeof head);
    CHECK_EQ_INT(head[0], 0x01);                 /* int control byte: 1 payload byte */
    CHECK_EQ_INT(head[1], 0x01);                 /* shape_predictor version 1 */
    static const struct { size_t off; uint8_t val; const char *what; } cases[] = {
        { 0, 0, "truncated after 64 KiB" }, { 1, 0x02, "version 2" }, { 0, 0x71, "control byte 0x71" },
        { 2, 0x05, "initial_shape rows not negative" },
    };
    for (size_t i = 0; i < AVB_COUNTOF(cases); i++) {
        static uint8_t buf[65536];
        memcpy(buf, head, sizeof buf);
        if (i)
            buf[cases[i].off] = cases[i].val;
        CHECK_EQ_INT(write_bytes(syn_path("bad.dat"), buf, sizeof buf), 0);
        remove(syn_path("bad-out.bin"));
        char cmd[1024];
        /* syn_path returns one static buffer: spell the three paths out */
        snprintf(cmd, sizeof cmd, "%s/lm_convert %s/bad.dat %s/bad-out.bin 2>%s/bad.err", LM_BUILD_DIR,
                 SYN_DIR, SYN_DIR, SYN_DIR);
        int rc = system(cmd);
        FILE *o = fopen(syn_path("bad-out.bin"), "rb");
        if (o)
            fclose(o);
        NOTE("%s: exit %d", cases[i].what, rc);
        CHECK(rc != 0 && rc != -1);
        CHECK(o == NULL);
        FILE *e = fopen(syn_path("bad.err"), "r");
        char msg[4096] = "";
        if (e) {
            size_t k = fread(msg, 1, sizeof msg - 1, e);
            msg[k] = 0;
            fclose(e);
        }
        CHECK(strstr(msg, "offset") != NULL && strstr(msg, "field") != NULL);
    }
}

int main(void)
{
    char cmd[400];
    snprintf(syn_dir, sizeof syn_dir, "%s/test-data/landmarks/syn.%d", LM_BUILD_DIR, (int)getpid());
    snprintf(cmd, sizeof cmd, "mkdir -p %s", syn_dir);
    if (system(cmd) != 0)
        return 1;
    RUN(crc32_check_value);
    RUN(one_split_chooses_leaf);
    RUN(similarity_moves_pool_points);
    RUN(fixed_matches_float_on_random_model);
    RUN(rows4_kernel_is_exact);
    RUN(fit_is_thread_safe_on_shared_model);
    RUN(loader_rejects_bad_blobs);
    RUN(fit_rejects_bad_arguments);
    RUN(real_blob_loads_fast);
    RUN(converter_rejects_bad_input);
    snprintf(cmd, sizeof cmd, "rm -rf %s", syn_dir);
    if (system(cmd) != 0)
        NOTE("could not remove %s", syn_dir);
    return test_summary();
}

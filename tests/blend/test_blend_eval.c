/* SPDX-License-Identifier: Apache-2.0 */
/* test_blend_eval.c — fixed-point v = v0 + sum w dv against the double reference; no allocation. */
#include <errno.h>
#include <stdint.h>
#include "blend/blend_eval.h"
#include "blend_fixture.h"

/* A 3-vertex, 2-target basis built by hand: the worked example of blend_eval.h. */
TEST(worked_example)
{
    struct blend_basis b = { 0 };
    static const int32_t v0[9] = { 10240, 0, -1024, 0, 0, 0, 1, 2, 3 };
    static const uint16_t tri[3] = { 0, 1, 2 };
    static const int16_t dv[18] = { 2048, -512, 0, 0, 0, 0, 1, 1, 1,      /* target 0 */
                                    32767, -32768, 0, 0, 0, 0, 0, 0, 0 }; /* target 1 */
    b.n_vertices = 3;
    b.n_targets = 2;
    b.n_triangles = 1;
    b.neutral_mm_q10 = v0;
    b.triangles = tri;
    b.dv_mm_q10 = dv;
    int32_t out[9], scr[9];
    int16_t w[2] = { 16384, 0 };   /* 0.5 */
    blend_eval_one(&b, w, out, scr);
    CHECK_EQ_INT(out[0], 11264);   /* 10 mm + 0.5 * 2 mm = 11 mm */
    CHECK_EQ_INT(out[1], -256);    /* 0.5 * -0.5 mm */
    CHECK_EQ_INT(out[2], -1024);
    CHECK_EQ_INT(out[6], 2);       /* 1 LSB + 0.5 * 1 LSB = 1.5 LSB, rounds half up to 2 */
    w[0] = 32767;
    w[1] = -32768;                 /* full negative weight on the extreme deltas: no overflow */
    blend_eval_one(&b, w, out, scr);
    double ref[9], wd[2] = { 32767 / 32768.0, -1.0 };
    blend_eval_ref(&b, wd, ref);
    for (int i = 0; i < 9; i++) CHECK_NEAR(out[i] / 1024.0, ref[i], 0.6 / 1024 + 1e-9);
    CHECK_EQ_INT(out[0], 10240 + 2048 - 32767);   /* 10 + 2 - 32 mm, to the LSB */
    CHECK_EQ_INT(out[1], -512 + 32768);
    CHECK_EQ_INT(blend_q15_from_double(0.5), 16384);
    CHECK_EQ_INT(blend_q15_from_double(1.0), 32767);
    CHECK_EQ_INT(blend_q15_from_double(-1.0), -32768);
    CHECK_EQ_INT(blend_q15_from_double(2.0), 32767);
    CHECK_EQ_INT(blend_q15_from_double(NAN), 0);
}

/* 4 faces with random weights in [-1, 1] on every target against the double reference. */
TEST(fixed_within_001mm_of_double)
{
    NEED_FIXTURE();
    static uint8_t mem[1 << 20];
    struct avb_arena a;
    struct blend_eval e;
    avb_arena_init(&a, "eval", mem, sizeof mem);
    CHECK_EQ_INT(blend_eval_init(&e, &a, &fix_basis, BLEND_MAX_FACES), 0);
    avb_arena_seal(&a);
    size_t used = a.used;
    static double wd[BLEND_MAX_FACES][BLEND_MAX_TARGETS], ref[BG_NV * 3];
    unsigned s = 777;
    double worst = 0, moved = 0;
    for (int round = 0; round < 20; round++) {
        for (int f = 0; f < BLEND_MAX_FACES; f++)
            for (int t = 0; t < fix_basis.n_targets; t++) {
                s = s * 1664525u + 1013904223u;
                double x = ((s >> 8) & 0xffff) / 32768.0 - 1.0;
                if (round % 2) x = x < 0 ? 0 : x;            /* odd rounds: realistic 0..1 weights */
                if (round == 0) x = 1.0;                     /* all targets at full weight */
                blend_eval_weights(&e, f)[t] = blend_q15_from_double(x);
                wd[f][t] = blend_eval_weights(&e, f)[t] / 32768.0;
            }
        CHECK_EQ_INT(blend_eval_faces(&e, BLEND_MAX_FACES), 0);
        for (int f = 0; f < BLEND_MAX_FACES; f++) {
            blend_eval_ref(&fix_basis, wd[f], ref);
            const int32_t *v = blend_eval_mesh(&e, f);
            for (int i = 0; i < BG_NV * 3; i++) {
                worst = fmax(worst, fabs(v[i] / 1024.0 - ref[i]));
                moved = fmax(moved, fabs(ref[i] - fix_basis.neutral_mm_q10[i] / 1024.0));
            }
        }
    }
    NOTE("max |fixed - double| = %.5f mm over 20 x 4 faces (largest motion %.1f mm)", worst, moved);
    CHECK(worst <= 0.01);
    CHECK(moved > 10);
    CHECK_EQ_INT(a.used, used);   /* evaluation allocated nothing */
    CHECK_EQ_INT(blend_eval_faces(&e, 5), -EINVAL);
    CHECK(avb_arena_alloc(&a, 16, 8, "after seal") == NULL);
}

TEST(faces_are_independent)
{
    NEED_FIXTURE();
    static uint8_t mem[1 << 20];
    struct avb_arena a;
    struct blend_eval e;
    avb_arena_init(&a, "eval", mem, sizeof mem);
    CHECK_EQ_INT(blend_eval_init(&e, &a, &fix_basis, 2), 0);
    int t26 = blend_basis_find(&fix_basis, "AU26");
    blend_eval_weights(&e, 0)[t26] = 32767;
    CHECK_EQ_INT(blend_eval_faces(&e, 2), 0);
    CHECK(blend_eval_mesh(&e, 0)[152 * 3 + 1] < fix_basis.neutral_mm_q10[152 * 3 + 1] - 10 * 1024);
    CHECK_EQ_INT(blend_eval_mesh(&e, 1)[152 * 3 + 1], fix_basis.neutral_mm_q10[152 * 3 + 1]);
    CHECK_EQ_INT(blend_eval_init(&e, &a, &fix_basis, 0), -EINVAL);
    CHECK_EQ_INT(blend_eval_init(&e, &a, &fix_basis, 5), -EINVAL);
}

/* The AU engine's plug: its own output order mapped once, then written per frame. */
TEST(producer_maps)
{
    NEED_FIXTURE();
    static uint8_t mem[1 << 20];
    struct avb_arena a;
    struct blend_eval e;
    struct blend_map m, mn;
    avb_arena_init(&a, "eval", mem, sizeof mem);
    CHECK_EQ_INT(blend_eval_init(&e, &a, &fix_basis, 2), 0);
    static const char *const aus[4] = { "AU26", "AU12", "AU99", "AU45" };   /* AU99: not in the basis */
    CHECK_EQ_INT(blend_map_names(&m, &fix_basis, aus, 4), 3);
    CHECK_EQ_INT(m.row[2], -1);
    int16_t w[4] = { 32767, 16384, 12345, 0 };
    blend_eval_weights(&e, 1)[0] = 999;                 /* stale value: cleared by set */
    blend_eval_set(&e, 1, &m, w);
    const int16_t *row = blend_eval_weights(&e, 1);
    int nz = 0;
    for (int t = 0; t < fix_basis.n_targets; t++) nz += row[t] != 0;
    CHECK_EQ_INT(nz, 2);
    CHECK_EQ_INT(row[blend_basis_find(&fix_basis, "AU26")], 32767);
    CHECK_EQ_INT(row[blend_basis_find(&fix_basis, "AU12")], 16384);
    static const char *const names[2] = { "jawOpen", "tongueOut" };
    CHECK_EQ_INT(blend_map_names(&mn, &fix_basis, names, 2), 1);
    blend_eval_set(&e, 0, &mn, w);
    CHECK_EQ_INT(blend_eval_weights(&e, 0)[blend_basis_find(&fix_basis, "jawOpen")], 32767);
    CHECK_EQ_INT(blend_eval_faces(&e, 2), 0);
    /* AU26 is defined as jawOpen (same control moves and radius): both faces get the same chin */
    CHECK_EQ_INT(blend_eval_mesh(&e, 0)[152 * 3 + 1], blend_eval_mesh(&e, 1)[152 * 3 + 1]);
    CHECK(blend_eval_mesh(&e, 0)[152 * 3 + 1] < fix_basis.neutral_mm_q10[152 * 3 + 1] - 11 * 1024);
}

int main(void)
{
    RUN(worked_example);
    RUN(fixed_within_001mm_of_double);
    RUN(faces_are_independent);
    RUN(producer_maps);
    return test_summary();
}

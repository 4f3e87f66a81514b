/* SPDX-License-Identifier: Apache-2.0 */
/* bench_blend.c — prints (never asserts) evaluation time for 4 faces x all targets (goal <= 0.2 ms),
 * with the double reference as the peer measured in the same run, and basis generation time (goal
 * <= 5 s) with the mesh decode beside it. */
#include <stdio.h>
#include "blend/blend_eval.h"
#include "blend_fixture.h"
#include "core/clock.h"

int main(void)
{
    if (fix_load() != 1) {
        printf("bench_blend: build/npm absent or generation failed; nothing measured\n");
        return 0;
    }
    static struct bg_mesh m;
    static struct bg_result r;
    uint64_t t0 = avb_now_ns();
    for (int i = 0; i < 3; i++) bg_mesh_load_npm(FIX_NPM, &m);
    uint64_t t1 = avb_now_ns();
    for (int i = 0; i < 3; i++) bg_generate(&m, &r);
    uint64_t t2 = avb_now_ns();
    printf("basis generation: %.1f ms for %d targets (%.2f ms per AOI Laplacian solve); mesh decode from npm %.1f ms\n",
           (double)(t2 - t1) / 3e6, r.nt, (double)(t2 - t1) / 3e6 / r.nt, (double)(t1 - t0) / 3e6);

    static uint8_t mem[1 << 20];
    struct avb_arena a;
    struct blend_eval e;
    avb_arena_init(&a, "bench", mem, sizeof mem);
    blend_eval_init(&e, &a, &fix_basis, BLEND_MAX_FACES);
    for (int f = 0; f < BLEND_MAX_FACES; f++)
        for (int t = 0; t < fix_basis.n_targets; t++) blend_eval_weights(&e, f)[t] = (int16_t)(1000 + 300 * t + 7 * f);
    const int iters = 2000;
    uint64_t s0 = avb_now_ns();
    for (int i = 0; i < iters; i++) blend_eval_faces(&e, BLEND_MAX_FACES);
    uint64_t s1 = avb_now_ns();
    static double wd[BLEND_MAX_TARGETS], out[BG_NV * 3];
    for (int t = 0; t < fix_basis.n_targets; t++) wd[t] = (1000 + 300 * t) / 32768.0;
    const int riters = 200;
    uint64_t s2 = avb_now_ns();
    for (int i = 0; i < riters; i++)
        for (int f = 0; f < BLEND_MAX_FACES; f++) blend_eval_ref(&fix_basis, wd, out);
    uint64_t s3 = avb_now_ns();
    /* a realistic frame: 6 active targets per face */
    for (int f = 0; f < BLEND_MAX_FACES; f++)
        for (int t = 0; t < fix_basis.n_targets; t++) blend_eval_weights(&e, f)[t] = (int16_t)(t % 10 == f ? 20000 : 0);
    uint64_t s4 = avb_now_ns();
    for (int i = 0; i < iters; i++) blend_eval_faces(&e, BLEND_MAX_FACES);
    uint64_t s5 = avb_now_ns();
    printf("evaluation, 4 faces x %d targets x %d vertices: fixed point %.4f ms/frame; double reference (peer) %.4f ms/frame; "
           "fixed point with 6 active targets per face %.4f ms/frame (checksum %d)\n",
           fix_basis.n_targets, fix_basis.n_vertices, (double)(s1 - s0) / iters / 1e6, (double)(s3 - s2) / riters / 1e6,
           (double)(s5 - s4) / iters / 1e6, (int)(blend_eval_mesh(&e, 3)[100] + out[7]));
    return 0;
}

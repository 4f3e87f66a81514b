/* SPDX-License-Identifier: Apache-2.0 */
/* test_basisgen.c — mesh decoding from npm, the AOI Laplacian, the targets, blob and .glb writers. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include "basisgen/bg_glb.h"
#include "basisgen/bg_lap.h"
#include "blend/blend_eval.h"
#include "blend_fixture.h"
#include "core/bytes.h"

/* Bound for vertices outside every area of influence (delta = 1): stated in docs/blendshapes.md. */
#define OUTSIDE_BOUND_MM 0.5     /* measured 0.40 mm (browInnerUp: forehead past r = 30 mm) */
#define OUTSIDE_BOUND_REL 0.08   /* and 8% of the target's largest control move (measured 7.5%, cheekSquint) */

TEST(decode_counts)
{
    NEED_FIXTURE();
    CHECK_EQ_INT(fix_mesh.nv, 468);
    CHECK_EQ_INT(fix_mesh.ntri, 852);
    CHECK_EQ_INT(fix_mesh.ntri_closed, 898);
    /* the canonical face mesh as published: bounding box x +/-7.74, y -9.40..8.26, z -2.44..7.59 cm */
    double mn[3] = { 1e9, 1e9, 1e9 }, mx[3] = { -1e9, -1e9, -1e9 };
    for (int i = 0; i < 468; i++)
        for (int k = 0; k < 3; k++) { mn[k] = fmin(mn[k], fix_mesh.v[i][k]); mx[k] = fmax(mx[k], fix_mesh.v[i][k]); }
    CHECK_NEAR(mx[0], 77.4, 0.1);
    CHECK_NEAR(mn[0], -77.4, 0.1);
    CHECK_NEAR(mn[1], -94.0, 0.1);
    CHECK_NEAR(mx[1], 82.6, 0.1);
    CHECK_NEAR(mn[2], -24.4, 0.1);
    CHECK_NEAR(mx[2], 75.9, 0.1);
    CHECK_EQ_INT(fix_mesh.lm[0], 127);    /* VTX68 starts 127, 234, ...; chin 152; last 178 */
    CHECK_EQ_INT(fix_mesh.lm[8], 152);
    CHECK_EQ_INT(fix_mesh.lm[67], 178);
}

/* Our decode against the independently decoded copies in ../shared/data/mesh. */
TEST(decode_matches_shared_copy)
{
    NEED_FIXTURE();
    const char *d = test_shared_data();
    if (!d) SKIP("../shared/data absent");
    char p[4200];
    snprintf(p, sizeof p, "%s/mesh/mediapipe_tesselation_canonical_verts.obj", d);
    FILE *f = fopen(p, "r");
    if (!f) SKIP("shared mesh copy absent");
    char line[256];
    int nv = 0, nf = 0, bad_v = 0, missing_f = 0;
    while (fgets(line, sizeof line, f)) {
        double x, y, z;
        int a, b, c;
        if (sscanf(line, "v %lf %lf %lf", &x, &y, &z) == 3) {
            if (nv < 468 && (fabs(x * 10 - fix_mesh.v[nv][0]) > 1e-4 || fabs(y * 10 - fix_mesh.v[nv][1]) > 1e-4 ||
                             fabs(z * 10 - fix_mesh.v[nv][2]) > 1e-4))
                bad_v++;
            nv++;
        } else if (sscanf(line, "f %d %d %d", &a, &b, &c) == 3) {
            int found = 0;   /* same triangle as a vertex set, in any order */
            for (int t = 0; t < fix_mesh.ntri && !found; t++) {
                const int *q = fix_mesh.tri[t];
                int s = (q[0] == a - 1 || q[1] == a - 1 || q[2] == a - 1) + (q[0] == b - 1 || q[1] == b - 1 || q[2] == b - 1) +
                        (q[0] == c - 1 || q[1] == c - 1 || q[2] == c - 1);
                found = s == 3;
            }
            missing_f += !found;
            nf++;
        }
    }
    fclose(f);
    CHECK_EQ_INT(nv, 468);
    CHECK_EQ_INT(nf, 852);
    CHECK_EQ_INT(bad_v, 0);
    CHECK_EQ_INT(missing_f, 0);
    snprintf(p, sizeof p, "%s/mesh/vtx68_to_mediapipe468.txt", d);
    f = fopen(p, "r");
    CHECK(f != NULL);
    int k, v, n = 0, bad = 0;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "%d %d", &k, &v) == 2 && k >= 0 && k < 68) { bad += fix_mesh.lm[k] != v; n++; }
    if (f) fclose(f);
    CHECK_EQ_INT(n, 68);
    CHECK_EQ_INT(bad, 0);
}

TEST(cholesky_solves_spd)
{
    enum { N = 40 };
    static double a[N * N], g[N * N], x[N * 2], b[N * 2];
    unsigned s = 12345;
    for (int i = 0; i < N; i++)
        for (int j = 0; j <= i; j++) {
            s = s * 1103515245u + 12345u;
            double r = ((s >> 8) & 0xffff) / 65536.0 - 0.5;
            a[i * N + j] = a[j * N + i] = r + (i == j ? N : 0);   /* diagonally dominant: SPD */
        }
    for (int i = 0; i < N * 2; i++) x[i] = sin(i * 0.7);
    for (int i = 0; i < N; i++)
        for (int k = 0; k < 2; k++) {
            b[i * 2 + k] = 0;
            for (int j = 0; j < N; j++) b[i * 2 + k] += a[i * N + j] * x[j * 2 + k];
        }
    for (int i = 0; i < N * N; i++) g[i] = a[i];
    CHECK_EQ_INT(bg_cholesky(g, N), 0);
    bg_cholesky_solve(g, N, b, 2);
    for (int i = 0; i < N * 2; i++) CHECK_NEAR(b[i], x[i], 1e-10);
    g[0] = -1;   /* not positive definite */
    CHECK_EQ_INT(bg_cholesky(g, N), -EDOM);
}

TEST(zero_displacement_is_neutral)
{
    NEED_FIXTURE();
    static struct bg_lap L;
    static double d[BG_NLM][3], u[BG_NV][3];
    CHECK_EQ_INT(bg_lap_init(&L, &fix_mesh), 0);
    for (int i = 0; i < BG_NV; i++) u[i][0] = u[i][1] = u[i][2] = 99;
    CHECK_EQ_INT(bg_lap_solve(&L, fix_mesh.lm, BG_NLM, (const double (*)[3])d, 20, u, NULL), 0);
    int nonzero = 0;
    for (int i = 0; i < BG_NV; i++) nonzero += u[i][0] != 0 || u[i][1] != 0 || u[i][2] != 0;
    CHECK_EQ_INT(nonzero, 0);
    /* and through the whole pipeline: weight 0 everywhere gives the neutral bit for bit */
    int16_t w[BLEND_MAX_TARGETS] = { 0 };
    static int32_t out[BG_NV * 3], scratch[BG_NV * 3];
    blend_eval_one(&fix_basis, w, out, scratch);
    int diff = 0;
    for (int i = 0; i < BG_NV * 3; i++) diff += out[i] != fix_basis.neutral_mm_q10[i];
    CHECK_EQ_INT(diff, 0);
    bg_lap_free(&L);
}

TEST(constraints_reached_and_outside_bounded)
{
    NEED_FIXTURE();
    double worst_c = 0, worst_out = 0, worst_rel = 0;
    int moved_targets = 0;
    for (int t = 0; t < fix_res->nt; t++) {
        const struct bg_target *tg = &fix_res->t[t];
        double dmax = 0;
        for (int k = 0; k < BG_NLM; k++) {
            const double *u = fix_res->u[t][fix_mesh.lm[k]];
            for (int c = 0; c < 3; c++) worst_c = fmax(worst_c, fabs(u[c] - tg->d[k][c]));
            dmax = fmax(dmax, sqrt(tg->d[k][0] * tg->d[k][0] + tg->d[k][1] * tg->d[k][1] + tg->d[k][2] * tg->d[k][2]));
        }
        if (dmax > 0) moved_targets++;
        for (int i = 0; i < BG_NV; i++) {
            if (fix_res->delta[t][i] < 1.0) continue;   /* inside the area of influence */
            const double *u = fix_res->u[t][i];
            double m = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
            worst_out = fmax(worst_out, m);
            worst_rel = fmax(worst_rel, m / dmax);
        }
    }
    NOTE("constraint error %.3g mm, outside-AOI motion max %.4f mm (%.2f%% of the largest control move)", worst_c,
         worst_out, 100 * worst_rel);
    CHECK_EQ_INT(moved_targets, fix_res->nt);
    CHECK(worst_c <= 1e-6);
    CHECK(worst_out <= OUTSIDE_BOUND_MM);
    CHECK(worst_rel <= OUTSIDE_BOUND_REL);
}

/* u(mirror(i)) = M u(i), M = diag(-1, 1, 1), for bilateral targets; and L <-> R pairs mirror. */
TEST(bilateral_targets_mirror_symmetric)
{
    NEED_FIXTURE();
    double worst = 0, biggest = 0;
    int pairs = 0, bilateral = 0;
    for (int t = 0; t < fix_res->nt; t++) {
        int m = fix_res->t[t].mirror_of;
        CHECK(m >= 0 && m < fix_res->nt);
        if (m < 0) continue;
        if (m == t) bilateral++;
        else pairs++;
        for (int i = 0; i < BG_NV; i++) {
            const double *a = fix_res->u[t][i], *b = fix_res->u[m][fix_mesh.mirror[i]];
            worst = fmax(worst, fmax(fabs(a[0] + b[0]), fmax(fabs(a[1] - b[1]), fabs(a[2] - b[2]))));
            biggest = fmax(biggest, fabs(a[1]));
        }
    }
    NOTE("%d bilateral targets, %d L/R targets, asymmetry max %.3g mm (largest motion %.1f mm)", bilateral, pairs, worst, biggest);
    CHECK(bilateral >= 17);
    CHECK(pairs >= 30);
    CHECK(worst <= 1e-9);
    CHECK(biggest > 5);   /* the check compares real motion (jaw drop), not zeros */
}

/* FACS sense of the main units, on the control points (subject's left = +x). */
TEST(targets_move_the_right_way)
{
    NEED_FIXTURE();
    int au12 = blend_basis_find(&fix_basis, "AU12"), au26 = blend_basis_find(&fix_basis, "AU26");
    int au1 = blend_basis_find(&fix_basis, "AU1"), au45 = blend_basis_find(&fix_basis, "AU45");
    int smileL = blend_basis_find(&fix_basis, "mouthSmileLeft");
    CHECK(au12 >= 0 && au26 >= 0 && au1 >= 0 && au45 >= 0 && smileL >= 0);
    if (au12 < 0 || au26 < 0 || au1 < 0 || au45 < 0 || smileL < 0) return;
    const int *lm = fix_mesh.lm;
    CHECK(fix_res->u[au12][lm[54]][0] > 4 && fix_res->u[au12][lm[54]][1] > 4);   /* left corner out and up */
    CHECK(fix_res->u[au12][lm[48]][0] < -4 && fix_res->u[au12][lm[48]][1] > 4);  /* right corner mirrored */
    CHECK(fix_res->u[au26][lm[8]][1] < -10);                                       /* chin drops */
    CHECK(fabs(fix_res->u[au26][lm[51]][1]) < 1e-12);                              /* upper lip pinned */
    CHECK(fix_res->u[au1][lm[21]][1] > 5 && fix_res->u[au1][lm[17]][1] == 0);      /* inner brow up, outer not */
    double gap0 = fix_mesh.v[lm[37]][1] - fix_mesh.v[lm[41]][1];
    double gap1 = gap0 + fix_res->u[au45][lm[37]][1] - fix_res->u[au45][lm[41]][1];
    CHECK(gap0 > 3 && gap1 < 0.1 * gap0);                                          /* the lids close */
    CHECK(fix_res->u[smileL][lm[48]][0] == 0 && fix_res->u[smileL][lm[54]][0] > 4); /* unilateral */
    /* a free vertex between the lip corner and the cheek follows the corner (interpolation) */
    double m = 0;
    for (int i = 0; i < BG_NV; i++)
        if (fix_res->delta[au12][i] > 0 && fix_res->delta[au12][i] < 0.3) m = fmax(m, fix_res->u[au12][i][1]);
    CHECK(m > 1.0);
}

TEST(quantised_basis_close_to_double)
{
    NEED_FIXTURE();
    /* every target alone at full weight, and all AU targets at once */
    double worst = 0;
    static double w[BLEND_MAX_TARGETS];
    static int32_t out[BG_NV * 3], scratch[BG_NV * 3];
    int16_t wq[BLEND_MAX_TARGETS];
    for (int t = -1; t < fix_res->nt; t++) {
        for (int k = 0; k < fix_res->nt; k++) {
            w[k] = t >= 0 ? (k == t) : (fix_res->t[k].set == BLEND_SET_AU ? 0.8 : 0);
            wq[k] = blend_q15_from_double(w[k]);
        }
        blend_eval_one(&fix_basis, wq, out, scratch);
        for (int i = 0; i < BG_NV; i++)
            for (int c = 0; c < 3; c++) {
                double r = fix_mesh.v[i][c];
                for (int k = 0; k < fix_res->nt; k++) r += w[k] * fix_res->u[k][i][c];
                worst = fmax(worst, fabs(out[i * 3 + c] / 1024.0 - r));
            }
    }
    NOTE("fixed point vs unquantised double basis: max %.4f mm", worst);
    CHECK(worst <= 0.01);
}


struct membuf { uint8_t *p; size_t len, cap; };
static int mem_write(void *ctx, const void *d, size_t n)
{
    struct membuf *m = ctx;
    if (m->len + n > m->cap) return -ENOSPC;
    memcpy(m->p + m->len, d, n);
    m->len += n;
    return 0;
}

TEST(glb_layout)
{
    NEED_FIXTURE();
    static uint8_t buf[1 << 20];
    struct membuf m = { buf, 0, sizeof buf };
    CHECK_EQ_INT(bg_glb_write(&fix_basis, mem_write, &m), 0);
    CHECK_EQ_INT(avb_le32(buf), 0x46546C67);          /* "glTF" */
    CHECK_EQ_INT(avb_le32(buf + 4), 2);
    CHECK_EQ_INT(avb_le32(buf + 8), m.len);
    uint32_t jl = avb_le32(buf + 12);
    CHECK_EQ_INT(avb_le32(buf + 16), 0x4E4F534A);     /* "JSON" */
    CHECK_EQ_INT(jl % 4, 0);
    CHECK_EQ_INT(avb_le32(buf + 20 + jl + 4), 0x004E4942);
    uint32_t bl = avb_le32(buf + 20 + jl);
    CHECK_EQ_INT(bl % 4, 0);
    CHECK_EQ_INT(20 + jl + 8 + bl, m.len);
    /* BIN = positions + normals + padded indices + one delta block per target */
    CHECK_EQ_INT(bl, 468 * 12 * 2 + ((852 * 6 + 3) & ~3u) + fix_basis.n_targets * 468 * 12);
    char *js = malloc(jl + 1);
    memcpy(js, buf + 20, jl);
    js[jl] = 0;
    char *tn = strstr(js, "\"targetNames\":[");
    CHECK(tn != NULL);
    int ok = tn != NULL;
    for (int t = 0; t < fix_basis.n_targets && ok; t++) {
        char want[64];
        snprintf(want, sizeof want, "%s\"%s\"", t ? "," : "", fix_basis.names[t]);
        if (strncmp(tn + 15, want, strlen(want))) { ok = 0; NOTE("targetNames[%d] != %s", t, fix_basis.names[t]); }
        tn += strlen(want);
    }
    CHECK(ok);
    CHECK(strstr(js, "\"version\":\"2.0\"") != NULL);
    free(js);
    /* a delta in the BIN chunk equals the blob delta in metres */
    const float *d0 = (const float *)(buf + 20 + jl + 8 + 468 * 24 + ((852 * 6 + 3) & ~3u));
    int t26 = blend_basis_find(&fix_basis, "AU26");
    CHECK_NEAR(d0[t26 * 468 * 3 + 152 * 3 + 1], fix_basis.dv_mm_q10[t26 * 468 * 3 + 152 * 3 + 1] / 1024.0 / 1000.0, 1e-9);
}

int main(void)
{
    RUN(decode_counts);
    RUN(decode_matches_shared_copy);
    RUN(cholesky_solves_spd);
    RUN(zero_displacement_is_neutral);
    RUN(constraints_reached_and_outside_bounded);
    RUN(bilateral_targets_mirror_symmetric);
    RUN(targets_move_the_right_way);
    RUN(quantised_basis_close_to_double);
    RUN(glb_layout);
    return test_summary();
}

/* SPDX-License-Identifier: Apache-2.0 */
/* lm_leaf_study — how compressible the leaves of the converted model are, measured against dlib
 * (build/bench/lm_leaf_study, after make; needs lm68_ref.bin and ../shared/data; prints figures only).
 *  1. Per cascade: the energy (sum of squares) of its T x L leaf vectors captured by the best k
 *     shape-delta basis vectors (eigenvectors of the 136 x 136 second-moment matrix, in double,
 *     cyclic Jacobi), k = 8 .. 64: does a level's leaf set lie in a low-dimensional subspace?
 *  2. The float path with every leaf replaced by its projection on the level's top-k basis (exact
 *     coefficients, i.e. the best case of a "k coefficients per leaf" format) against dlib's
 *     points on the 48 test faces: mean / max px and the NME against the LFPW labels.
 *  3. The same with each leaf rounded to b bits of its own maximum (b = 8 .. 14), and with the
 *     k = 16 / 32 projection plus the residual rounded to 6 .. 8 bits.
 * The requirement for a product format is mean <= 0.1 px against dlib, NME within 0.05%. */
#include "lm_testdata.h"
#include "landmarks/lm_internal.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define D (2 * LM_POINTS)

static double A[D * D], V[D * D];

/* Eigen-decomposition of the symmetric a (destroyed: its diagonal ends as the eigenvalues), v = the
 * eigenvectors in columns. */
static void jacobi(double *a, double *v, int n)
{
    for (int i = 0; i < n * n; i++)
        v[i] = (i % (n + 1)) == 0;
    for (int sweep = 0; sweep < 60; sweep++) {
        double off = 0;
        for (int p = 0; p < n; p++)
            for (int q = p + 1; q < n; q++)
                off += a[p * n + q] * a[p * n + q];
        if (off < 1e-30)
            break;
        for (int p = 0; p < n; p++)
            for (int q = p + 1; q < n; q++) {
                const double apq = a[p * n + q];
                if (fabs(apq) < 1e-300)
                    continue;
                const double th = (a[q * n + q] - a[p * n + p]) / (2 * apq);
                const double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
                const double c = 1 / sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < n; k++) {
                    const double x = a[k * n + p], y = a[k * n + q];
                    a[k * n + p] = c * x - s * y;
                    a[k * n + q] = s * x + c * y;
                }
                for (int k = 0; k < n; k++) {
                    const double x = a[p * n + k], y = a[q * n + k];
                    a[p * n + k] = c * x - s * y;
                    a[q * n + k] = s * x + c * y;
                }
                for (int k = 0; k < n; k++) {
                    const double x = v[k * n + p], y = v[k * n + q];
                    v[k * n + p] = c * x - s * y;
                    v[k * n + q] = s * x + c * y;
                }
            }
    }
}

static struct lmt_set set;
static double basis[LM_MAX_CASCADES][D * D];   /* [c][k][i]: basis vector k, by falling energy */

/* Leaves of the model replaced: projection on k basis vectors (k = 0: none), then the residual
 * rounded to `bits` of its own maximum (0: kept exact). */
static void rewrite(struct lm_model *m, const float *orig, int k, int bits)
{
    const size_t nl = (size_t)m->trees * m->leaves;
    float *lf = (float *)m->leaf_f;
    for (int c = 0; c < m->cascades; c++)
        for (size_t l = 0; l < nl; l++) {
            const float *o = orig + (c * nl + l) * D;
            double rec[D], co[D], mx = 0;
            for (int j = 0; j < k; j++) {
                co[j] = 0;
                for (int i = 0; i < D; i++)
                    co[j] += basis[c][j * D + i] * o[i];
            }
            for (int i = 0; i < D; i++) {
                rec[i] = 0;
                for (int j = 0; j < k; j++)
                    rec[i] += co[j] * basis[c][j * D + i];
                mx = fmax(mx, fabs(o[i] - rec[i]));
            }
            const double step = bits && mx > 0 ? mx / ((1 << (bits - 1)) - 1) : 0;
            for (int i = 0; i < D; i++)
                lf[(c * nl + l) * D + i] = (float)(step > 0 ? rec[i] + rint((o[i] - rec[i]) / step) * step
                                                            : bits ? rec[i] : (k ? rec[i] : o[i]));
        }
}

static void against_dlib(const struct lm_model *m, const char *what)
{
    double sum = 0, mx = 0, nd = 0, nf = 0;
    int n = 0, nt = 0;
    for (int i = 0; i < set.n; i++) {
        const struct lmt_image *im = &set.img[set.c[i].img];
        struct lm_shape o;
        lm_fit_float(m, &(struct avb_grey){ im->pix, im->w, im->h, im->w }, &set.c[i].box, &o);
        double pd[LM_POINTS][2], pf[LM_POINTS][2];
        for (int j = 0; j < LM_POINTS; j++) {
            const double d = hypot(o.px[j].x - set.c[i].dlib[j][0], o.px[j].y - set.c[i].dlib[j][1]);
            sum += d;
            mx = d > mx ? d : mx;
            n++;
            pd[j][0] = set.c[i].dlib[j][0];
            pd[j][1] = set.c[i].dlib[j][1];
            pf[j][0] = o.px[j].x;
            pf[j][1] = o.px[j].y;
        }
        if (set.c[i].has_truth) {
            nd += lmt_nme(pd, set.c[i].truth);
            nf += lmt_nme(pf, set.c[i].truth);
            nt++;
        }
    }
    printf("  %-34s vs dlib mean %.4f px, max %.2f px; NME %.3f%% (dlib %.3f%%, %+.3f%%)\n", what, sum / n, mx,
           100 * nf / nt, 100 * nd / nt, 100 * (nf - nd) / nt);
}

int main(void)
{
    const char *path = lmt_ref_path();
    size_t need;
    struct avb_arena a;
    struct lm_model *m;
    void *mem;
    if (lm_model_arena_bytes(path, &need) != 0 || !(mem = malloc(need)))
        return 1;
    avb_arena_init(&a, "study", mem, need);
    if (lm_model_load(path, &a, &m) != 0 || !lm_model_has_float(m)) {
        printf("lm_leaf_study: %s missing or without the float section: run make\n", path);
        return 1;
    }
    const size_t nl = (size_t)m->trees * m->leaves, all = (size_t)m->cascades * nl * D;
    float *orig = malloc(sizeof(float) * all);
    if (!orig)
        return 1;
    memcpy(orig, m->leaf_f, sizeof(float) * all);
    printf("leaf energy captured by the best k basis vectors of each cascade (%zu leaves of %d values):\n", nl, D);
    for (int c = 0; c < m->cascades; c++) {
        memset(A, 0, sizeof A);
        for (size_t l = 0; l < nl; l++) {
            const float *v = orig + (c * nl + l) * D;
            for (int i = 0; i < D; i++)
                for (int j = 0; j < D; j++)
                    A[i * D + j] += (double)v[i] * v[j];
        }
        double tr = 0;
        for (int i = 0; i < D; i++)
            tr += A[i * D + i];
        jacobi(A, V, D);
        int idx[D];
        for (int i = 0; i < D; i++)
            idx[i] = i;
        for (int i = 0; i < D; i++)
            for (int j = i + 1; j < D; j++)
                if (A[idx[j] * D + idx[j]] > A[idx[i] * D + idx[i]]) {
                    int t = idx[i];
                    idx[i] = idx[j];
                    idx[j] = t;
                }
        printf("  cascade %2d:", c);
        double e = 0;
        for (int k = 0; k < D; k++) {
            for (int i = 0; i < D; i++)
                basis[c][k * D + i] = V[i * D + idx[k]];
            e += A[idx[k] * D + idx[k]];
            if (k + 1 == 8 || k + 1 == 16 || k + 1 == 24 || k + 1 == 32 || k + 1 == 48 || k + 1 == 64)
                printf(" k=%d %.4f", k + 1, e / tr);
        }
        printf("\n");
    }
    if (lmt_load(&set, getenv("AVATARBOX_SHARED_DATA") ? getenv("AVATARBOX_SHARED_DATA") : "../shared/data", m, 0)) {
        printf("lm_leaf_study: face set skipped: %s\n", set.why);
        return 0;
    }
    printf("float path with rewritten leaves, %d faces:\n", set.n);
    char what[64];
    static const int ks[] = { 16, 24, 32, 48, 64 };
    for (int i = 0; i < 5; i++) {
        rewrite(m, orig, ks[i], 0);
        snprintf(what, sizeof what, "projection on k = %d", ks[i]);
        against_dlib(m, what);
    }
    for (int b = 8; b <= 14; b++) {
        rewrite(m, orig, 0, b);
        snprintf(what, sizeof what, "each leaf rounded to %d bits", b);
        against_dlib(m, what);
    }
    for (int k = 16; k <= 32; k += 16)
        for (int b = 6; b <= 8; b++) {
            rewrite(m, orig, k, b);
            snprintf(what, sizeof what, "k = %d + residual in %d bits", k, b);
            against_dlib(m, what);
        }
    rewrite(m, orig, 0, 0);
    against_dlib(m, "unchanged (check: 0 px)");
    lmt_free(&set);
    free(orig);
    free(mem);
    return 0;
}

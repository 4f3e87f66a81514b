/* SPDX-License-Identifier: Apache-2.0 */
/* bg_lap.c — cotangent Laplacian, AOI weights, dense Cholesky (see bg_lap.h). Host tool. */
#include "basisgen/bg_lap.h"
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/log.h"

#define COT_MIN 1e-3   /* floor of an edge weight: keeps every p_ij > 0 on obtuse triangles */

static int nbr_slot(struct bg_lap *L, int i, int j)
{
    for (int k = 0; k < L->nn[i]; k++)
        if (L->nbr[i][k] == j) return k;
    if (L->nn[i] >= BG_MAX_NBR) return -1;
    L->nbr[i][L->nn[i]] = j;
    L->p[i][L->nn[i]] = 0;
    return L->nn[i]++;
}

static double cot_at(const double *o, const double *a, const double *b)
{
    double e1[3], e2[3], c[3];
    for (int k = 0; k < 3; k++) { e1[k] = a[k] - o[k]; e2[k] = b[k] - o[k]; }
    c[0] = e1[1] * e2[2] - e1[2] * e2[1];
    c[1] = e1[2] * e2[0] - e1[0] * e2[2];
    c[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double s = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    return (e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2]) / (s > 1e-12 ? s : 1e-12);
}

int bg_lap_init(struct bg_lap *L, const struct bg_mesh *m)
{
    memset(L, 0, sizeof *L);
    L->nv = m->nv;
    /* raw cotangent weights, accumulated per half-edge into a dense scratch (468^2, host only) */
    double *w = calloc((size_t)m->nv * m->nv, sizeof *w);
    if (!w) return -ENOMEM;
    for (int t = 0; t < m->ntri; t++)
        for (int e = 0; e < 3; e++) {
            int o = m->tri[t][e], a = m->tri[t][(e + 1) % 3], b = m->tri[t][(e + 2) % 3];
            double c = 0.5 * cot_at(m->v[o], m->v[a], m->v[b]);
            w[a * m->nv + b] += c;
            w[b * m->nv + a] += c;
        }
    /* edges = union of the edges and their mirror images; weight = mean of the edge and its mirror */
    int rc = 0;
    for (int t = 0; t < m->ntri && !rc; t++)
        for (int e = 0; e < 3 && !rc; e++) {
            int a = m->tri[t][e], b = m->tri[t][(e + 1) % 3];
            int pairs[2][2] = { { a, b }, { m->mirror[a], m->mirror[b] } };
            for (int q = 0; q < 2 && !rc; q++) {
                int i = pairs[q][0], j = pairs[q][1];
                double wij = 0.5 * (fmax(w[i * m->nv + j], 0) + fmax(w[m->mirror[i] * m->nv + m->mirror[j]], 0));
                wij = fmax(wij, COT_MIN);
                int si = nbr_slot(L, i, j), sj = nbr_slot(L, j, i);
                if (si < 0 || sj < 0) { rc = -EINVAL; break; }
                L->p[i][si] = wij;
                L->p[j][sj] = wij;
            }
        }
    free(w);
    if (rc) {
        LOG_E("basisgen", "a vertex has more than %d neighbours", BG_MAX_NBR);
        return rc;
    }
    for (int i = 0; i < L->nv; i++) {
        double s = 0;
        for (int k = 0; k < L->nn[i]; k++) s += L->p[i][k];
        if (L->nn[i] == 0 || s <= 0) {
            LOG_E("basisgen", "vertex %d has no edges", i);
            return -EINVAL;
        }
        for (int k = 0; k < L->nn[i]; k++) {
            int j = L->nbr[i][k];
            L->p[i][k] /= s;
            double dx = m->v[i][0] - m->v[j][0], dy = m->v[i][1] - m->v[j][1], dz = m->v[i][2] - m->v[j][2];
            L->len[i][k] = sqrt(dx * dx + dy * dy + dz * dz);
        }
    }
    L->m = malloc((size_t)L->nv * L->nv * sizeof *L->m);
    return L->m ? 0 : -ENOMEM;
}

void bg_lap_free(struct bg_lap *L)
{
    free(L->m);
    L->m = NULL;
}

int bg_cholesky(double *a, int n)
{
    for (int j = 0; j < n; j++) {
        double *rj = a + (size_t)j * n;
        double s = rj[j];
        for (int k = 0; k < j; k++) s -= rj[k] * rj[k];
        if (!(s > 0)) return -EDOM;
        double g = sqrt(s);
        rj[j] = g;
        for (int i = j + 1; i < n; i++) {
            double *ri = a + (size_t)i * n;
            double t = ri[j];
            for (int k = 0; k < j; k++) t -= ri[k] * rj[k];
            ri[j] = t / g;
        }
    }
    return 0;
}

void bg_cholesky_solve(const double *g, int n, double *b, int nrhs)
{
    for (int i = 0; i < n; i++)            /* G y = b */
        for (int k = 0; k < nrhs; k++) {
            double t = b[i * nrhs + k];
            for (int j = 0; j < i; j++) t -= g[(size_t)i * n + j] * b[j * nrhs + k];
            b[i * nrhs + k] = t / g[(size_t)i * n + i];
        }
    for (int i = n - 1; i >= 0; i--)       /* G^T x = y */
        for (int k = 0; k < nrhs; k++) {
            double t = b[i * nrhs + k];
            for (int j = i + 1; j < n; j++) t -= g[(size_t)j * n + i] * b[j * nrhs + k];
            b[i * nrhs + k] = t / g[(size_t)i * n + i];
        }
}

/* Multi-source Dijkstra over the edge graph (O(n^2) selection: n = 468). */
static void geodesic(const struct bg_lap *L, const int *src, int ns, double *g)
{
    static unsigned char done[BG_NV];
    for (int i = 0; i < L->nv; i++) { g[i] = INFINITY; done[i] = 0; }
    for (int s = 0; s < ns; s++) g[src[s]] = 0;
    for (;;) {
        int best = -1;
        for (int i = 0; i < L->nv; i++)
            if (!done[i] && isfinite(g[i]) && (best < 0 || g[i] < g[best])) best = i;
        if (best < 0) break;
        done[best] = 1;
        for (int k = 0; k < L->nn[best]; k++) {
            int j = L->nbr[best][k];
            double c = g[best] + L->len[best][k];
            if (c < g[j]) g[j] = c;
        }
    }
}

int bg_lap_solve(struct bg_lap *L, const int *ctrl, int nc, const double (*d)[3], double r_mm,
                 double (*u)[3], double *delta_out)
{
    const int nv = L->nv;
    static int fidx[BG_NV], moving[BG_NV];
    static double dl[BG_NV], gd[BG_NV], b[BG_NV * 3], uc[BG_NV][3];
    if (nc < 1 || nc > nv || !(r_mm > 0)) return -EINVAL;
    for (int i = 0; i < nv; i++) fidx[i] = 0;
    int nm = 0;
    for (int c = 0; c < nc; c++) {
        if (ctrl[c] < 0 || ctrl[c] >= nv || fidx[ctrl[c]]) return -EINVAL;
        fidx[ctrl[c]] = -1 - c;    /* constrained: -1 - index into d */
        if (d[c][0] != 0 || d[c][1] != 0 || d[c][2] != 0) moving[nm++] = ctrl[c];
    }
    int nf = 0;
    for (int i = 0; i < nv; i++) {
        if (fidx[i] < 0) {
            const double *dc = d[-1 - fidx[i]];
            for (int k = 0; k < 3; k++) uc[i][k] = dc[k];
        } else {
            fidx[i] = nf++;
            uc[i][0] = uc[i][1] = uc[i][2] = 0;
        }
    }
    if (nm == 0) {   /* nothing moves: u = 0 exactly */
        memset(u, 0, sizeof(double) * 3 * (size_t)nv);
        if (delta_out) for (int i = 0; i < nv; i++) delta_out[i] = 1;
        return 0;
    }
    geodesic(L, moving, nm, gd);
    for (int i = 0; i < nv; i++) dl[i] = fmin(gd[i] / r_mm, 1.0);
    memset(L->m, 0, sizeof(double) * (size_t)nf * nf);
    memset(b, 0, sizeof(double) * 3 * (size_t)nf);
    /* row r of L: 1 at r, -(1 - delta_r) p_rj at its neighbours j */
    for (int r = 0; r < nv; r++) {
        int col[BG_MAX_NBR + 1];
        double val[BG_MAX_NBR + 1];
        int n = 0;
        col[n] = r; val[n++] = 1.0;
        for (int k = 0; k < L->nn[r]; k++) { col[n] = L->nbr[r][k]; val[n++] = -(1.0 - dl[r]) * L->p[r][k]; }
        double rc[3] = { 0, 0, 0 };           /* L_C d_C for this row */
        for (int a = 0; a < n; a++)
            if (fidx[col[a]] < 0)
                for (int k = 0; k < 3; k++) rc[k] += val[a] * uc[col[a]][k];
        for (int a = 0; a < n; a++) {
            int fa = fidx[col[a]];
            if (fa < 0) continue;
            for (int k = 0; k < 3; k++) b[fa * 3 + k] -= val[a] * rc[k];
            for (int c2 = 0; c2 < n; c2++) {
                int fb = fidx[col[c2]];
                if (fb >= 0 && fb <= fa) L->m[(size_t)fa * nf + fb] += val[a] * val[c2];
            }
        }
    }
    if (bg_cholesky(L->m, nf)) {
        LOG_E("basisgen", "Laplacian normal matrix is not positive definite");
        return -EDOM;
    }
    bg_cholesky_solve(L->m, nf, b, 3);
    for (int i = 0; i < nv; i++)
        for (int k = 0; k < 3; k++) u[i][k] = fidx[i] < 0 ? uc[i][k] : b[fidx[i] * 3 + k];
    if (delta_out) memcpy(delta_out, dl, sizeof(double) * (size_t)nv);
    return 0;
}

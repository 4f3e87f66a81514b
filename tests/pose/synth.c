/* SPDX-License-Identifier: Apache-2.0 */
/* synth.c — synthetic posed faces and depth maps (synth.h). */
#include "synth.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

void syn_cam_kinect(double cam[4]) { cam[0] = cam[1] = 525; cam[2] = 319.5; cam[3] = 239.5; }

int syn_mesh_load(struct syn_mesh *m, const char *dir)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/mesh/face468.obj", dir);
    FILE *f = fopen(path, "r");
    if (!f) return -ENOENT;
    char line[512];
    m->nv = m->nt = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == 'v' && line[1] == ' ' && m->nv < SYN_MAXV) {
            double *v = m->v[m->nv];
            if (sscanf(line + 2, "%lf %lf %lf", &v[0], &v[1], &v[2]) == 3) {
                v[1] = -v[1]; /* pose model frame: y down, z away from the viewer */
                v[2] = -v[2];
                m->nv++;
            }
        } else if (line[0] == 'f' && line[1] == ' ' && m->nt < SYN_MAXT) {
            int a, b, c, ta, tb, tc;
            if (sscanf(line + 2, "%d/%d %d/%d %d/%d", &a, &ta, &b, &tb, &c, &tc) == 6) {
                m->tri[m->nt][0] = a - 1;
                m->tri[m->nt][1] = b - 1;
                m->tri[m->nt][2] = c - 1;
                m->nt++;
            }
        }
    }
    fclose(f);
    snprintf(path, sizeof path, "%s/mesh/vtx68.txt", dir);
    f = fopen(path, "r");
    if (!f) return -ENOENT;
    int n = 0;
    while (fgets(line, sizeof line, f)) {
        int k, idx;
        if (line[0] != '#' && sscanf(line, "%d %d", &k, &idx) == 2 && k >= 0 && k < POSE_POINTS) { m->lm[k] = idx; n++; }
    }
    fclose(f);
    if (n != POSE_POINTS || m->nv < 468) return -EINVAL;
    double c[3] = { 0, 0, 0 };
    for (int k = 0; k < POSE_POINTS; k++)
        for (int j = 0; j < 3; j++) c[j] += m->v[m->lm[k]][j] / POSE_POINTS;
    for (int i = 0; i < m->nv; i++)
        for (int j = 0; j < 3; j++) m->v[i][j] -= c[j];
    return 0;
}

double syn_uniform(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (*s >> 8) / 16777216.0;
}

double syn_gauss(uint32_t *s)
{
    double u = syn_uniform(s), v = syn_uniform(s);
    if (u < 1e-12) u = 1e-12;
    return sqrt(-2 * log(u)) * cos(2 * M_PI * v);
}

void syn_project(const double (*p)[3], int n, const double r[3][3], const double t[3], const double cam[4],
                 double (*px)[2], double (*xc)[3])
{
    for (int i = 0; i < n; i++) {
        double x[3];
        for (int k = 0; k < 3; k++) x[k] = r[k][0] * p[i][0] + r[k][1] * p[i][1] + r[k][2] * p[i][2] + t[k];
        if (xc) memcpy(xc[i], x, sizeof x);
        if (px) {
            px[i][0] = cam[2] + cam[0] * x[0] / x[2];
            px[i][1] = cam[3] + cam[1] * x[1] / x[2];
        }
    }
}

static float zb[SYN_W * SYN_H];

/* z-buffers one triangle (pixels a, b, c with camera depths za, zb_, zc; perspective-correct). */
static void raster(const double *a, const double *b, const double *c, double za, double zb_, double zc)
{
    double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if (fabs(area) < 1e-9) return;
    int x0 = (int)floor(fmin(a[0], fmin(b[0], c[0]))), x1 = (int)ceil(fmax(a[0], fmax(b[0], c[0])));
    int y0 = (int)floor(fmin(a[1], fmin(b[1], c[1]))), y1 = (int)ceil(fmax(a[1], fmax(b[1], c[1])));
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > SYN_W - 1) x1 = SYN_W - 1;
    if (y1 > SYN_H - 1) y1 = SYN_H - 1;
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            double l1 = ((x - a[0]) * (c[1] - a[1]) - (y - a[1]) * (c[0] - a[0])) / area;
            double l2 = ((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])) / area;
            double l0 = 1 - l1 - l2;
            if (l0 < -1e-9 || l1 < -1e-9 || l2 < -1e-9) continue;
            float z = (float)(1 / (l0 / za + l1 / zb_ + l2 / zc));
            if (z < zb[y * SYN_W + x]) zb[y * SYN_W + x] = z;
        }
}

void syn_render(uint16_t *depth, const struct syn_mesh *m, const double r[3][3], const double t[3],
                const double cam[4], uint16_t bg, double noise, double dropout, uint32_t *seed)
{
    static double px[SYN_MAXV][2], xc[SYN_MAXV][3];
    for (int i = 0; i < SYN_W * SYN_H; i++) zb[i] = 1e9f;
    syn_project(m->v, m->nv, r, t, cam, px, xc);
    for (int k = 0; k < m->nt; k++) {
        const int *tr = m->tri[k];
        raster(px[tr[0]], px[tr[1]], px[tr[2]], xc[tr[0]][2], xc[tr[1]][2], xc[tr[2]][2]);
    }
    /* The tessellation leaves the eyes and the mouth open; a real face has eyeballs and a closed
     * or dark mouth cavity at about lid depth: close them with fans over the landmark loops. */
    static const int loops[3][2] = { { 36, 6 }, { 42, 6 }, { 60, 8 } };
    for (int l = 0; l < 3; l++) {
        double c[2] = { 0, 0 }, cz = 0;
        int n = loops[l][1];
        for (int k = 0; k < n; k++) {
            int v = m->lm[loops[l][0] + k];
            c[0] += px[v][0] / n; c[1] += px[v][1] / n; cz += xc[v][2] / n;
        }
        for (int k = 0; k < n; k++) {
            int v0 = m->lm[loops[l][0] + k], v1 = m->lm[loops[l][0] + (k + 1) % n];
            raster(px[v0], px[v1], c, xc[v0][2], xc[v1][2], cz);
        }
    }
    for (int i = 0; i < SYN_W * SYN_H; i++) {
        double z = zb[i] < 1e8f ? zb[i] : bg;
        if (z > 0 && noise > 0) z += noise * syn_gauss(seed);
        if (dropout > 0 && syn_uniform(seed) < dropout) z = 0;
        depth[i] = z <= 0 ? 0 : (uint16_t)floor(z + 0.5);
    }
}

void syn_occlude(uint16_t *depth, int x0, int y0, int x1, int y1, uint16_t z)
{
    for (int y = y0 < 0 ? 0 : y0; y < y1 && y < SYN_H; y++)
        for (int x = x0 < 0 ? 0 : x0; x < x1 && x < SYN_W; x++) depth[y * SYN_W + x] = z;
}

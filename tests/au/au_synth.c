/* SPDX-License-Identifier: Apache-2.0 */
/* au_synth.c — synthetic expressive faces (au_synth.h). */
#include "au_synth.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

double as_uniform(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (*s >> 8) / 16777216.0;
}

double as_gauss(uint32_t *s)
{
    double u = as_uniform(s), v = as_uniform(s);
    if (u < 1e-12) u = 1e-12;
    return sqrt(-2 * log(u)) * cos(2 * M_PI * v);
}

void as_rot(double yaw, double pitch, double roll, double r[3][3])
{
    double cy = cos(yaw), sy = sin(yaw), cp = cos(pitch), sp = sin(pitch), cr = cos(roll), sr = sin(roll);
    double Ry[3][3] = { { cy, 0, sy }, { 0, 1, 0 }, { -sy, 0, cy } };
    double Rx[3][3] = { { 1, 0, 0 }, { 0, cp, -sp }, { 0, sp, cp } };
    double Rz[3][3] = { { cr, -sr, 0 }, { sr, cr, 0 }, { 0, 0, 1 } };
    double t[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            t[i][j] = 0;
            for (int k = 0; k < 3; k++) t[i][j] += Rx[i][k] * Rz[k][j];
        }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            r[i][j] = 0;
            for (int k = 0; k < 3; k++) r[i][j] += Ry[i][k] * t[k][j];
        }
}

/* iBUG mirror partner of each point (0<->16, 17<->26, 36<->45, 48<->54, ...). */
static int mirror(int i)
{
    static const int m[POSE_POINTS] = {
        16, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0,
        26, 25, 24, 23, 22, 21, 20, 19, 18, 17,
        27, 28, 29, 30, 35, 34, 33, 32, 31,
        45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40,
        54, 53, 52, 51, 50, 49, 48, 59, 58, 57, 56, 55, 64, 63, 62, 61, 60, 67, 66, 65 };
    return m[i];
}

void as_person_make(struct as_person *p, uint32_t seed, double amount)
{
    memcpy(p->v, pose_canon68_mm, sizeof p->v);
    if (amount <= 0) return;
    uint32_t s = seed * 2654435761u + 12345u;
    double scale = 1 + amount * 0.06 * (2 * as_uniform(&s) - 1);
    double brow = amount * 2.0 * (2 * as_uniform(&s) - 1);     /* mm, up */
    double eye = amount * 0.8 * (2 * as_uniform(&s) - 1);      /* upper lid */
    double mouth = amount * 3.0 * (2 * as_uniform(&s) - 1);    /* half-width */
    double lip = amount * 1.0 * (2 * as_uniform(&s) - 1);      /* lip thickness */
    double jaw = amount * 4.0 * (2 * as_uniform(&s) - 1);      /* chin lower */
    double nose = amount * 2.0 * (2 * as_uniform(&s) - 1);     /* nose length */
    for (int i = 0; i < POSE_POINTS; i++) {
        double *v = p->v[i];
        if (i >= 17 && i <= 26) v[1] -= brow;
        if (i == 37 || i == 38 || i == 43 || i == 44) v[1] -= eye;
        if (i == 48 || i == 60) v[0] -= mouth;
        if (i == 54 || i == 64) v[0] += mouth;
        if (i == 50 || i == 51 || i == 52) v[1] -= lip * 0.5;
        if (i >= 56 && i <= 58) v[1] += lip * 0.5;
        if (i >= 3 && i <= 13) v[1] += jaw * (1 - abs(i - 8) / 6.0);
        if (i >= 30 && i <= 35) v[1] += nose;
        for (int k = 0; k < 3; k++) v[k] *= scale;
    }
    /* small asymmetric per-point deviations */
    for (int i = 0; i < POSE_POINTS; i++)
        for (int k = 0; k < 3; k++) p->v[i][k] += amount * 0.3 * as_gauss(&s);
}

static void put(double d[POSE_POINTS][3], int i, double dx, double dy, double dz) { d[i][0] += dx; d[i][1] += dy; d[i][2] += dz; }

/* Right-side fields are the left ones mirrored (x -> -x, point -> mirror point). */
static void disp_left(int facs, double d[POSE_POINTS][3])
{
    switch (facs) {
    case 1: put(d, 22, 0, -8, 0); put(d, 23, 0, -6, 0); put(d, 24, 0, -3, 0); break;
    case 2: put(d, 26, 0, -8, 0); put(d, 25, 0, -7, 0); put(d, 24, 0, -4, 0); break;
    case 4: put(d, 22, -2, 5, 0); put(d, 23, -1.5, 4, 0); put(d, 24, -1, 3, 0); put(d, 25, 0, 2, 0); put(d, 26, 0, 1, 0); break;
    case 5: put(d, 43, 0, -3.5, 0); put(d, 44, 0, -3.5, 0); break;
    case 6: put(d, 46, 0, -3, 0); put(d, 47, 0, -1.2, 0); break;
    case 7: put(d, 47, 0, -3, 0); put(d, 46, 0, -1.2, 0); put(d, 43, 0, 0.6, 0); put(d, 44, 0, 0.6, 0); break;
    case 9: put(d, 35, 0, -3, 0); put(d, 34, 0, -1.5, 0); put(d, 52, 0, -1.5, 0); put(d, 53, 0, -1, 0); break;
    case 10: put(d, 52, 0, -4, 0); put(d, 53, 0, -2.5, 0); put(d, 63, 0, -2, 0); put(d, 51, 0, -1.5, 0); break;
    case 12: put(d, 54, 3, -5, 0); put(d, 64, 2, -3, 0); put(d, 53, 0.5, -1.5, 0); put(d, 55, 1, -2.5, 0); put(d, 65, 1, -2, 0); break;
    case 14: put(d, 54, -2, -0.5, 3); put(d, 64, -1, 0, 1.5); break;
    case 15: put(d, 54, 0, 4, 0); put(d, 64, 0, 2, 0); put(d, 55, 0, 2, 0); put(d, 65, 0, 1.5, 0); break;
    case 20: put(d, 54, 5, 1, 0); put(d, 64, 3, 0.5, 0); put(d, 53, 2, 0, 0); put(d, 55, 2, 0.5, 0); break;
    case 45: put(d, 43, 0, 5.96, 0); put(d, 44, 0, 5.17, 0); break;
    }
}

void as_disp(int ch, double d[POSE_POINTS][3])
{
    memset(d, 0, sizeof(double) * POSE_POINTS * 3);
    const struct au_channel_info *c = &au_channels[ch];
    if (c->side == 'L') { disp_left(c->facs, d); return; }
    if (c->side == 'R') {
        double l[POSE_POINTS][3];
        memset(l, 0, sizeof l);
        disp_left(c->facs, l);
        for (int i = 0; i < POSE_POINTS; i++) {
            int j = mirror(i);
            d[j][0] = -l[i][0]; d[j][1] = l[i][1]; d[j][2] = l[i][2];
        }
        return;
    }
    switch (c->facs) {
    case 17:
        put(d, 8, 0, -1.5, 0); put(d, 7, 0, -1, 0); put(d, 9, 0, -1, 0);
        put(d, 57, 0, -4, 0); put(d, 56, 0, -3.5, 0); put(d, 58, 0, -3.5, 0); put(d, 66, 0, -2, 0);
        put(d, 65, 0, -1.5, 0); put(d, 67, 0, -1.5, 0);
        break;
    case 23:
        put(d, 51, 0, 2, 0); put(d, 50, 0, 1.5, 0); put(d, 52, 0, 1.5, 0); put(d, 62, 0, -0.5, 0);
        put(d, 57, 0, -2, 0); put(d, 56, 0, -1.5, 0); put(d, 58, 0, -1.5, 0); put(d, 66, 0, 0.5, 0);
        break;
    case 25:
        for (int i = 65; i <= 67; i++) put(d, i, 0, 6, 0);
        for (int i = 56; i <= 58; i++) put(d, i, 0, 5, 0);
        put(d, 55, 0, 2, 0); put(d, 59, 0, 2, 0);
        for (int i = 61; i <= 63; i++) put(d, i, 0, -1, 0);
        break;
    case 26: {
        static const double jaw[POSE_POINTS] = { [3] = 2, [4] = 5, [5] = 8, [6] = 11, [7] = 13, [8] = 14,
                                                 [9] = 13, [10] = 11, [11] = 8, [12] = 5, [13] = 2 };
        for (int i = 0; i < POSE_POINTS; i++) if (jaw[i] > 0) put(d, i, 0, jaw[i], 0);
        for (int i = 55; i <= 59; i++) put(d, i, 0, 10, 0);
        for (int i = 65; i <= 67; i++) put(d, i, 0, 11, 0);
        put(d, 48, 0, 4, 0); put(d, 54, 0, 4, 0); put(d, 60, 0, 4, 0); put(d, 64, 0, 4, 0);
        break;
    }
    }
}

int as_frame(const struct as_person *p, const double *a, const struct as_view *v, uint32_t *seed,
             struct lm_px_q8 pts[POSE_POINTS], struct pose_result *pose)
{
    static double disp[AU_N_CH][POSE_POINTS][3];
    static int ready;
    if (!ready) {
        for (int c = 0; c < AU_N_CH; c++) as_disp(c, disp[c]);
        ready = 1;
    }
    double m[POSE_POINTS][3], r[3][3], xc[POSE_POINTS][3];
    memcpy(m, p->v, sizeof m);
    for (int c = 0; c < AU_N_CH; c++)
        if (a && a[c] != 0)
            for (int i = 0; i < POSE_POINTS; i++)
                for (int k = 0; k < 3; k++) m[i][k] += a[c] * disp[c][i][k];
    as_rot(v->yaw, v->pitch, v->roll, r);
    const double fx = 525, fy = 525, cx = 319.5, cy = 239.5;
    for (int i = 0; i < POSE_POINTS; i++) {
        for (int j = 0; j < 3; j++) xc[i][j] = r[j][0] * m[i][0] + r[j][1] * m[i][1] + r[j][2] * m[i][2] + v->t[j];
        double u = fx * xc[i][0] / xc[i][2] + cx + v->noise_px * as_gauss(seed);
        double w = fy * xc[i][1] / xc[i][2] + cy + v->noise_px * as_gauss(seed);
        pts[i].x = (int32_t)lround(u * 256);
        pts[i].y = (int32_t)lround(w * 256);
    }
    struct pose_params pp;
    struct pose_camera cam;
    pose_params_default(&pp);
    pose_camera_kinect(&cam);
    int rc = pose_estimate(&pose_canon68, &pp, &cam, pts, NULL, pose);
    if (rc) return rc;
    if (v->depth) {
        pose->method = POSE_KABSCH;
        for (int i = 0; i < POSE_POINTS; i++) {
            double z = xc[i][2] + v->depth_noise_mm * as_gauss(seed);
            double u = pts[i].x / 256.0, w = pts[i].y / 256.0;
            pose->pt_mm_q4[i][0] = (mm_q4)lround((u - cx) * z / fx * 16);
            pose->pt_mm_q4[i][1] = (mm_q4)lround((w - cy) * z / fy * 16);
            pose->pt_mm_q4[i][2] = (mm_q4)lround(z * 16);
            pose->flags[i] = POSE_PT_DEPTH | POSE_PT_USED;
        }
    }
    return 0;
}

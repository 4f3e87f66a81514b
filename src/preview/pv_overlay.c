/* SPDX-License-Identifier: Apache-2.0 */
#include "preview/pv_overlay.h"
#include <stdlib.h>

static void put(struct pv_image *im, int x, int y, uint8_t r, uint8_t g, uint8_t b)
{
    if (x < 0 || y < 0 || x >= im->w || y >= im->h) return;
    uint8_t *p = im->rgb + (size_t)y * im->stride + (size_t)x * 3;
    p[0] = r; p[1] = g; p[2] = b;
}

/* Bresenham, 2 px wide. */
void pv_draw_line(struct pv_image *im, int x0, int y0, int x1, int y1, uint8_t r, uint8_t g, uint8_t b)
{
    int dx = abs(x1 - x0), dy = -abs(y1 - y0), sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1, e = dx + dy;
    for (int i = 0; i < 4096; i++) {
        put(im, x0, y0, r, g, b);
        put(im, x0 + 1, y0, r, g, b);
        put(im, x0, y0 + 1, r, g, b);
        if (x0 == x1 && y0 == y1) break;
        int e2 = 2 * e;
        if (e2 >= dy) { e += dy; x0 += sx; }
        if (e2 <= dx) { e += dx; y0 += sy; }
    }
}

/* Projects a camera-frame point (mm) to pixels; 0 when behind the camera. */
static int project(const struct pose_camera *c, const double p[3], int *u, int *v)
{
    if (p[2] < 1) return 0;
    *u = (int)(c->fx_q8 / 256.0 * p[0] / p[2] + c->cx_q8 / 256.0 + 0.5);
    *v = (int)(c->fy_q8 / 256.0 * p[1] / p[2] + c->cy_q8 / 256.0 + 0.5);
    return 1;
}

void pv_overlay_faces(struct pv_image *im, const struct faces_out *fo, const struct pose_camera *cam)
{
    static const uint8_t box_col[4][3] = { { 255, 230, 0 }, { 0, 230, 255 }, { 255, 0, 230 }, { 120, 255, 120 } };
    for (int i = 0; i < fo->n; i++) {
        const struct faces_face *f = &fo->face[i];
        const uint8_t *c = box_col[f->id % 4];
        const struct lm_box *b = &f->box;
        pv_draw_line(im, b->left, b->top, b->right, b->top, c[0], c[1], c[2]);
        pv_draw_line(im, b->right, b->top, b->right, b->bottom, c[0], c[1], c[2]);
        pv_draw_line(im, b->right, b->bottom, b->left, b->bottom, c[0], c[1], c[2]);
        pv_draw_line(im, b->left, b->bottom, b->left, b->top, c[0], c[1], c[2]);
        for (int k = 0; k < LM_POINTS; k++) {
            int x = (f->pts[k].x + 128) >> 8, y = (f->pts[k].y + 128) >> 8;
            int occl = f->pose_ok && (f->pose.flags[k] & POSE_PT_OCCLUDED);
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++)
                    put(im, x + dx, y + dy, occl ? 255 : 40, occl ? 40 : 255, 40);
        }
        /* the id as that many ticks above the box */
        for (uint32_t t = 0; t < f->id && t < 20; t++)
            pv_draw_line(im, b->left + 6 * (int)t, b->top - 10, b->left + 6 * (int)t, b->top - 3, c[0], c[1], c[2]);
        if (!f->pose_ok) continue;
        double t0[3], o[3];
        for (int a = 0; a < 3; a++) t0[a] = f->pose.t_mm_q4[a] / 16.0;
        int u0, v0;
        if (!project(cam, t0, &u0, &v0)) continue;
        static const uint8_t axis_col[3][3] = { { 255, 40, 40 }, { 40, 255, 40 }, { 60, 120, 255 } };
        for (int a = 0; a < 3; a++) {
            /* axis a of the model = column a of R, 80 mm; z drawn towards the viewer (-z) */
            double len = a == 2 ? -80.0 : 80.0;
            for (int k = 0; k < 3; k++) o[k] = t0[k] + len * (f->pose.r_q30[k][a] / 1073741824.0);
            int u1, v1;
            if (project(cam, o, &u1, &v1))
                pv_draw_line(im, u0, v0, u1, v1, axis_col[a][0], axis_col[a][1], axis_col[a][2]);
        }
    }
}

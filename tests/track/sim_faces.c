/* SPDX-License-Identifier: Apache-2.0 */
/* sim_faces.c — the simulated scene of sim_faces.h. */
#include "sim_faces.h"
#include <math.h>
#include <string.h>
#include "pose/pose.h"
#include "../pose/synth.h"

/* Frontal template: canonical face, unit outer inter-ocular distance, centred. */
static double tpl[LM_POINTS][2];
static int tpl_ready;

static void template_init(void)
{
    double iod = pose_canon68_mm[45][0] - pose_canon68_mm[36][0];
    for (int i = 0; i < LM_POINTS; i++) {
        tpl[i][0] = pose_canon68_mm[i][0] / iod;
        tpl[i][1] = pose_canon68_mm[i][1] / iod;
    }
    tpl_ready = 1;
}

void sim_init(struct sim_scene *s, uint32_t seed)
{
    memset(s, 0, sizeof *s);
    s->seed = seed;
    s->noise_px = 0.3;
    if (!tpl_ready) template_init();
}

void sim_shape(const struct sim_face *f, struct lm_shape *out, double noise, uint32_t *seed)
{
    if (!tpl_ready) template_init();
    for (int i = 0; i < LM_POINTS; i++) {
        double x = f->cx + tpl[i][0] * f->iod_px + (noise > 0 ? noise * syn_gauss(seed) : 0);
        double y = f->cy + tpl[i][1] * f->iod_px + (noise > 0 ? noise * syn_gauss(seed) : 0);
        out->q8[i].x = (int32_t)lround(x * 256);
        out->q8[i].y = (int32_t)lround(y * 256);
        out->px[i].x = (int32_t)floor(x + 0.5);
        out->px[i].y = (int32_t)floor(y + 0.5);
    }
}

void sim_true_box(const struct sim_face *f, struct lm_box *b)
{
    struct lm_shape s;
    sim_shape(f, &s, 0, NULL);
    trk_box_from_shape(s.q8, b);
}

void sim_render(struct sim_scene *s)
{
    for (int i = 0; i < SIM_W * SIM_H; i++) s->depth[i] = 2500;
    /* far to near so the nearest face wins */
    int order[SIM_MAX], n = 0;
    for (int i = 0; i < SIM_MAX; i++)
        if (s->f[i].on) order[n++] = i;
    for (int a = 0; a < n; a++)
        for (int b = a + 1; b < n; b++)
            if (s->f[order[b]].z_mm > s->f[order[a]].z_mm) { int t = order[a]; order[a] = order[b]; order[b] = t; }
    for (int k = 0; k < n; k++) {
        struct lm_box b;
        sim_true_box(&s->f[order[k]], &b);
        for (int y = b.top; y <= b.bottom + b.bottom / 8 - b.top / 8; y++)
            for (int x = b.left; x <= b.right; x++)
                if (x >= 0 && y >= 0 && x < SIM_W && y < SIM_H) s->depth[y * SIM_W + x] = (uint16_t)s->f[order[k]].z_mm;
    }
}

/* 1 if face i's centre is covered by the box of a nearer face. */
int sim_hidden(const struct sim_scene *s, int i)
{
    for (int j = 0; j < SIM_MAX; j++) {
        if (j == i || !s->f[j].on || s->f[j].z_mm >= s->f[i].z_mm) continue;
        struct lm_box b;
        sim_true_box(&s->f[j], &b);
        if (s->f[i].cx >= b.left && s->f[i].cx <= b.right && s->f[i].cy >= b.top && s->f[i].cy <= b.bottom) return 1;
    }
    return 0;
}

int sim_fit(struct sim_scene *s, const struct lm_box *box, struct lm_shape *out)
{
    int best = -1, best_iou = 29;
    for (int i = 0; i < SIM_MAX; i++) {
        if (!s->f[i].on || sim_hidden(s, i)) continue;
        struct lm_box b;
        sim_true_box(&s->f[i], &b);
        int iou = trk_iou_pct(box, &b);
        if (iou > best_iou) { best_iou = iou; best = i; }
    }
    if (best >= 0) {
        sim_shape(&s->f[best], out, s->noise_px, &s->seed);
        return best;
    }
    /* background: the mean shape placed in the box (what the ERT does without a face) */
    struct sim_face g = { 1, 0, 0, 0, 0 };
    double side = box->right - box->left;
    g.iod_px = side * 0.572; /* outer IOD of the mean shape in box units (docs/reference/dlib-model-format.md#what-the-real-file-holds) */
    struct lm_box unit;
    g.cx = 0; g.cy = 0;
    sim_true_box(&g, &unit);
    g.cx = (box->left + box->right) / 2.0 - (unit.left + unit.right) / 2.0;
    g.cy = (box->top + box->bottom) / 2.0 - (unit.top + unit.bottom) / 2.0;
    sim_shape(&g, out, s->noise_px, &s->seed);
    return -1;
}

int sim_detect(const struct sim_scene *s, struct lm_box *boxes, int max)
{
    int n = 0;
    for (int i = 0; i < SIM_MAX && n < max; i++) {
        const struct sim_face *f = &s->f[i];
        if (!f->on || sim_hidden(s, i) || f->cx < 0 || f->cy < 0 || f->cx >= SIM_W || f->cy >= SIM_H) continue;
        sim_true_box(f, &boxes[n++]);
    }
    return n;
}

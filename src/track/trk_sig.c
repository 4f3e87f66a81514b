/* SPDX-License-Identifier: Apache-2.0 */
/* trk_sig.c — the appearance signature of a face for re-identification (track.h). */
#include <string.h>
#include "core/fixed.h"
#include "track/track.h"

/* Face-aligned frame: origin M between the eye centres, unit vector e from the left eye centre to
 * the right one (length D), down vector (-e.y, e.x). Regions in D units (u across, v down):
 * face 8 x 8 cells over u -1.0..1.0, v -0.6..1.8 (brows to chin); torso 4 x 2 over u -1.6..1.6,
 * v 2.6..3.8 (the clothes below the neck). Each cell: the mean of 3 x 3 samples (nearest pixel). */
#define FACE_COLS 8
#define FACE_ROWS 8
#define TORSO_COLS 4
#define TORSO_ROWS 2
#define SUB 3

struct region { int cols, rows; int32_t u0_q8, u1_q8, v0_q8, v1_q8; };
static const struct region k_regions[2] = {
    { FACE_COLS, FACE_ROWS, -256, 256, -154, 461 },   /* -1.0..1.0, -0.6..1.8 */
    { TORSO_COLS, TORSO_ROWS, -410, 410, 666, 973 },  /* -1.6..1.6, 2.6..3.8 */
};

_Static_assert(FACE_COLS * FACE_ROWS + TORSO_COLS * TORSO_ROWS == TRK_SIG_CELLS, "signature layout");

static void eye_centre(const struct lm_px_q8 *pts, int first, int64_t *x, int64_t *y)
{
    *x = *y = 0;
    for (int i = first; i < first + 6; i++) { *x += pts[i].x; *y += pts[i].y; }
    *x /= 6;
    *y /= 6;
}

/* One region's cells (raw means), then z-scores in Q8; a region off the image or flat is invalid. */
static void region_cells(const struct avb_grey *g, const struct region *rg, int64_t mx, int64_t my, int64_t ex, int64_t ey,
                         int16_t *out)
{
    int32_t raw[FACE_COLS * FACE_ROWS];
    const int n = rg->cols * rg->rows;
    for (int r = 0; r < rg->rows; r++)
        for (int c = 0; c < rg->cols; c++) {
            int32_t sum = 0;
            for (int j = 0; j < SUB; j++)
                for (int i = 0; i < SUB; i++) {
                    /* sample centre in D units Q8: cell origin + (i + 0.5) / SUB of the cell */
                    int64_t u = rg->u0_q8 + (rg->u1_q8 - rg->u0_q8) * (2 * (c * SUB + i) + 1) / (2 * rg->cols * SUB);
                    int64_t v = rg->v0_q8 + (rg->v1_q8 - rg->v0_q8) * (2 * (r * SUB + j) + 1) / (2 * rg->rows * SUB);
                    int64_t px = mx + ((u * ex - v * ey) >> 8), py = my + ((u * ey + v * ex) >> 8); /* px Q8 */
                    int64_t xi = (px + 128) >> 8, yi = (py + 128) >> 8;
                    if (xi < 0 || yi < 0 || xi >= g->w || yi >= g->h) {
                        for (int k = 0; k < n; k++) out[k] = TRK_SIG_NONE;
                        return;
                    }
                    sum += g->px[(size_t)yi * (size_t)g->stride + (size_t)xi];
                }
            raw[r * rg->cols + c] = sum; /* x SUB^2 */
        }
    int64_t s = 0, s2 = 0;
    for (int k = 0; k < n; k++) { s += raw[k]; s2 += (int64_t)raw[k] * raw[k]; }
    int64_t var_n2 = s2 * n - s * s; /* n^2 variance */
    int64_t sd_n = (int64_t)avb_isqrt64((uint64_t)(var_n2 > 0 ? var_n2 : 0)); /* n sd */
    if (sd_n < 2 * n * SUB * SUB) { /* sd below 2 grey levels: nothing to tell people apart */
        for (int k = 0; k < n; k++) out[k] = TRK_SIG_NONE;
        return;
    }
    for (int k = 0; k < n; k++) {
        int64_t z = ((raw[k] * (int64_t)n - s) * 256) / sd_n; /* z-score Q8 */
        out[k] = (int16_t)(z > 1024 ? 1024 : z < -1024 ? -1024 : z);
    }
}

int trk_signature(const struct avb_grey *g, const struct lm_px_q8 *pts, const struct avb_depth *d, int32_t fx_q8,
                  struct trk_sig *out)
{
    memset(out, 0, sizeof *out);
    if (!g || !g->px || !pts) return -1;
    int64_t lx, ly, rx, ry;
    eye_centre(pts, 36, &lx, &ly);
    eye_centre(pts, 42, &rx, &ry);
    int64_t ex = rx - lx, ey = ry - ly, mx = (lx + rx) / 2, my = (ly + ry) / 2;
    if (ex * ex + ey * ey < 256ll * 256 * 16) return -1; /* eyes under 4 px apart */
    region_cells(g, &k_regions[0], mx, my, ex, ey, out->v);
    region_cells(g, &k_regions[1], mx, my, ex, ey, out->v + FACE_COLS * FACE_ROWS);
    if (out->v[0] == TRK_SIG_NONE) return -1; /* no face cells: no signature */
    out->n = 1;
    /* physical outer eye-corner distance from the depth at the inner landmarks */
    if (avb_depth_present(d) && fx_q8 > 0) {
        uint16_t v[LM_POINTS];
        int nz = 0;
        for (int i = 17; i < LM_POINTS; i++) {
            int32_t u = (int32_t)avb_rshift_round(pts[i].x, 8), w = (int32_t)avb_rshift_round(pts[i].y, 8);
            uint16_t z = avb_depth_at(d, u, w);
            if (z < 400 || z > 4000) continue;
            int k = nz++;
            while (k > 0 && v[k - 1] > z) { v[k] = v[k - 1]; k--; }
            v[k] = z;
        }
        if (nz) {
            int64_t dx = pts[45].x - pts[36].x, dy = pts[45].y - pts[36].y;
            int64_t iod_q8 = (int64_t)avb_isqrt64((uint64_t)(dx * dx + dy * dy));
            out->iod_mm = (int32_t)avb_div_round(iod_q8 * v[nz / 2], fx_q8);
        }
    }
    return 0;
}

q16_t trk_sig_similarity(const struct trk_sig *a, const struct trk_sig *b)
{
    if (!a || !b || !a->n || !b->n) return 0;
    int64_t ab = 0, aa = 0, bb = 0;
    for (int k = 0; k < TRK_SIG_CELLS; k++) {
        if (a->v[k] == TRK_SIG_NONE || b->v[k] == TRK_SIG_NONE) continue;
        ab += (int64_t)a->v[k] * b->v[k];
        aa += (int64_t)a->v[k] * a->v[k];
        bb += (int64_t)b->v[k] * b->v[k];
    }
    if (aa <= 0 || bb <= 0) return 0;
    uint64_t den = avb_isqrt64((uint64_t)aa) * avb_isqrt64((uint64_t)bb);
    return den ? (q16_t)((ab * 65536) / (int64_t)den) : 0;
}

void trk_sig_blend(struct trk_sig *acc, const struct trk_sig *s)
{
    if (!s || !s->n) return;
    if (!acc->n) { *acc = *s; return; }
    for (int k = 0; k < TRK_SIG_CELLS; k++) {
        if (s->v[k] == TRK_SIG_NONE) continue;
        if (acc->v[k] == TRK_SIG_NONE) acc->v[k] = s->v[k];
        else acc->v[k] = (int16_t)((acc->v[k] * 7 + s->v[k]) / 8); /* a running mean over about 8 frames */
    }
    if (s->iod_mm) acc->iod_mm = acc->iod_mm ? (acc->iod_mm * 7 + s->iod_mm) / 8 : s->iod_mm;
    if (acc->n < 0x7fffffff) acc->n++;
}

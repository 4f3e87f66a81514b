/* SPDX-License-Identifier: Apache-2.0 */
/* pv_raster.c — z-buffered triangle rasteriser with Lambert shading (see pv_raster.h). */
#include "preview/pv_raster.h"
#include <errno.h>
#include <math.h>
#include <string.h>
#include "core/log.h"

static const float skin[3] = { 226, 184, 156 };     /* a light skin tone, sRGB */
static const float sclera[3] = { 236, 232, 224 };
static const float iris[3] = { 84, 58, 38 };
static const float pupil[3] = { 18, 12, 10 };
static const float lip_in[3] = { 120, 44, 48 }, mouth_deep[3] = { 28, 8, 10 };
static const float brow[3] = { 92, 66, 50 }, lip[3] = { 196, 104, 100 };
static const float lid[3] = { 170, 128, 104 };   /* skin in the shade of a closed lid */
static const float light[3] = { -0.35f, 0.45f, 0.82f };   /* from upper left, in front */

int pv_image_init(struct pv_image *im, struct avb_arena *a, int w, int h)
{
    if (w <= 0 || h <= 0 || (long)w * h > PV_MAX_PIXELS) return -EINVAL;
    im->w = w;
    im->h = h;
    im->stride = w * 3;
    im->rgb = avb_arena_alloc(a, (size_t)w * h * 3, 16, "preview image");
    if (!im->rgb) return -ENOMEM;
    pv_image_fill(im, 60, 64, 72);
    return 0;
}

void pv_image_fill(struct pv_image *im, uint8_t r, uint8_t g, uint8_t b)
{
    for (int y = 0; y < im->h; y++) {
        uint8_t *p = im->rgb + (long)y * im->stride;
        for (int x = 0; x < im->w; x++, p += 3) { p[0] = r; p[1] = g; p[2] = b; }
    }
}

void pv_image_blit(struct pv_image *dst, const struct pv_image *src, int x, int y)
{
    for (int j = 0; j < src->h; j++) {
        int dy = y + j;
        if (dy < 0 || dy >= dst->h) continue;
        for (int i = 0; i < src->w; i++) {
            int dx = x + i;
            if (dx < 0 || dx >= dst->w) continue;
            memcpy(dst->rgb + (long)dy * dst->stride + dx * 3, src->rgb + (long)j * src->stride + i * 3, 3);
        }
    }
}

int pv_ctx_init(struct pv_ctx *c, struct avb_arena *a, int nv, const uint16_t *tri, int ntri)
{
    memset(c, 0, sizeof *c);
    if (nv <= 0 || nv > PV_MAX_VERTS || ntri <= 0 || ntri > PV_MAX_TRIS) return -EINVAL;
    c->nv = nv;
    c->ntri = ntri;
    c->tri = tri;
    c->zbuf = AVB_ARENA_NEW(a, float, PV_MAX_PIXELS, "preview zbuf");
    c->nrm = AVB_ARENA_NEW(a, float, nv * 3, "preview normals");
    c->sx = AVB_ARENA_NEW(a, float, (nv + PV_MAX_HOLES) * 3, "preview projection");
    c->shade = AVB_ARENA_NEW(a, float, nv + PV_MAX_HOLES, "preview shade");
    c->loop = AVB_ARENA_NEW(a, uint16_t, nv, "preview loops");
    c->vf = AVB_ARENA_NEW(a, float, nv * 3, "preview positions");
    c->albedo = AVB_ARENA_NEW(a, float, nv * 3, "preview albedo");
    c->lip = AVB_ARENA_NEW(a, uint8_t, ntri, "preview lip mask");
    if (c->albedo)
        for (int i = 0; i < nv * 3; i++) c->albedo[i] = skin[i % 3];
    int *next = AVB_ARENA_NEW(a, int, nv, "preview border");
    unsigned char *used = AVB_ARENA_NEW(a, unsigned char, nv, "preview border");
    if (!c->vf || !c->albedo || !c->lip || !c->zbuf || !c->nrm || !c->sx || !c->shade || !c->loop || !next || !used) return -ENOMEM;
    /* border edges: directed edges whose reverse is in no triangle */
    for (int i = 0; i < nv; i++) next[i] = -1;
    for (int t = 0; t < ntri; t++)
        for (int e = 0; e < 3; e++) {
            int a0 = tri[t * 3 + e], b0 = tri[t * 3 + (e + 1) % 3], rev = 0;
            for (int u = 0; u < ntri && !rev; u++)
                for (int f = 0; f < 3; f++)
                    if (tri[u * 3 + f] == b0 && tri[u * 3 + (f + 1) % 3] == a0) { rev = 1; break; }
            if (rev) continue;
            if (next[a0] >= 0) {
                LOG_E("preview", "vertex %d starts two border edges (non-manifold border)", a0);
                return -EINVAL;
            }
            next[a0] = b0;
        }
    int nl = 0, outline = -1;
    struct { int n, first; float y; } loops[PV_MAX_HOLES + 1];
    for (int s = 0; s < nv; s++) {
        if (next[s] < 0 || used[s]) continue;
        if (nl > PV_MAX_HOLES) { LOG_E("preview", "more than %d border loops", PV_MAX_HOLES + 1); return -EINVAL; }
        int first = 0;
        for (int k = 0; k < nl; k++) first += loops[k].n;
        int n = 0, v = s;
        while (v >= 0 && !used[v]) { used[v] = 1; c->loop[first + n++] = (uint16_t)v; v = next[v]; }
        if (v != s) { LOG_E("preview", "border from vertex %d does not close", s); return -EINVAL; }
        loops[nl].n = n;
        loops[nl].first = first;
        nl++;
    }
    for (int k = 0; k < nl; k++)
        if (outline < 0 || loops[k].n > loops[outline].n) outline = k;
    c->nholes = 0;
    for (int k = 0; k < nl; k++)
        if (k != outline) {
            c->hole[c->nholes].n = loops[k].n;
            c->hole[c->nholes].first = loops[k].first;
            c->hole[c->nholes].kind = PV_HOLE_EYE;
            c->nholes++;
        }
    return 0;
}

/* Lowest hole (by mean y of the current mesh) is the mouth. */
static void classify_holes(struct pv_ctx *c, const float *v)
{
    int low = -1;
    float ly = 1e30f;
    for (int h = 0; h < c->nholes; h++) {
        float y = 0;
        for (int k = 0; k < c->hole[h].n; k++) y += v[c->loop[c->hole[h].first + k] * 3 + 1];
        y /= (float)c->hole[h].n;
        c->hole[h].kind = PV_HOLE_EYE;
        if (y < ly) { ly = y; low = h; }
    }
    if (low >= 0 && c->nholes >= 3) c->hole[low].kind = PV_HOLE_MOUTH;
}

static void rotate(const struct pv_view *vw, const float *p, float *o)
{
    float cy = cosf(vw->yaw_deg * 0.01745329f), sy = sinf(vw->yaw_deg * 0.01745329f);
    float cp = cosf(vw->pitch_deg * 0.01745329f), sp = sinf(vw->pitch_deg * 0.01745329f);
    float x = cy * p[0] - sy * p[2], z = sy * p[0] + cy * p[2];   /* yaw about y */
    o[0] = x;
    o[1] = cp * p[1] - sp * z;                                      /* pitch about x */
    o[2] = sp * p[1] + cp * z;
}

struct vp { struct pv_image *im; int x0, y0, w, h; float *z; };

/* Fills one triangle: screen coords s[3][3] (x, y, depth), colours col[3][3] interpolated. */
static void fill_tri(struct vp *vp, const float s[3][3], const float col[3][3], int two_sided, const float *iris_c, float iris_r)
{
    float area = (s[1][0] - s[0][0]) * (s[2][1] - s[0][1]) - (s[1][1] - s[0][1]) * (s[2][0] - s[0][0]);
    if (area == 0 || (!two_sided && area > 0)) return;   /* y points down: counter-clockwise faces have area < 0 */
    int xa = (int)floorf(fminf(s[0][0], fminf(s[1][0], s[2][0]))), xb = (int)ceilf(fmaxf(s[0][0], fmaxf(s[1][0], s[2][0])));
    int ya = (int)floorf(fminf(s[0][1], fminf(s[1][1], s[2][1]))), yb = (int)ceilf(fmaxf(s[0][1], fmaxf(s[1][1], s[2][1])));
    if (xa < 0) xa = 0;
    if (ya < 0) ya = 0;
    if (xb > vp->w - 1) xb = vp->w - 1;
    if (yb > vp->h - 1) yb = vp->h - 1;
    float inv = 1.0f / area;
    for (int y = ya; y <= yb; y++) {
        float py = (float)y + 0.5f;
        for (int x = xa; x <= xb; x++) {
            float px = (float)x + 0.5f;
            float w0 = ((s[1][0] - px) * (s[2][1] - py) - (s[1][1] - py) * (s[2][0] - px)) * inv;
            float w1 = ((s[2][0] - px) * (s[0][1] - py) - (s[2][1] - py) * (s[0][0] - px)) * inv;
            float w2 = 1.0f - w0 - w1;
            if (w0 < 0 || w1 < 0 || w2 < 0) continue;
            float z = w0 * s[0][2] + w1 * s[1][2] + w2 * s[2][2];
            float *zb = vp->z + (long)y * vp->w + x;
            if (z <= *zb) continue;
            *zb = z;
            float c[3];
            for (int k = 0; k < 3; k++) c[k] = w0 * col[0][k] + w1 * col[1][k] + w2 * col[2][k];
            if (iris_c) {
                float dx = px - iris_c[0], dy = py - iris_c[1], d2 = dx * dx + dy * dy;
                if (d2 < iris_r * iris_r * 0.16f) memcpy(c, pupil, sizeof c);
                else if (d2 < iris_r * iris_r) memcpy(c, iris, sizeof c);
            }
            uint8_t *p = vp->im->rgb + (long)(vp->y0 + y) * vp->im->stride + (vp->x0 + x) * 3;
            for (int k = 0; k < 3; k++) p[k] = (uint8_t)(c[k] < 0 ? 0 : c[k] > 255 ? 255 : c[k] + 0.5f);
        }
    }
}

static float lambert(const float *n)
{
    float d = n[0] * light[0] + n[1] * light[1] + n[2] * light[2];
    return 0.32f + 0.68f * (d > 0 ? d : 0);
}

int pv_render(struct pv_ctx *c, struct pv_image *im, int x0, int y0, int w, int h, const float *v, const struct pv_view *vw)
{
    if (x0 < 0 || y0 < 0 || w <= 0 || h <= 0 || x0 + w > im->w || y0 + h > im->h || (long)w * h > PV_MAX_PIXELS) return -EINVAL;
    const int nv = c->nv;
    float mn[2] = { 1e30f, 1e30f }, mx[2] = { -1e30f, -1e30f };
    for (int i = 0; i < nv; i++) {
        float r[3];
        rotate(vw, v + i * 3, r);
        memcpy(c->sx + i * 3, r, sizeof r);
        for (int k = 0; k < 2; k++) { mn[k] = fminf(mn[k], r[k]); mx[k] = fmaxf(mx[k], r[k]); }
    }
    float mmpp = vw->mm_per_px, cx = vw->cx_mm, cy = vw->cy_mm;
    if (!(mmpp > 0)) {
        mmpp = 1.08f * fmaxf((mx[0] - mn[0]) / (float)w, (mx[1] - mn[1]) / (float)h);
        cx = 0.5f * (mn[0] + mx[0]);
        cy = 0.5f * (mn[1] + mx[1]);
    }
    /* vertex normals of the rotated mesh (area-weighted) */
    memset(c->nrm, 0, sizeof(float) * 3 * (size_t)nv);
    for (int t = 0; t < c->ntri; t++) {
        const uint16_t *f = c->tri + t * 3;
        const float *a = c->sx + f[0] * 3, *b = c->sx + f[1] * 3, *d = c->sx + f[2] * 3;
        float e1[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] }, e2[3] = { d[0] - a[0], d[1] - a[1], d[2] - a[2] };
        float n[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0] };
        for (int q = 0; q < 3; q++)
            for (int k = 0; k < 3; k++) c->nrm[f[q] * 3 + k] += n[k];
    }
    for (int i = 0; i < nv; i++) {
        float *n = c->nrm + i * 3, l = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (l > 0) for (int k = 0; k < 3; k++) n[k] /= l;
        c->shade[i] = lambert(n);
    }
    classify_holes(c, v);
    /* hole centroids (extra projected vertices nv + h), set back along -z */
    for (int hh = 0; hh < c->nholes; hh++) {
        float p[3] = { 0, 0, 0 };
        for (int k = 0; k < c->hole[hh].n; k++)
            for (int q = 0; q < 3; q++) p[q] += v[c->loop[c->hole[hh].first + k] * 3 + q];
        for (int q = 0; q < 3; q++) p[q] /= (float)c->hole[hh].n;
        p[2] -= c->hole[hh].kind == PV_HOLE_MOUTH ? 4.0f : 1.5f;
        rotate(vw, p, c->sx + (nv + hh) * 3);
    }
    /* to screen: x right, y down, depth = rotated z */
    for (int i = 0; i < nv + c->nholes; i++) {
        float *s = c->sx + i * 3;
        s[0] = 0.5f * (float)w + (s[0] - cx) / mmpp;
        s[1] = 0.5f * (float)h - (s[1] - cy) / mmpp;
    }
    for (long i = 0; i < (long)w * h; i++) c->zbuf[i] = -1e30f;
    struct vp vp = { im, x0, y0, w, h, c->zbuf };
    for (int t = 0; t < c->ntri; t++) {
        const uint16_t *f = c->tri + t * 3;
        float s[3][3], col[3][3], fl = 0;
        for (int q = 0; q < 3; q++) { memcpy(s[q], c->sx + f[q] * 3, sizeof s[q]); fl += c->shade[f[q]] / 3.0f; }
        int is_lip = c->lip[t];
        for (int q = 0; q < 3; q++)
            for (int k = 0; k < 3; k++)
                col[q][k] = (is_lip ? lip[k] : c->albedo[f[q] * 3 + k]) * (vw->flat ? fl : c->shade[f[q]]);
        fill_tri(&vp, (const float (*)[3])s, (const float (*)[3])col, !vw->cull_back, NULL, 0);
    }
    for (int hh = 0; hh < c->nholes; hh++) {
        int n = c->hole[hh].n, mouth = c->hole[hh].kind == PV_HOLE_MOUTH;
        const float *cen = c->sx + (nv + hh) * 3;
        /* iris diameter: 40% of the eye's width on screen */
        float xa = 1e30f, xb = -1e30f, ya = 1e30f, yb = -1e30f;
        for (int k = 0; k < n; k++) {
            const float *s0 = c->sx + c->loop[c->hole[hh].first + k] * 3;
            xa = fminf(xa, s0[0]);
            xb = fmaxf(xb, s0[0]);
            ya = fminf(ya, s0[1]);
            yb = fmaxf(yb, s0[1]);
        }
        float ir = fminf(0.2f * (xb - xa), 0.5f * (yb - ya));   /* a closing lid hides the iris */
        /* Eye aperture (hole area as the h/w of an ellipse: 0.23 open, 0.05 at AU45 = 1). The lids
         * between the landmark control points and the corners never quite meet on this coarse
         * mesh, so an eye below 0.11 fades to lid colour and is drawn closed at 0.06. */
        float area = 0;   /* shoelace: the corners' height difference does not count as opening */
        for (int k = 0; k < n; k++) {
            const float *p0 = c->sx + c->loop[c->hole[hh].first + k] * 3, *p1 = c->sx + c->loop[c->hole[hh].first + (k + 1) % n] * 3;
            area += p0[0] * p1[1] - p1[0] * p0[1];
        }
        float open = fabsf(0.5f * area) / (0.785f * fmaxf((xb - xa) * (xb - xa), 1e-3f));   /* = h/w of an ellipse */
        float t = mouth ? 1.0f : fminf(fmaxf((open - 0.06f) / 0.05f, 0.0f), 1.0f);
        if (t < 0.5f) ir = 0;
        for (int k = 0; k < n; k++) {
            int a = c->loop[c->hole[hh].first + k], b = c->loop[c->hole[hh].first + (k + 1) % n];
            float s[3][3], col[3][3];
            memcpy(s[0], c->sx + a * 3, sizeof s[0]);
            memcpy(s[1], c->sx + b * 3, sizeof s[1]);
            memcpy(s[2], cen, sizeof s[2]);
            /* a fan lies 1.5 mm behind the surface, so where a concave border makes it overlap
             * the lips or lids the surface wins the depth test */
            for (int q = 0; q < 3; q++) s[q][2] -= 1.5f;
            for (int q = 0; q < 3; q++)
                for (int kk = 0; kk < 3; kk++)
                    col[q][kk] = mouth ? (q == 2 ? mouth_deep[kk] : lip_in[kk])
                                       : t * sclera[kk] * (q == 2 ? 1.0f : 0.82f) + (1 - t) * lid[kk];
            fill_tri(&vp, (const float (*)[3])s, (const float (*)[3])col, 1, mouth ? NULL : cen, ir);
        }
    }
    if (vw->show_landmarks && vw->lm)
        for (int k = 0; k < vw->n_lm; k++) {
            const float *s = c->sx + vw->lm[k] * 3;
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    int x = (int)s[0] + dx, y = (int)s[1] + dy;
                    if (x < 0 || y < 0 || x >= w || y >= h) continue;
                    uint8_t *p = im->rgb + (long)(y0 + y) * im->stride + (x0 + x) * 3;
                    p[0] = 40; p[1] = 220; p[2] = 90;
                }
        }
    return 0;
}

int pv_render_q10(struct pv_ctx *c, struct pv_image *im, int x0, int y0, int w, int h, const int32_t *v, const struct pv_view *vw)
{
    for (int i = 0; i < c->nv * 3; i++) c->vf[i] = (float)v[i] * (1.0f / 1024.0f);
    return pv_render(c, im, x0, y0, w, h, c->vf, vw);
}

void pv_view_fit(struct pv_view *vw, const struct pv_ctx *c, const int32_t *v, int w, int h, float yaw_deg)
{
    memset(vw, 0, sizeof *vw);
    vw->yaw_deg = yaw_deg;
    float mn[2] = { 1e30f, 1e30f }, mx[2] = { -1e30f, -1e30f };
    for (int i = 0; i < c->nv; i++) {
        float p[3] = { v[i * 3] / 1024.0f, v[i * 3 + 1] / 1024.0f, v[i * 3 + 2] / 1024.0f }, r[3];
        rotate(vw, p, r);
        for (int k = 0; k < 2; k++) { mn[k] = fminf(mn[k], r[k]); mx[k] = fmaxf(mx[k], r[k]); }
    }
    /* 15% margin, so a dropped jaw (12 mm) stays inside */
    vw->mm_per_px = 1.15f * fmaxf((mx[0] - mn[0]) / (float)w, (mx[1] - mn[1]) / (float)h);
    vw->cx_mm = 0.5f * (mn[0] + mx[0]);
    vw->cy_mm = 0.5f * (mn[1] + mx[1]) - 0.04f * (mx[1] - mn[1]);
}

static float seg_dist(const float *p, const float *a, const float *b)
{
    float ab[2] = { b[0] - a[0], b[1] - a[1] }, ap[2] = { p[0] - a[0], p[1] - a[1] };
    float l2 = ab[0] * ab[0] + ab[1] * ab[1], t = l2 > 0 ? (ap[0] * ab[0] + ap[1] * ab[1]) / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    float dx = ap[0] - t * ab[0], dy = ap[1] - t * ab[1];
    return sqrtf(dx * dx + dy * dy);
}

/* Even-odd rule over the outer lip polygon 48..59 (xy of the neutral). */
static int in_lips(const float (*P)[2], const float *p)
{
    int inside = 0;
    for (int k = 48; k < 60; k++) {
        const float *a = P[k], *b = P[k == 59 ? 48 : k + 1];
        if ((a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])) inside = !inside;
    }
    return inside;
}

void pv_ctx_paint(struct pv_ctx *c, const int32_t *v, const uint16_t *lm, int n_lm)
{
    if (n_lm != 68) return;
    float P[68][2];
    for (int k = 0; k < 68; k++) { P[k][0] = v[lm[k] * 3] / 1024.0f; P[k][1] = v[lm[k] * 3 + 1] / 1024.0f; }
    for (int i = 0; i < c->nv; i++) {
        float p[2] = { v[i * 3] / 1024.0f, v[i * 3 + 1] / 1024.0f }, db = 1e30f;
        for (int side = 0; side < 2; side++)
            for (int k = 17 + 5 * side; k < 21 + 5 * side; k++) db = fminf(db, seg_dist(p, P[k], P[k + 1]));
        float wb = db < 2.5f ? 1.0f : db < 4.5f ? (4.5f - db) / 2.0f : 0.0f;
        for (int k = 0; k < 3; k++) c->albedo[i * 3 + k] = skin[k] * (1 - wb) + brow[k] * wb;
    }
    /* a lip triangle has its corners, edge midpoints and centroid inside the polygon, so no lip
     * colour spills past the concave corners of the mouth */
    for (int t = 0; t < c->ntri; t++) {
        const uint16_t *f = c->tri + t * 3;
        float q[3][2], m[2] = { 0, 0 };
        int ok = 1;
        for (int j = 0; j < 3; j++) {
            q[j][0] = v[f[j] * 3] / 1024.0f;
            q[j][1] = v[f[j] * 3 + 1] / 1024.0f;
            m[0] += q[j][0] / 3;
            m[1] += q[j][1] / 3;
            ok = ok && in_lips((const float (*)[2])P, q[j]);
        }
        ok = ok && in_lips((const float (*)[2])P, m);
        for (int j = 0; j < 3 && ok; j++) {
            float e[2] = { 0.5f * (q[j][0] + q[(j + 1) % 3][0]), 0.5f * (q[j][1] + q[(j + 1) % 3][1]) };
            ok = in_lips((const float (*)[2])P, e);
        }
        c->lip[t] = (uint8_t)ok;
    }
}

/* SPDX-License-Identifier: Apache-2.0 */
/* pose.c — parameters, the depth lift with occlusion marking, and the stage entry (pose.h). */
#include "pose/pose.h"
#include <errno.h>
#include <string.h>

void pose_params_default(struct pose_params *p)
{
    memset(p, 0, sizeof *p);
    p->depth_radius = 2;
    p->z_min_mm = AVB_DEPTH_MIN_MM; /* the trusted depth range (core/view.h) */
    p->z_max_mm = AVB_DEPTH_MAX_MM;
    p->gate_mm = 70;    /* nose tip to eye corner ~30 mm; far-side eye at 40 deg yaw ~30 mm more */
    p->resid_mm = 15;
    p->occl_mm = 40;    /* jaw contour: the cheek seen in front of the 3D jaw vertex, up to ~20 mm */
    p->off_mm = 50;     /* a contour point over the background is hundreds of mm behind */
    p->min_points = 12;
    p->pnp_iters = 10;
    p->refine_iters = 3;
    p->depth_w_q15 = 8192; /* a 4 mm (x fx/Z) depth residual weighs like a 2 px one */
    /* Jaw contour 0.25: a 2D contour point is where the cheek turns away, its depth is the visible
     * surface in front of the 3D jaw vertex. Inner lips 0.5: they border the mouth opening. */
    for (int i = 0; i < POSE_POINTS; i++) p->weight_q15[i] = i <= 16 ? 8192 : i >= 60 ? 16384 : Q15_MAX;
}

void pose_camera_kinect(struct pose_camera *c)
{
    c->fx_q8 = 525 * 256;
    c->fy_q8 = 525 * 256;
    c->cx_q8 = 81792; /* 319.5 px */
    c->cy_q8 = 61312; /* 239.5 px */
}

/* Median (mm Q4) of the valid readings of the window, 0 when fewer than a third are valid. */
static int32_t window_median_q4(const struct pose_params *p, const struct avb_depth *d, int u, int v)
{
    uint16_t buf[(2 * POSE_MAX_RADIUS + 1) * (2 * POSE_MAX_RADIUS + 1)];
    int n = 0, r = p->depth_radius, total = (2 * r + 1) * (2 * r + 1);
    for (int y = v - r; y <= v + r; y++) {
        if (y < 0 || y >= d->h) continue;
        const uint16_t *row = d->mm + (size_t)y * (size_t)d->stride;
        for (int x = u - r; x <= u + r; x++) {
            if (x < 0 || x >= d->w) continue;
            uint16_t z = row[x];
            if (z < p->z_min_mm || z > p->z_max_mm) continue;
            int k = n++;
            while (k > 0 && buf[k - 1] > z) { buf[k] = buf[k - 1]; k--; }
            buf[k] = z;
        }
    }
    if (n == 0 || n * 3 < total) return 0;
    return n & 1 ? buf[n / 2] * 16 : (buf[n / 2 - 1] + buf[n / 2]) * 8;
}

static int32_t median_i32(int32_t *v, int n)
{
    for (int i = 1; i < n; i++) {
        int32_t x = v[i];
        int k = i;
        while (k > 0 && v[k - 1] > x) { v[k] = v[k - 1]; k--; }
        v[k] = x;
    }
    return n & 1 ? v[n / 2] : (int32_t)(((int64_t)v[n / 2 - 1] + v[n / 2]) / 2);
}

int pose_lift(const struct pose_params *p, const struct pose_camera *c, const struct lm_px_q8 *pts,
              const struct avb_depth *d, struct pose_result *out)
{
    if (!p || !c || !pts || !out || p->depth_radius < 0 || p->depth_radius > POSE_MAX_RADIUS || c->fx_q8 <= 0 ||
        c->fy_q8 <= 0)
        return -EINVAL;
    memset(out->pt_mm_q4, 0, sizeof out->pt_mm_q4);
    memset(out->flags, 0, sizeof out->flags);
    out->face_z_mm_q4 = 0;
    if (!d || !d->mm) return 0;
    if (d->w < 1 || d->h < 1 || d->stride < d->w) return -EINVAL;
    int32_t zs[POSE_POINTS], inner[POSE_POINTS], all[POSE_POINTS]; /* inner: the upper face */
    int n_inner = 0, n_all = 0;
    for (int i = 0; i < POSE_POINTS; i++) {
        int u = (int)avb_rshift_round(pts[i].x, 8), v = (int)avb_rshift_round(pts[i].y, 8);
        zs[i] = window_median_q4(p, d, u, v);
        if (!zs[i]) continue;
        out->flags[i] |= POSE_PT_DEPTH;
        out->pt_mm_q4[i][0] = avb_sat_i32(avb_div_round(((int64_t)pts[i].x - c->cx_q8) * zs[i], c->fx_q8));
        out->pt_mm_q4[i][1] = avb_sat_i32(avb_div_round(((int64_t)pts[i].y - c->cy_q8) * zs[i], c->fy_q8));
        out->pt_mm_q4[i][2] = zs[i];
        all[n_all++] = zs[i];
        if (i >= 17 && i <= 47) inner[n_inner++] = zs[i]; /* brows, nose, eyes */
    }
    if (!n_all) return 0;
    out->face_z_mm_q4 = n_inner ? median_i32(inner, n_inner) : median_i32(all, n_all);
    int good = 0;
    int32_t gate = p->gate_mm * 16;
    for (int i = 0; i < POSE_POINTS; i++) {
        if (!(out->flags[i] & POSE_PT_DEPTH)) continue;
        int32_t dz = zs[i] - out->face_z_mm_q4;
        if (dz < -gate) out->flags[i] |= POSE_PT_OCCLUDED;
        else if (dz > gate) out->flags[i] |= POSE_PT_OFF_SURFACE;
        else good++;
    }
    return good;
}

static int fill_angles(struct pose_result *out)
{
    pose_euler(out->r_q30, &out->yaw_q16, &out->pitch_q16, &out->roll_q16);
    return 0;
}

#define NOT_SEEN (POSE_PT_OCCLUDED | POSE_PT_OFF_SURFACE)

/* (R m + t)[k] of model point i, mm_q4. */
static int64_t model_cam(const struct pose_model *m, const struct pose_result *out, int i, int k)
{
    return avb_rshift_round((int64_t)out->r_q30[k][0] * m->pt_mm_q4[i][0] + (int64_t)out->r_q30[k][1] * m->pt_mm_q4[i][1] +
                            (int64_t)out->r_q30[k][2] * m->pt_mm_q4[i][2], 30) + out->t_mm_q4[k];
}

/* Visibility against the fitted face (step 6 of pose.h): measured depth more than occl_mm in front
 * of the fitted model point and in front of the face's nearest fitted point is an occluder, more
 * than off_mm behind it is the background beside the face; no reading on a face that has depth
 * counts as occluded (nothing can be said there). */
static void classify(const struct pose_model *m, const struct pose_params *p, struct pose_result *out)
{
    if (!out->face_z_mm_q4) return;
    int64_t occl = (int64_t)p->occl_mm * 16, off = (int64_t)p->off_mm * 16, zfit[POSE_POINTS], front = INT64_MAX;
    for (int i = 0; i < POSE_POINTS; i++) {
        zfit[i] = model_cam(m, out, i, 2);
        if (zfit[i] < front) front = zfit[i];
    }
    for (int i = 0; i < POSE_POINTS; i++) {
        uint8_t f = out->flags[i] & (uint8_t)~NOT_SEEN;
        if (!(f & POSE_PT_DEPTH)) f |= POSE_PT_OCCLUDED;
        else {
            int64_t z = out->pt_mm_q4[i][2], dz = z - zfit[i];
            if (dz < -occl && z < front) f |= POSE_PT_OCCLUDED;
            else if (dz > off) f |= POSE_PT_OFF_SURFACE;
        }
        if (f & NOT_SEEN) f &= (uint8_t)~POSE_PT_OUTLIER;
        out->flags[i] = f;
    }
}

/* The end of both methods: the n points of weight w > 0 marked used, then classify and the angles. */
static int finish(const struct pose_model *m, const struct pose_params *p, int method, const q15_t *w, int n,
                  struct pose_result *out)
{
    out->method = method;
    for (int i = 0; i < POSE_POINTS; i++)
        if (w[i] > 0) out->flags[i] |= POSE_PT_USED;
    out->n_used = n;
    classify(m, p, out);
    return fill_angles(out);
}

int pose_estimate(const struct pose_model *m, const struct pose_params *p, const struct pose_camera *c,
                  const struct lm_px_q8 *pts, const struct avb_depth *d, struct pose_result *out)
{
    if (!m || !out) return -EINVAL;
    int rc = pose_lift(p, c, pts, d, out);
    if (rc < 0) return rc;
    out->method = POSE_NONE;
    q15_t w[POSE_POINTS];
    int n = 0;
    for (int i = 0; i < POSE_POINTS; i++) {
        int ok = (out->flags[i] & POSE_PT_DEPTH) && !(out->flags[i] & NOT_SEEN);
        w[i] = ok ? p->weight_q15[i] : 0;
        if (w[i] > 0) n++;
    }
    if (n >= p->min_points) {
        rc = pose_kabsch(m->pt_mm_q4, out->pt_mm_q4, w, POSE_POINTS, out->r_q30, out->t_mm_q4, &out->rms_q8);
        if (!rc) {
            /* Second pass: points off the fitted model by more than resid_mm are outliers (the
             * landmark or the face shape misfits the rigid model) and the fit is repeated without
             * them (the first fit is kept if too few would remain). */
            int64_t lim = (int64_t)p->resid_mm * 16;
            q15_t w2[POSE_POINTS];
            int n2 = n;
            for (int i = 0; i < POSE_POINTS; i++) {
                w2[i] = w[i];
                if (w[i] <= 0) continue;
                int64_t d2 = 0;
                for (int k = 0; k < 3; k++) {
                    int64_t e = model_cam(m, out, i, k) - out->pt_mm_q4[i][k];
                    d2 += e * e;
                }
                if (d2 > lim * lim) { w2[i] = 0; n2--; }
            }
            if (n2 < n && n2 >= p->min_points &&
                !pose_kabsch(m->pt_mm_q4, out->pt_mm_q4, w2, POSE_POINTS, out->r_q30, out->t_mm_q4, &out->rms_q8)) {
                for (int i = 0; i < POSE_POINTS; i++)
                    if (w[i] > 0 && w2[i] == 0) out->flags[i] |= POSE_PT_OUTLIER;
                for (int i = 0; i < POSE_POINTS; i++) w[i] = w2[i];
                n = n2;
            }
            if (p->refine_iters > 0) {
                /* 2D: every landmark not behind an occluder; outliers at a quarter of their weight */
                q15_t w2d[POSE_POINTS], wz[POSE_POINTS];
                for (int i = 0; i < POSE_POINTS; i++) {
                    uint8_t f = out->flags[i];
                    w2d[i] = (f & POSE_PT_OCCLUDED) ? 0 : (f & POSE_PT_OUTLIER) ? p->weight_q15[i] / 4 : p->weight_q15[i];
                    wz[i] = w[i] > 0 ? (q15_t)avb_rshift_round((int32_t)w[i] * p->depth_w_q15, 15) : 0;
                }
                q30_t r0[3][3];
                mm_q4 t0[3];
                memcpy(r0, out->r_q30, sizeof r0);
                memcpy(t0, out->t_mm_q4, sizeof t0);
                if (pose_refine(m->pt_mm_q4, pts, w2d, out->pt_mm_q4, wz, POSE_POINTS, c, p->refine_iters, r0, t0) == 0) {
                    memcpy(out->r_q30, r0, sizeof r0);
                    memcpy(out->t_mm_q4, t0, sizeof t0);
                }
            }
            return finish(m, p, POSE_KABSCH, w, n, out);
        }
    }
    /* PnP: every landmark that depth does not show behind an occluder. */
    n = 0;
    for (int i = 0; i < POSE_POINTS; i++) {
        w[i] = (out->flags[i] & POSE_PT_OCCLUDED) ? 0 : p->weight_q15[i];
        if (w[i] > 0) n++;
    }
    rc = pose_pnp(m->pt_mm_q4, pts, w, POSE_POINTS, c, p->pnp_iters, out->r_q30, out->t_mm_q4, &out->rms_q8);
    if (rc) return rc;
    return finish(m, p, POSE_PNP, w, n, out);
}

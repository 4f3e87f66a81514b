/* SPDX-License-Identifier: Apache-2.0 */
/* pose_pnp.c — pose from 2D landmarks alone: scaled-orthographic start, then Gauss-Newton on the
 * weighted reprojection error, all in fixed point (pose.h has the method, pose_la.h the solver). */
#include <errno.h>
#include "pose/pose.h"
#include "pose/pose_la.h"

#define INV_SQRT2_Q30 759250125 /* round(2^30 / sqrt(2)) */
#define MIN_Z_Q8 (16 * 256)      /* a point nearer than 16 mm ends the fit (-ERANGE) */
#define MAX_STEP_Q24 (8388608)   /* rotation steps are clipped to 0.5 rad per iteration */

static int64_t i64abs(int64_t v) { return v < 0 ? -v : v; }

/* v / |v| in Q30 for a vector whose entries are below 2^30 in magnitude. */
static int unit_q30(const int64_t v[3], int64_t out[3])
{
    uint64_t ss = 0;
    for (int k = 0; k < 3; k++) ss += (uint64_t)(v[k] * v[k]);
    uint64_t n = avb_isqrt64(ss);
    if (n == 0) return -ERANGE;
    for (int k = 0; k < 3; k++) out[k] = avb_div_round(v[k] * (1LL << 30), (int64_t)n);
    return 0;
}

/* Weak-perspective start: affine fit of the centred image points to the centred model, rows
 * scaled by 1/f, symmetrically orthonormalised; depth from the mean row length. */
static int pnp_start(const mm_q4 (*model)[3], const struct lm_px_q8 *pts, const q15_t *w, int n,
                     const struct pose_camera *c, q30_t r[3][3], int64_t t_q8[3])
{
    int64_t sw = 0, cm[3] = { 0 }, cu = 0, cv = 0;
    for (int i = 0; i < n; i++) {
        if (w[i] <= 0) continue;
        sw += w[i];
        for (int k = 0; k < 3; k++) cm[k] += (int64_t)w[i] * model[i][k];
        cu += (int64_t)w[i] * pts[i].x;
        cv += (int64_t)w[i] * pts[i].y;
    }
    for (int k = 0; k < 3; k++) cm[k] = avb_div_round(cm[k] * 16, sw); /* mm Q8 */
    cu = avb_div_round(cu, sw);
    cv = avb_div_round(cv, sw);
    int64_t a[9] = { 0 }, bu[3] = { 0 }, bv[3] = { 0 };
    for (int i = 0; i < n; i++) {
        if (w[i] <= 0) continue;
        int64_t m[3], wm[3], du = pts[i].x - cu, dv = pts[i].y - cv;
        for (int k = 0; k < 3; k++) m[k] = (int64_t)model[i][k] * 16 - cm[k];
        for (int k = 0; k < 3; k++) wm[k] = avb_rshift_round(w[i] * m[k], 15);
        for (int j = 0; j < 3; j++) {
            for (int k = 0; k < 3; k++) a[j * 3 + k] += wm[j] * m[k]; /* Q16 mm^2 */
            bu[j] += wm[j] * du;                                     /* Q16 mm px */
            bv[j] += wm[j] * dv;
        }
    }
    int64_t mu[3], mv[3]; /* px per mm, Q24 */
    if (pla_solve(3, a, bu, 24, mu) || pla_solve(3, a, bv, 24, mv)) return -ERANGE;
    int64_t p[3], q[3]; /* rows / f: 1/mm, Q32 */
    for (int k = 0; k < 3; k++) {
        p[k] = avb_div_round(mu[k] * 65536, c->fx_q8);
        q[k] = avb_div_round(mv[k] * 65536, c->fy_q8);
        if (i64abs(p[k]) >= (1LL << 30) || i64abs(q[k]) >= (1LL << 30)) return -ERANGE;
    }
    int64_t pl = 0, ql = 0;
    for (int k = 0; k < 3; k++) { pl += p[k] * p[k]; ql += q[k] * q[k]; }
    pl = avb_isqrt64((uint64_t)pl);
    ql = avb_isqrt64((uint64_t)ql);
    if (pl == 0 || ql == 0) return -ERANGE;
    int64_t z0 = avb_div_round((int64_t)1 << 41, pl + ql); /* 2 / (|p| + |q|), mm Q8 */
    int64_t r0[3], r1[3], cs[3], ds[3], cn[3], dn[3];
    for (int k = 0; k < 3; k++) {
        r0[k] = avb_div_round(p[k] * (1LL << 30), pl);
        r1[k] = avb_div_round(q[k] * (1LL << 30), ql);
        cs[k] = (r0[k] + r1[k]) / 2;
        ds[k] = (r0[k] - r1[k]) / 2;
    }
    if (unit_q30(cs, cn) || unit_q30(ds, dn)) return -ERANGE;
    for (int k = 0; k < 3; k++) {
        r[0][k] = (q30_t)avb_rshift_round((cn[k] + dn[k]) * INV_SQRT2_Q30, 30);
        r[1][k] = (q30_t)avb_rshift_round((cn[k] - dn[k]) * INV_SQRT2_Q30, 30);
    }
    r[2][0] = (q30_t)avb_rshift_round((int64_t)r[0][1] * r[1][2] - (int64_t)r[0][2] * r[1][1], 30);
    r[2][1] = (q30_t)avb_rshift_round((int64_t)r[0][2] * r[1][0] - (int64_t)r[0][0] * r[1][2], 30);
    r[2][2] = (q30_t)avb_rshift_round((int64_t)r[0][0] * r[1][1] - (int64_t)r[0][1] * r[1][0], 30);
    int64_t xc[3] = { avb_div_round((cu - c->cx_q8) * z0, c->fx_q8), avb_div_round((cv - c->cy_q8) * z0, c->fy_q8), z0 };
    for (int k = 0; k < 3; k++)
        t_q8[k] = xc[k] - avb_rshift_round(r[k][0] * cm[0] + r[k][1] * cm[1] + r[k][2] * cm[2], 30);
    return 0;
}

/* Gauss-Newton from (r, t): reprojection residuals of the points with w > 0 and, when meas is
 * given, depth residuals (meas z - model z, scaled by fx/Z into pixels) of the points with wz > 0.
 * cost: the weighted sum of squared reprojection residuals, px Q8 squared x Q15. */
static int gn_loop(const mm_q4 (*model)[3], const struct lm_px_q8 *pts, const q15_t *w, const mm_q4 (*meas)[3],
                   const q15_t *wz, int n, const struct pose_camera *c, int iters, q30_t r[3][3], int64_t t[3],
                   int64_t *cost_out)
{
    int rc;
    int64_t cost = 0;
    for (int it = 0; it <= iters; it++) {
        int64_t a[36] = { 0 }, b[6] = { 0 };
        cost = 0;
        for (int i = 0; i < n; i++) {
            int zi = meas && wz[i] > 0;
            if (w[i] <= 0 && !zi) continue;
            int64_t m[3] = { (int64_t)model[i][0] * 16, (int64_t)model[i][1] * 16, (int64_t)model[i][2] * 16 }, y[3], x[3];
            for (int k = 0; k < 3; k++) {
                y[k] = avb_rshift_round(r[k][0] * m[0] + r[k][1] * m[1] + r[k][2] * m[2], 30);
                x[k] = y[k] + t[k];
            }
            if (x[2] < MIN_Z_Q8 || i64abs(x[0]) > (1LL << 30) || i64abs(x[1]) > (1LL << 30)) return -ERANGE;
            int64_t res[2] = { pts[i].x - (c->cx_q8 + avb_div_round(c->fx_q8 * x[0], x[2])),
                               pts[i].y - (c->cy_q8 + avb_div_round(c->fy_q8 * x[1], x[2])) };
            for (int d = 0; d < 2; d++) {
                if (res[d] > (1 << 18)) res[d] = 1 << 18;
                if (res[d] < -(1 << 18)) res[d] = -(1 << 18);
                if (w[i] > 0) cost += res[d] * res[d] * w[i];
            }
            if (it == iters) continue;
            /* g = d(pixel)/d(X), px per mm, Q12; rows u (gx, 0, gz) and v (0, gy, gz). */
            int64_t gu = avb_div_round((int64_t)c->fx_q8 * 4096, x[2]);
            int64_t gv = avb_div_round((int64_t)c->fy_q8 * 4096, x[2]);
            /* rows: u, v (reprojection, g = d pixel / d X) and the depth row (z_meas - Z) fx / Z with
             * g = (0, 0, fx/Z); px per mm, Q12 */
            int64_t g[3][3] = { { gu, 0, avb_div_round(-gu * x[0], x[2]) }, { 0, gv, avb_div_round(-gv * x[1], x[2]) },
                                { 0, 0, gu } };
            int64_t rv[3] = { res[0], res[1], 0 }, wv[3] = { w[i], w[i], 0 };
            if (zi) {
                rv[2] = avb_rshift_round(((int64_t)meas[i][2] * 16 - x[2]) * gu, 12);
                if (rv[2] > (1 << 18)) rv[2] = 1 << 18;
                if (rv[2] < -(1 << 18)) rv[2] = -(1 << 18);
                wv[2] = wz[i];
            }
            for (int d = 0; d < 3; d++) {
                if (wv[d] <= 0) continue;
                int64_t j[6]; /* d pixel / d (omega rad, t mm), Q12 */
                j[0] = avb_rshift_round(-g[d][1] * y[2] + g[d][2] * y[1], 8);
                j[1] = avb_rshift_round(g[d][0] * y[2] - g[d][2] * y[0], 8);
                j[2] = avb_rshift_round(-g[d][0] * y[1] + g[d][1] * y[0], 8);
                j[3] = g[d][0];
                j[4] = g[d][1];
                j[5] = g[d][2];
                for (int p = 0; p < 6; p++) {
                    int64_t wj = avb_rshift_round(wv[d] * j[p], 15);
                    for (int q = 0; q < 6; q++) a[p * 6 + q] += wj * j[q]; /* Q24 */
                    b[p] += wj * rv[d];                                  /* Q20 */
                }
            }
        }
        if (it == iters) break;
        int64_t dlt[6]; /* Q24 rad / mm */
        rc = pla_solve(6, a, b, 28, dlt);
        if (rc) return rc;
        for (int k = 0; k < 3; k++) {
            if (dlt[k] > MAX_STEP_Q24) dlt[k] = MAX_STEP_Q24;
            if (dlt[k] < -MAX_STEP_Q24) dlt[k] = -MAX_STEP_Q24;
        }
        /* R <- R(dq) R with dq = (1, omega / 2). */
        q30_t dq[4] = { Q30_ONE, (q30_t)(dlt[0] * 32), (q30_t)(dlt[1] * 32), (q30_t)(dlt[2] * 32) }, rd[3][3], rn[3][3];
        if (pla_quat_normalise(dq)) return -ERANGE;
        pla_quat_to_r(dq, rd);
        for (int p = 0; p < 3; p++)
            for (int q = 0; q < 3; q++)
                rn[p][q] = avb_sat_i32(avb_rshift_round((int64_t)rd[p][0] * r[0][q] + (int64_t)rd[p][1] * r[1][q] +
                                                        (int64_t)rd[p][2] * r[2][q], 30));
        for (int p = 0; p < 3; p++)
            for (int q = 0; q < 3; q++) r[p][q] = rn[p][q];
        for (int k = 0; k < 3; k++) t[k] += avb_rshift_round(dlt[3 + k], 16);
    }
    *cost_out = cost;
    return 0;
}

int pose_pnp(const mm_q4 (*model)[3], const struct lm_px_q8 *pts, const q15_t *w, int n,
             const struct pose_camera *c, int iters, q30_t r[3][3], mm_q4 t_mm_q4[3], int32_t *rms_q8)
{
    if (!model || !pts || !w || !c || !r || !t_mm_q4 || n < 1 || n > POSE_POINTS || iters < 0 || iters > 100 ||
        c->fx_q8 <= 0 || c->fy_q8 <= 0)
        return -EINVAL;
    int used = 0;
    int64_t sw = 0;
    for (int i = 0; i < n; i++)
        if (w[i] > 0) { used++; sw += w[i]; }
    if (used < 6) return -ERANGE;
    int64_t t[3];
    int rc = pnp_start(model, pts, w, n, c, r, t);
    if (rc) return rc;
    int64_t cost = 0;
    rc = gn_loop(model, pts, w, NULL, NULL, n, c, iters, r, t, &cost);
    if (rc) return rc;
    for (int k = 0; k < 3; k++) t_mm_q4[k] = avb_sat_i32(avb_rshift_round(t[k], 4));
    if (rms_q8) *rms_q8 = (int32_t)avb_isqrt64((uint64_t)avb_div_round(cost, 2 * sw));
    return 0;
}

int pose_refine(const mm_q4 (*model)[3], const struct lm_px_q8 *pts, const q15_t *w, const mm_q4 (*meas)[3],
                const q15_t *wz, int n, const struct pose_camera *c, int iters, q30_t r[3][3], mm_q4 t_mm_q4[3])
{
    if (!model || !pts || !w || !c || !r || !t_mm_q4 || n < 1 || n > POSE_POINTS || iters < 0 || iters > 100 ||
        c->fx_q8 <= 0 || c->fy_q8 <= 0 || (meas && !wz))
        return -EINVAL;
    int64_t t[3] = { (int64_t)t_mm_q4[0] * 16, (int64_t)t_mm_q4[1] * 16, (int64_t)t_mm_q4[2] * 16 }, cost;
    q30_t rr[3][3];
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) rr[i][k] = r[i][k];
    int rc = gn_loop(model, pts, w, meas, wz, n, c, iters, rr, t, &cost);
    if (rc) return rc;
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) r[i][k] = rr[i][k];
    for (int k = 0; k < 3; k++) t_mm_q4[k] = avb_sat_i32(avb_rshift_round(t[k], 4));
    return 0;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* ref_pose.c — the double reference of src/pose (ref_pose.h). */
#include "ref_pose.h"
#include <errno.h>
#include <math.h>
#include <string.h>

static void jacobi4(double a[4][4], double v[4][4])
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) v[i][j] = i == j;
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = 0;
        for (int p = 0; p < 3; p++)
            for (int q = p + 1; q < 4; q++) off += a[p][q] * a[p][q];
        if (off < 1e-30) break;
        for (int p = 0; p < 3; p++)
            for (int q = p + 1; q < 4; q++) {
                if (a[p][q] == 0) continue;
                double y = a[p][q], x = (a[q][q] - a[p][p]) / 2;
                if (x < 0) { x = -x; y = -y; }
                double th = 0.5 * atan2(y, x), c = cos(th), s = sin(th);
                for (int k = 0; k < 4; k++) {
                    double u = a[k][p], w = a[k][q];
                    a[k][p] = c * u - s * w;
                    a[k][q] = s * u + c * w;
                }
                for (int k = 0; k < 4; k++) {
                    double u = a[p][k], w = a[q][k];
                    a[p][k] = c * u - s * w;
                    a[q][k] = s * u + c * w;
                }
                for (int k = 0; k < 4; k++) {
                    double u = v[k][p], w = v[k][q];
                    v[k][p] = c * u - s * w;
                    v[k][q] = s * u + c * w;
                }
            }
    }
}

static void quat_to_r(const double q[4], double r[3][3])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    r[0][0] = 1 - 2 * (y * y + z * z); r[0][1] = 2 * (x * y - w * z); r[0][2] = 2 * (x * z + w * y);
    r[1][0] = 2 * (x * y + w * z); r[1][1] = 1 - 2 * (x * x + z * z); r[1][2] = 2 * (y * z - w * x);
    r[2][0] = 2 * (x * z - w * y); r[2][1] = 2 * (y * z + w * x); r[2][2] = 1 - 2 * (x * x + y * y);
}

int ref_kabsch(const double (*m)[3], const double (*p)[3], const double *w, int n, double r[3][3], double t[3])
{
    double sw = 0, cm[3] = { 0 }, cp[3] = { 0 }, s[3][3] = { { 0 } };
    for (int i = 0; i < n; i++) {
        if (w[i] <= 0) continue;
        sw += w[i];
        for (int k = 0; k < 3; k++) { cm[k] += w[i] * m[i][k]; cp[k] += w[i] * p[i][k]; }
    }
    if (sw <= 0) return -ERANGE;
    for (int k = 0; k < 3; k++) { cm[k] /= sw; cp[k] /= sw; }
    for (int i = 0; i < n; i++) {
        if (w[i] <= 0) continue;
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++) s[j][k] += w[i] * (m[i][j] - cm[j]) * (p[i][k] - cp[k]);
    }
    double a[4][4] = {
        { s[0][0] + s[1][1] + s[2][2], s[1][2] - s[2][1], s[2][0] - s[0][2], s[0][1] - s[1][0] },
        { s[1][2] - s[2][1], s[0][0] - s[1][1] - s[2][2], s[0][1] + s[1][0], s[2][0] + s[0][2] },
        { s[2][0] - s[0][2], s[0][1] + s[1][0], -s[0][0] + s[1][1] - s[2][2], s[1][2] + s[2][1] },
        { s[0][1] - s[1][0], s[2][0] + s[0][2], s[1][2] + s[2][1], -s[0][0] - s[1][1] + s[2][2] },
    }, v[4][4];
    jacobi4(a, v);
    int best = 0;
    for (int k = 1; k < 4; k++)
        if (a[k][k] > a[best][best]) best = k;
    double q[4], nq = 0;
    for (int k = 0; k < 4; k++) { q[k] = v[k][best]; nq += q[k] * q[k]; }
    nq = sqrt(nq);
    for (int k = 0; k < 4; k++) q[k] /= nq;
    quat_to_r(q, r);
    for (int k = 0; k < 3; k++) t[k] = cp[k] - (r[k][0] * cm[0] + r[k][1] * cm[1] + r[k][2] * cm[2]);
    return 0;
}

static int chol_solve(int n, double *a, double *b, double *x)
{
    double l[6][6] = { { 0 } }, z[6];
    for (int j = 0; j < n; j++) {
        double s = a[j * n + j] * (1 + 1.0 / (1 << 20));
        for (int k = 0; k < j; k++) s -= l[j][k] * l[j][k];
        if (s <= 0) return -ERANGE;
        l[j][j] = sqrt(s);
        for (int i = j + 1; i < n; i++) {
            double u = a[i * n + j];
            for (int k = 0; k < j; k++) u -= l[i][k] * l[j][k];
            l[i][j] = u / l[j][j];
        }
    }
    for (int i = 0; i < n; i++) {
        double u = b[i];
        for (int k = 0; k < i; k++) u -= l[i][k] * z[k];
        z[i] = u / l[i][i];
    }
    for (int i = n - 1; i >= 0; i--) {
        double u = z[i];
        for (int k = i + 1; k < n; k++) u -= l[k][i] * x[k];
        x[i] = u / l[i][i];
    }
    return 0;
}

static void unit(double v[3]) { double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); for (int k = 0; k < 3; k++) v[k] /= n; }

int ref_gn(const double (*m)[3], const double (*px)[2], const double *w, const double (*meas)[3], const double *wz,
           int n, const double cam[4], int iters, double r[3][3], double t[3])
{
    for (int it = 0; it < iters; it++) {
        double h[36] = { 0 }, g[6] = { 0 }, dl[6];
        for (int i = 0; i < n; i++) {
            int zi = meas && wz[i] > 0;
            if (w[i] <= 0 && !zi) continue;
            double y[3], x[3];
            for (int k = 0; k < 3; k++) { y[k] = r[k][0] * m[i][0] + r[k][1] * m[i][1] + r[k][2] * m[i][2]; x[k] = y[k] + t[k]; }
            if (x[2] < 16) return -ERANGE;
            double res[2] = { px[i][0] - (cam[2] + cam[0] * x[0] / x[2]), px[i][1] - (cam[3] + cam[1] * x[1] / x[2]) };
            double gg[3][3] = { { cam[0] / x[2], 0, -cam[0] * x[0] / (x[2] * x[2]) },
                                { 0, cam[1] / x[2], -cam[1] * x[1] / (x[2] * x[2]) }, { 0, 0, cam[0] / x[2] } };
            double rv[3] = { res[0], res[1], zi ? (meas[i][2] - x[2]) * cam[0] / x[2] : 0 };
            double wv[3] = { w[i], w[i], zi ? wz[i] : 0 };
            for (int dd = 0; dd < 3; dd++) {
                if (wv[dd] <= 0) continue;
                double j[6] = { -gg[dd][1] * y[2] + gg[dd][2] * y[1], gg[dd][0] * y[2] - gg[dd][2] * y[0],
                                -gg[dd][0] * y[1] + gg[dd][1] * y[0], gg[dd][0], gg[dd][1], gg[dd][2] };
                for (int pp = 0; pp < 6; pp++) {
                    for (int qq = 0; qq < 6; qq++) h[pp * 6 + qq] += wv[dd] * j[pp] * j[qq];
                    g[pp] += wv[dd] * j[pp] * rv[dd];
                }
            }
        }
        if (chol_solve(6, h, g, dl)) return -ERANGE;
        for (int k = 0; k < 3; k++) dl[k] = dl[k] > 0.5 ? 0.5 : dl[k] < -0.5 ? -0.5 : dl[k];
        double dq[4] = { 1, dl[0] / 2, dl[1] / 2, dl[2] / 2 }, nq = 0, rd[3][3], rn[3][3];
        for (int k = 0; k < 4; k++) nq += dq[k] * dq[k];
        for (int k = 0; k < 4; k++) dq[k] /= sqrt(nq);
        quat_to_r(dq, rd);
        for (int pp = 0; pp < 3; pp++)
            for (int qq = 0; qq < 3; qq++) rn[pp][qq] = rd[pp][0] * r[0][qq] + rd[pp][1] * r[1][qq] + rd[pp][2] * r[2][qq];
        memcpy(r, rn, sizeof rn);
        for (int k = 0; k < 3; k++) t[k] += dl[3 + k];
    }
    return 0;
}

int ref_pnp(const double (*m)[3], const double (*px)[2], const double *w, int n, const double cam[4], int iters,
            double r[3][3], double t[3])
{
    double sw = 0, cm[3] = { 0 }, cu = 0, cv = 0;
    for (int i = 0; i < n; i++) {
        if (w[i] <= 0) continue;
        sw += w[i];
        for (int k = 0; k < 3; k++) cm[k] += w[i] * m[i][k];
        cu += w[i] * px[i][0];
        cv += w[i] * px[i][1];
    }
    if (sw <= 0) return -ERANGE;
    for (int k = 0; k < 3; k++) cm[k] /= sw;
    cu /= sw;
    cv /= sw;
    double a[9] = { 0 }, bu[3] = { 0 }, bv[3] = { 0 }, mu[3], mv[3];
    for (int i = 0; i < n; i++) {
        if (w[i] <= 0) continue;
        double d[3] = { m[i][0] - cm[0], m[i][1] - cm[1], m[i][2] - cm[2] };
        for (int j = 0; j < 3; j++) {
            for (int k = 0; k < 3; k++) a[j * 3 + k] += w[i] * d[j] * d[k];
            bu[j] += w[i] * d[j] * (px[i][0] - cu);
            bv[j] += w[i] * d[j] * (px[i][1] - cv);
        }
    }
    double a2[9];
    memcpy(a2, a, sizeof a);
    if (chol_solve(3, a, bu, mu) || chol_solve(3, a2, bv, mv)) return -ERANGE;
    double p[3], q[3], pl = 0, ql = 0;
    for (int k = 0; k < 3; k++) { p[k] = mu[k] / cam[0]; q[k] = mv[k] / cam[1]; pl += p[k] * p[k]; ql += q[k] * q[k]; }
    pl = sqrt(pl);
    ql = sqrt(ql);
    double z0 = 2 / (pl + ql), c[3], d[3];
    for (int k = 0; k < 3; k++) { c[k] = p[k] / pl + q[k] / ql; d[k] = p[k] / pl - q[k] / ql; }
    unit(c);
    unit(d);
    for (int k = 0; k < 3; k++) { r[0][k] = (c[k] + d[k]) / sqrt(2); r[1][k] = (c[k] - d[k]) / sqrt(2); }
    r[2][0] = r[0][1] * r[1][2] - r[0][2] * r[1][1];
    r[2][1] = r[0][2] * r[1][0] - r[0][0] * r[1][2];
    r[2][2] = r[0][0] * r[1][1] - r[0][1] * r[1][0];
    double xc[3] = { (cu - cam[2]) * z0 / cam[0], (cv - cam[3]) * z0 / cam[1], z0 };
    for (int k = 0; k < 3; k++) t[k] = xc[k] - (r[k][0] * cm[0] + r[k][1] * cm[1] + r[k][2] * cm[2]);
    return ref_gn(m, px, w, NULL, NULL, n, cam, iters, r, t);
}

void ref_euler(const double r[3][3], double *yaw, double *pitch, double *roll)
{
    *pitch = atan2(-r[1][2], sqrt(r[1][0] * r[1][0] + r[1][1] * r[1][1]));
    *yaw = atan2(r[0][2], r[2][2]);
    *roll = atan2(r[1][0], r[1][1]);
}

void ref_rot_from_euler(double yaw, double pitch, double roll, double r[3][3])
{
    double cy = cos(yaw), sy = sin(yaw), cp = cos(pitch), sp = sin(pitch), cr = cos(roll), sr = sin(roll);
    double ry[3][3] = { { cy, 0, sy }, { 0, 1, 0 }, { -sy, 0, cy } };
    double rx[3][3] = { { 1, 0, 0 }, { 0, cp, -sp }, { 0, sp, cp } };
    double rz[3][3] = { { cr, -sr, 0 }, { sr, cr, 0 }, { 0, 0, 1 } }, t[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) t[i][j] = rx[i][0] * rz[0][j] + rx[i][1] * rz[1][j] + rx[i][2] * rz[2][j];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) r[i][j] = ry[i][0] * t[0][j] + ry[i][1] * t[1][j] + ry[i][2] * t[2][j];
}

double ref_rot_angle(const double a[3][3], const double b[3][3])
{
    double tr = 0; /* trace(a^T b) = 1 + 2 cos(angle) */
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) tr += a[k][i] * b[k][i];
    double c = (tr - 1) / 2;
    return acos(c > 1 ? 1 : c < -1 ? -1 : c);
}

static int cmp_d(const void *a, const void *b) { double x = *(const double *)a, y = *(const double *)b; return (x > y) - (x < y); }
#include <stdlib.h>
static double median(double *v, int n) { qsort(v, (size_t)n, sizeof *v, cmp_d); return n & 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2; }

/* Step 6 of pose.h: visibility against the fitted face. */
static void ref_classify(const double (*m)[3], const struct pose_params *p, int has_depth, struct ref_pose *o)
{
    if (!has_depth) return;
    const unsigned char not_seen = POSE_PT_OCCLUDED | POSE_PT_OFF_SURFACE;
    double zfit[POSE_POINTS], front = 1e30;
    for (int i = 0; i < POSE_POINTS; i++) {
        zfit[i] = o->r[2][0] * m[i][0] + o->r[2][1] * m[i][1] + o->r[2][2] * m[i][2] + o->t[2];
        if (zfit[i] < front) front = zfit[i];
    }
    for (int i = 0; i < POSE_POINTS; i++) {
        unsigned char f = o->flags[i] & (unsigned char)~not_seen;
        if (!(f & POSE_PT_DEPTH)) f |= POSE_PT_OCCLUDED;
        else {
            double dz = o->pt[i][2] - zfit[i];
            if (dz < -p->occl_mm && o->pt[i][2] < front) f |= POSE_PT_OCCLUDED;
            else if (dz > p->off_mm) f |= POSE_PT_OFF_SURFACE;
        }
        if (f & not_seen) f &= (unsigned char)~POSE_PT_OUTLIER;
        o->flags[i] = f;
    }
}

int ref_estimate(const double (*m)[3], const struct pose_params *p, const double cam[4], const double (*px)[2],
                 const struct avb_depth *d, struct ref_pose *o)
{
    memset(o, 0, sizeof *o);
    double zs[POSE_POINTS] = { 0 }, inner[POSE_POINTS], all[POSE_POINTS], w[POSE_POINTS];
    int ni = 0, na = 0, r = p->depth_radius;
    for (int i = 0; d && d->mm && i < POSE_POINTS; i++) {
        int u = (int)floor(px[i][0] + 0.5), v = (int)floor(px[i][1] + 0.5), n = 0;
        double win[49];
        for (int y = v - r; y <= v + r; y++)
            for (int x = u - r; x <= u + r; x++) {
                if (x < 0 || y < 0 || x >= d->w || y >= d->h) continue;
                uint16_t z = d->mm[(size_t)y * (size_t)d->stride + (size_t)x];
                if (z >= p->z_min_mm && z <= p->z_max_mm) win[n++] = z;
            }
        if (!n || n * 3 < (2 * r + 1) * (2 * r + 1)) continue;
        zs[i] = median(win, n);
        o->flags[i] |= POSE_PT_DEPTH;
        o->pt[i][0] = (px[i][0] - cam[2]) * zs[i] / cam[0];
        o->pt[i][1] = (px[i][1] - cam[3]) * zs[i] / cam[1];
        o->pt[i][2] = zs[i];
        all[na++] = zs[i];
        if (i >= 17 && i <= 47) inner[ni++] = zs[i];
    }
    if (na) {
        double fz = ni ? median(inner, ni) : median(all, na);
        for (int i = 0; i < POSE_POINTS; i++)
            if (o->flags[i] & POSE_PT_DEPTH) {
                if (zs[i] - fz < -p->gate_mm) o->flags[i] |= POSE_PT_OCCLUDED;
                else if (zs[i] - fz > p->gate_mm) o->flags[i] |= POSE_PT_OFF_SURFACE;
            }
    }
    const unsigned char not_seen = POSE_PT_OCCLUDED | POSE_PT_OFF_SURFACE;
    int n = 0;
    for (int i = 0; i < POSE_POINTS; i++) {
        w[i] = ((o->flags[i] & POSE_PT_DEPTH) && !(o->flags[i] & not_seen)) ? p->weight_q15[i] / 32768.0 : 0;
        n += w[i] > 0;
    }
    if (n >= p->min_points && !ref_kabsch(m, o->pt, w, POSE_POINTS, o->r, o->t)) {
        double e2[POSE_POINTS], sw = 0, se = 0, w2[POSE_POINTS];
        for (int i = 0; i < POSE_POINTS; i++) {
            e2[i] = 0;
            if (w[i] <= 0) continue;
            for (int k = 0; k < 3; k++) {
                double e = o->r[k][0] * m[i][0] + o->r[k][1] * m[i][1] + o->r[k][2] * m[i][2] + o->t[k] - o->pt[i][k];
                e2[i] += e * e;
            }
            sw += w[i];
            se += w[i] * e2[i];
        }
        double lim = p->resid_mm;
        (void)se;
        int n2 = n;
        for (int i = 0; i < POSE_POINTS; i++) {
            w2[i] = w[i];
            if (w[i] > 0 && e2[i] > lim * lim) { w2[i] = 0; n2--; }
        }
        double r2[3][3], t2[3];
        if (n2 < n && n2 >= p->min_points && !ref_kabsch(m, o->pt, w2, POSE_POINTS, r2, t2)) {
            memcpy(o->r, r2, sizeof r2);
            memcpy(o->t, t2, sizeof t2);
            for (int i = 0; i < POSE_POINTS; i++)
                if (w[i] > 0 && w2[i] == 0) o->flags[i] |= POSE_PT_OUTLIER;
            memcpy(w, w2, sizeof w);
        }
        if (p->refine_iters > 0) {
            double w2d[POSE_POINTS], wz[POSE_POINTS], r3[3][3], t3[3];
            for (int i = 0; i < POSE_POINTS; i++) {
                unsigned char f = o->flags[i];
                w2d[i] = (f & POSE_PT_OCCLUDED) ? 0 : (f & POSE_PT_OUTLIER) ? (double)(p->weight_q15[i] / 4) / 32768.0
                                                                          : p->weight_q15[i] / 32768.0;
                wz[i] = w[i] > 0 ? w[i] * p->depth_w_q15 / 32768.0 : 0;
            }
            memcpy(r3, o->r, sizeof r3);
            memcpy(t3, o->t, sizeof t3);
            if (!ref_gn(m, px, w2d, o->pt, wz, POSE_POINTS, cam, p->refine_iters, r3, t3)) {
                memcpy(o->r, r3, sizeof r3);
                memcpy(o->t, t3, sizeof t3);
            }
        }
        o->method = POSE_KABSCH;
        ref_classify(m, p, na > 0, o);
        ref_euler(o->r, &o->yaw, &o->pitch, &o->roll);
        return 0;
    }
    for (int i = 0; i < POSE_POINTS; i++) w[i] = (o->flags[i] & POSE_PT_OCCLUDED) ? 0 : p->weight_q15[i] / 32768.0;
    int rc = ref_pnp(m, px, w, POSE_POINTS, cam, p->pnp_iters, o->r, o->t);
    if (rc) return rc;
    o->method = POSE_PNP;
    ref_classify(m, p, na > 0, o);
    ref_euler(o->r, &o->yaw, &o->pitch, &o->roll);
    return 0;
}

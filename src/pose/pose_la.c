/* SPDX-License-Identifier: Apache-2.0 */
/* pose_la.c — equilibrated fixed-point Cholesky solve and 4x4 Jacobi eigenvectors (pose_la.h). */
#include "pose/pose_la.h"
#include <errno.h>
#include "pose/pose.h"

#define LIM62 ((int64_t)1 << 62)

int pla_log2(int64_t v)
{
    uint64_t u = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    return 63 - __builtin_clzll(u);
}

int64_t pla_shl(int64_t v, int s)
{
    if (v == 0) return 0;
    if (s <= 0) {
        if (s == 0) return v;
        if (s < -62) return 0;
        return avb_rshift_round(v, -s);
    }
    if (s >= 62 || pla_log2(v) + s >= 62) return v < 0 ? -LIM62 : LIM62;
    return v * ((int64_t)1 << s);
}

/* a * b / 2^24 for |a| < 2^31 and |b| < 2^55 without an int64 overflow. */
static int64_t mul_q24(int64_t a, int64_t b)
{
    int64_t bh = b >> 24, bl = b - bh * ((int64_t)1 << 24);
    return a * bh + avb_rshift_round(a * bl, 24);
}

/* num * 2^24 / d for d > 0, d < 2^38; saturates at +-2^62. */
static int64_t div_q24(int64_t num, int64_t d)
{
    int neg = num < 0;
    uint64_t un = neg ? (uint64_t)0 - (uint64_t)num : (uint64_t)num, ud = (uint64_t)d;
    uint64_t q = un / ud, r = un % ud;
    if (q >= ((uint64_t)1 << 38)) return neg ? -LIM62 : LIM62;
    uint64_t v = (q << 24) + ((r << 24) + ud / 2) / ud;
    return neg ? -(int64_t)v : (int64_t)v;
}

int pla_solve(int n, const int64_t *a, const int64_t *b, int shift, int64_t *x)
{
    int e[PLA_MAX_N];
    int64_t ap[PLA_MAX_N][PLA_MAX_N], l[PLA_MAX_N][PLA_MAX_N], c[PLA_MAX_N], z[PLA_MAX_N];
    if (n < 1 || n > PLA_MAX_N) return -EINVAL;
    for (int i = 0; i < n; i++) {
        if (a[i * n + i] <= 0) return -ERANGE;
        e[i] = pla_log2(a[i * n + i]) / 2; /* 2^(2e) <= A_ii < 2^(2e+2) */
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) ap[i][j] = pla_shl(a[i * n + j], 24 - e[i] - e[j]);
    for (int i = 0; i < n; i++) ap[i][i] += (ap[i][i] >> 20) + 1; /* relative damping 2^-20 */
    /* Cholesky A' = L L^T, Q24; |L| < 2^25 because A'_ii < 2^26. */
    for (int j = 0; j < n; j++) {
        int64_t s = ap[j][j] * ((int64_t)1 << 24);
        for (int k = 0; k < j; k++) s -= l[j][k] * l[j][k];
        if (s <= 0) return -ERANGE;
        l[j][j] = avb_isqrt64((uint64_t)s);
        if (l[j][j] == 0) return -ERANGE;
        for (int i = j + 1; i < n; i++) {
            int64_t num = ap[i][j] * ((int64_t)1 << 24);
            for (int k = 0; k < j; k++) num -= l[i][k] * l[j][k];
            l[i][j] = avb_div_round(num, l[j][j]);
        }
    }
    /* c_i = b_i 2^(g - e_i), g so that max |c| is in [2^29, 2^30). */
    int top = -1000;
    for (int i = 0; i < n; i++)
        if (b[i] && pla_log2(b[i]) - e[i] > top) top = pla_log2(b[i]) - e[i];
    if (top == -1000) {
        for (int i = 0; i < n; i++) x[i] = 0;
        return 0;
    }
    int g = 29 - top;
    for (int i = 0; i < n; i++) c[i] = pla_shl(b[i], g - e[i]);
    for (int i = 0; i < n; i++) {
        int64_t num = c[i];
        for (int k = 0; k < i; k++) num -= mul_q24(l[i][k], z[k]);
        z[i] = div_q24(num, l[i][i]);
    }
    for (int i = n - 1; i >= 0; i--) {
        int64_t num = z[i];
        for (int k = i + 1; k < n; k++) num -= mul_q24(l[k][i], c[k]);
        c[i] = div_q24(num, l[i][i]); /* c now holds y = D x 2^(g-24) */
    }
    int rc = 0;
    for (int i = 0; i < n; i++) {
        x[i] = pla_shl(c[i], shift - g - e[i]); /* y is held in Q24 */
        if (x[i] == LIM62 || x[i] == -LIM62) rc = -ERANGE;
    }
    return rc;
}

static int32_t rot_a(int64_t c, int64_t s, int64_t u, int64_t v) { return (int32_t)avb_rshift_round(c * u - s * v, 30); }
static int32_t rot_b(int64_t c, int64_t s, int64_t u, int64_t v) { return (int32_t)avb_rshift_round(s * u + c * v, 30); }

void pla_jacobi4(int32_t a[4][4], q30_t v[4][4])
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) v[i][j] = i == j ? Q30_ONE : 0;
    for (int sweep = 0; sweep < POSE_JACOBI_SWEEPS; sweep++) {
        int changed = 0;
        for (int p = 0; p < 3; p++)
            for (int q = p + 1; q < 4; q++) {
                if (a[p][q] == 0) continue;
                int32_t y = a[p][q], x = (int32_t)(((int64_t)a[q][q] - a[p][p]) / 2);
                if (x < 0) { x = -x; y = -y; }
                q16_t theta = (q16_t)avb_rshift_round(q16_atan2(y, x), 1);
                if (theta == 0) continue;
                changed = 1;
                q30_t s, c;
                q30_sincos(theta, &s, &c);
                for (int k = 0; k < 4; k++) { /* A J (columns p, q) */
                    int32_t u = a[k][p], w = a[k][q];
                    a[k][p] = rot_a(c, s, u, w);
                    a[k][q] = rot_b(c, s, u, w);
                }
                for (int k = 0; k < 4; k++) { /* J^T (A J) (rows p, q) */
                    int32_t u = a[p][k], w = a[q][k];
                    a[p][k] = rot_a(c, s, u, w);
                    a[q][k] = rot_b(c, s, u, w);
                }
                a[q][p] = a[p][q];
                for (int k = 0; k < 4; k++) { /* V J */
                    int32_t u = v[k][p], w = v[k][q];
                    v[k][p] = rot_a(c, s, u, w);
                    v[k][q] = rot_b(c, s, u, w);
                }
            }
        if (!changed) break;
    }
}

int pla_quat_normalise(q30_t q[4])
{
    uint64_t ss = 0;
    for (int i = 0; i < 4; i++) ss += (uint64_t)((int64_t)q[i] * q[i]) >> 2; /* Q58 */
    uint32_t n = avb_isqrt64(ss);                                           /* Q29 */
    if (n == 0) return -ERANGE;
    for (int i = 0; i < 4; i++) q[i] = avb_sat_i32(avb_div_round((int64_t)q[i] * (1 << 29), n));
    return 0;
}

void pla_quat_to_r(const q30_t q[4], q30_t r[3][3])
{
    int64_t w = q[0], x = q[1], y = q[2], z = q[3];
#define QP(a, b) avb_rshift_round(2 * ((a) * (b)), 30) /* 2ab in Q30; |2ab| <= 2^61 */
    r[0][0] = avb_sat_i32(Q30_ONE - QP(y, y) - QP(z, z));
    r[0][1] = avb_sat_i32(QP(x, y) - QP(w, z));
    r[0][2] = avb_sat_i32(QP(x, z) + QP(w, y));
    r[1][0] = avb_sat_i32(QP(x, y) + QP(w, z));
    r[1][1] = avb_sat_i32(Q30_ONE - QP(x, x) - QP(z, z));
    r[1][2] = avb_sat_i32(QP(y, z) - QP(w, x));
    r[2][0] = avb_sat_i32(QP(x, z) - QP(w, y));
    r[2][1] = avb_sat_i32(QP(y, z) + QP(w, x));
    r[2][2] = avb_sat_i32(Q30_ONE - QP(x, x) - QP(y, y));
#undef QP
}

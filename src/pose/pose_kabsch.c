/* SPDX-License-Identifier: Apache-2.0 */
/* pose_kabsch.c — weighted rigid fit by Horn's quaternion method in fixed point; Euler angles. */
#include <errno.h>
#include "pose/pose.h"
#include "pose/pose_la.h"

/* Weighted centroid in mm Q8 (points mm_q4, weights Q15). */
static void centroid_q8(const mm_q4 (*p)[3], const q15_t *w, int n, int64_t sw, int32_t c[3])
{
    for (int k = 0; k < 3; k++) {
        int64_t s = 0;
        for (int i = 0; i < n; i++) s += (int64_t)w[i] * p[i][k];
        c[k] = avb_sat_i32(avb_div_round(s * 16, sw));
    }
}

/* Rotates a mm Q8 vector by a Q30 matrix. */
static void rot_q8(const q30_t r[3][3], const int64_t v[3], int64_t out[3])
{
    for (int k = 0; k < 3; k++) out[k] = avb_rshift_round(r[k][0] * v[0] + r[k][1] * v[1] + r[k][2] * v[2], 30);
}

int pose_kabsch(const mm_q4 (*model)[3], const mm_q4 (*meas)[3], const q15_t *w, int n,
                q30_t r_q30[3][3], mm_q4 t_mm_q4[3], int32_t *rms_q8)
{
    if (!model || !meas || !w || !r_q30 || !t_mm_q4 || n < 1 || n > POSE_POINTS) return -EINVAL;
    int64_t sw = 0;
    int used = 0;
    for (int i = 0; i < n; i++)
        if (w[i] > 0) { sw += w[i]; used++; }
    if (used < 3) return -ERANGE;
    int32_t cm[3], cp[3];
    centroid_q8(model, w, n, sw, cm);
    centroid_q8(meas, w, n, sw, cp);
    /* H[j][k] = sum w a_j b_k, a = model - cm, b = meas - cp, mm Q8: |a|, |b| < 2^17 (512 mm)
     * -> |w a b| < 2^49, 68 terms < 2^56. */
    int64_t h[3][3] = { { 0 } };
    for (int i = 0; i < n; i++) {
        if (w[i] <= 0) continue;
        int64_t a[3], b[3];
        for (int k = 0; k < 3; k++) {
            a[k] = (int64_t)model[i][k] * 16 - cm[k];
            b[k] = (int64_t)meas[i][k] * 16 - cp[k];
        }
        for (int j = 0; j < 3; j++) {
            int64_t wa = w[i] * a[j];
            for (int k = 0; k < 3; k++) h[j][k] += wa * b[k];
        }
    }
    /* Block normalisation: max |H| in [2^25, 2^26) (Q28 values < 0.25) so every entry of N,
     * a sum of three, stays below 1.0 = 2^28. */
    int64_t mx = 0;
    for (int j = 0; j < 3; j++)
        for (int k = 0; k < 3; k++) {
            int64_t v = h[j][k] < 0 ? -h[j][k] : h[j][k];
            if (v > mx) mx = v;
        }
    if (mx == 0) return -ERANGE;
    int sh = 25 - pla_log2(mx);
    int32_t s[3][3];
    for (int j = 0; j < 3; j++)
        for (int k = 0; k < 3; k++) s[j][k] = (int32_t)pla_shl(h[j][k], sh);
    /* Horn 1987: N for the rotation taking a (model) to b (measured). */
    int32_t nm[4][4] = {
        { s[0][0] + s[1][1] + s[2][2], s[1][2] - s[2][1], s[2][0] - s[0][2], s[0][1] - s[1][0] },
        { s[1][2] - s[2][1], s[0][0] - s[1][1] - s[2][2], s[0][1] + s[1][0], s[2][0] + s[0][2] },
        { s[2][0] - s[0][2], s[0][1] + s[1][0], -s[0][0] + s[1][1] - s[2][2], s[1][2] + s[2][1] },
        { s[0][1] - s[1][0], s[2][0] + s[0][2], s[1][2] + s[2][1], -s[0][0] - s[1][1] + s[2][2] },
    };
    q30_t v[4][4];
    pla_jacobi4(nm, v);
    int best = 0;
    for (int k = 1; k < 4; k++)
        if (nm[k][k] > nm[best][best]) best = k;
    q30_t q[4];
    int sign = v[0][best] < 0 ? -1 : 1;
    for (int k = 0; k < 4; k++) q[k] = sign * v[k][best];
    if (pla_quat_normalise(q)) return -ERANGE;
    pla_quat_to_r(q, r_q30);
    int64_t cm64[3] = { cm[0], cm[1], cm[2] }, rc[3];
    rot_q8(r_q30, cm64, rc);
    for (int k = 0; k < 3; k++) t_mm_q4[k] = avb_sat_i32(avb_rshift_round(cp[k] - rc[k], 4));
    if (rms_q8) {
        int64_t acc = 0;
        for (int i = 0; i < n; i++) {
            if (w[i] <= 0) continue;
            int64_t a[3], ra[3];
            for (int k = 0; k < 3; k++) a[k] = (int64_t)model[i][k] * 16;
            rot_q8(r_q30, a, ra);
            int64_t d2 = 0;
            for (int k = 0; k < 3; k++) {
                int64_t d = (int64_t)meas[i][k] * 16 - ra[k] - (int64_t)t_mm_q4[k] * 16;
                if (d > (1 << 18)) d = 1 << 18; /* 1 m: keeps w d^2 summed below 2^59 */
                if (d < -(1 << 18)) d = -(1 << 18);
                d2 += d * d;
            }
            acc += d2 * w[i]; /* Q15 weight x Q16 square */
        }
        *rms_q8 = (int32_t)avb_isqrt64((uint64_t)avb_div_round(acc, sw)); /* sqrt(Q16) = Q8 */
    }
    return 0;
}

void pose_euler(const q30_t r[3][3], q16_t *yaw, q16_t *pitch, q16_t *roll)
{
    /* R = Ry Rx Rz: R[1][2] = -sin(pitch), R[0][2] / R[2][2] = tan(yaw), R[1][0] / R[1][1] = tan(roll). */
    int64_t c2 = (int64_t)r[1][0] * r[1][0] + (int64_t)r[1][1] * r[1][1];
    int32_t cp = (int32_t)avb_isqrt64((uint64_t)c2); /* Q30 */
    *pitch = q16_atan2(-r[1][2], cp);
    *yaw = q16_atan2(r[0][2], r[2][2]);
    *roll = q16_atan2(r[1][0], r[1][1]);
}

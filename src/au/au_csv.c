/* SPDX-License-Identifier: Apache-2.0 */
/* au_csv.c — OpenFace 2.0 FeatureExtraction CSV header and rows (au.h), formatted with integer
 * arithmetic into the caller's buffer: no stdio, no allocation, the same bytes on every host.
 * Conventions as OpenFace writes them: ", " between fields, fixed notation, timestamp 3 decimals,
 * confidence 2, success 0, pose_T* 1 (mm), pose_R* 3 (rad), landmarks 1, AU*_r 2. */
#include "au/au.h"
#include <errno.h>
#include <string.h>

struct wr { char *p, *end; int err; };

static void put_s(struct wr *w, const char *s)
{
    size_t n = strlen(s);
    if (w->err || (size_t)(w->end - w->p) < n) { w->err = 1; return; }
    memcpy(w->p, s, n);
    w->p += n;
}

static void put_u(struct wr *w, uint64_t v)
{
    char t[24];
    int n = 0;
    do { t[n++] = (char)('0' + v % 10); v /= 10; } while (v);
    if (w->err || w->end - w->p < n) { w->err = 1; return; }
    while (n) *w->p++ = t[--n];
}

/* num / den printed with dec decimals, rounded to nearest (ties away from zero); a value that
 * rounds to zero prints without a sign. */
static void put_fix(struct wr *w, int64_t num, int64_t den, int dec)
{
    static const int64_t p10[] = { 1, 10, 100, 1000, 10000 };
    int64_t s = avb_div_round(num * p10[dec], den);
    if (s < 0) { put_s(w, "-"); s = -s; }
    put_u(w, (uint64_t)(s / p10[dec]));
    if (dec) {
        char f[8];
        int64_t fr = s % p10[dec];
        for (int i = dec - 1; i >= 0; i--) { f[i] = (char)('0' + fr % 10); fr /= 10; }
        f[dec] = 0;
        put_s(w, ".");
        put_s(w, f);
    }
}

static void sep(struct wr *w) { put_s(w, ", "); }

/* The FACS AUs of OpenFace's AUxx_r columns, in its order. */
static const int of_aus[17] = { 1, 2, 4, 5, 6, 7, 9, 10, 12, 14, 15, 17, 20, 23, 25, 26, 45 };

static void put_au_name(struct wr *w, int au)
{
    put_s(w, "AU");
    if (au < 10) put_s(w, "0");
    put_u(w, (uint64_t)au);
}

int au_csv_header(char *buf, size_t cap)
{
    if (!buf) return -EINVAL;
    struct wr w = { buf, buf + cap, 0 };
    put_s(&w, "frame, face_id, timestamp, confidence, success");
    put_s(&w, ", pose_Tx, pose_Ty, pose_Tz, pose_Rx, pose_Ry, pose_Rz");
    static const char *const pre[5] = { "x_", "y_", "X_", "Y_", "Z_" };
    for (int j = 0; j < 5; j++)
        for (int i = 0; i < POSE_POINTS; i++) { sep(&w); put_s(&w, pre[j]); put_u(&w, (uint64_t)i); }
    for (int k = 0; k < 17; k++) { sep(&w); put_au_name(&w, of_aus[k]); put_s(&w, "_r"); }
    for (int c = 0; c < AU_N_CH; c++) { sep(&w); put_s(&w, "avb_"); put_s(&w, au_channels[c].name); }
    for (int k = 0; k < AU_ARKIT_N; k++) { sep(&w); put_s(&w, "arkit_"); put_s(&w, au_arkit[k].name); }
    put_s(&w, "\n");
    if (w.err || w.p >= w.end) return -ENOSPC;
    *w.p = 0;
    return (int)(w.p - buf);
}

/* OpenFace's Euler angles: R = Rx(a) Ry(b) Rz(c) (q16 radians). */
static void euler_xyz(const q30_t R[3][3], q16_t *a, q16_t *b, q16_t *c)
{
    *a = q16_atan2(-R[1][2], R[2][2]);
    uint64_t s2 = (uint64_t)((int64_t)R[0][0] * R[0][0]) + (uint64_t)((int64_t)R[0][1] * R[0][1]);
    *b = q16_atan2(R[0][2], (int32_t)avb_isqrt64(s2));
    *c = q16_atan2(-R[0][1], R[0][0]);
}

int au_csv_row(const struct au_csv_in *in, char *buf, size_t cap)
{
    if (!in || !buf || !in->pose || !in->pts || !in->au) return -EINVAL;
    const struct au_face_out *o = in->au;
    struct wr w = { buf, buf + cap, 0 };
    put_u(&w, in->frame); sep(&w);
    put_u(&w, in->face_id); sep(&w);
    put_fix(&w, (int64_t)(in->t_ns / 1000), 1000000, 3); sep(&w);
    put_fix(&w, in->confidence_q15, 32768, 2); sep(&w);
    put_u(&w, in->success ? 1 : 0);
    for (int k = 0; k < 3; k++) { sep(&w); put_fix(&w, in->pose->t_mm_q4[k], 16, 1); }
    q16_t e[3];
    euler_xyz(in->pose->r_q30, &e[0], &e[1], &e[2]);
    for (int k = 0; k < 3; k++) { sep(&w); put_fix(&w, e[k], 65536, 3); }
    for (int i = 0; i < POSE_POINTS; i++) { sep(&w); put_fix(&w, in->pts[i].x, 256, 1); }
    for (int i = 0; i < POSE_POINTS; i++) { sep(&w); put_fix(&w, in->pts[i].y, 256, 1); }
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < POSE_POINTS; i++) { sep(&w); put_fix(&w, o->pt_cam_mm_q4[i][j], 16, 1); }
    for (int k = 0; k < 17; k++) {
        int64_t s = 0, n = 0;
        for (int c = 0; c < AU_N_CH; c++)
            if (au_channels[c].facs == of_aus[k]) { s += o->w_q15[c]; n++; }
        sep(&w);
        put_fix(&w, s * 5, n ? n * 32768 : 1, 2);   /* OpenFace's 0..5 intensity: 5 x mean(L, R) */
    }
    for (int c = 0; c < AU_N_CH; c++) { sep(&w); put_fix(&w, o->w_q15[c], 32768, 3); }
    for (int k = 0; k < AU_ARKIT_N; k++) { sep(&w); put_fix(&w, o->arkit_q15[k], 32768, 3); }
    put_s(&w, "\n");
    if (w.err || w.p >= w.end) return -ENOSPC;
    *w.p = 0;
    return (int)(w.p - buf);
}

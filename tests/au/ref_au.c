/* SPDX-License-Identifier: Apache-2.0 */
/* ref_au.c — the double-precision reference of the AU stage (ref_au.h, docs/au.md). It restates
 * src/au/au.c step by step in double on purpose, as the oracle its fixed point is checked against:
 * the two keep the same structure, never shared code. */
#include "ref_au.h"
#include <math.h>
#include <string.h>

#define NL REF_N_LEARN
#define NOISE_EQ (68140 / 65536.0)   /* the measured noise of white noise at the model's sigma (au.c AU_NOISE_EQ_Q16) */
#define NOISE_FULL (59252 / 65536.0) /* the estimate that reads as the model's noise: 1.15 x margin (au.c AU_NOISE_FULL_Q16) */

/* the share of the model's landmark sigma the output filter uses (au.c noise_share), then this frame's update */
static double noise_share(const struct ref_au *r, struct ref_person *p, int m, double v, double lsig)
{
    double est = p->noise[m], sh = fmin(1, fmax(r->s.noise_floor, est / NOISE_FULL));
    if (p->last_ok[m] && lsig > 0) {
        double rho = fmin(16, fabs(v - p->last_v[m]) / lsig);
        p->noise[m] = fmax(r->s.noise_floor * NOISE_EQ, est + fmin(est, fmax(-est, rho - est)) / 32);
    }
    p->last_v[m] = v;
    p->last_ok[m] = 1;
    return sh;
}

void ref_au_open(struct ref_au *r, const struct au_settings *s, const struct pose_camera *cam)
{
    memset(r, 0, sizeof *r);
    r->s = *s;
    struct pose_camera c;
    if (cam) c = *cam; else pose_camera_kinect(&c);
    r->fx = c.fx_q8 / 256.0; r->fy = c.fy_q8 / 256.0; r->cx = c.cx_q8 / 256.0; r->cy = c.cy_q8 / 256.0;
    r->n = s->max_persons;
    r->decay = pow(2.0, -1.0 / (s->half_life_s * 30.0));
    for (int m = 0; m < NL; m++) {
        const struct au_measure_info *mi = &au_measures[m];
        /* the same bin layout as the fixed path (table constants) */
        q16_t lo = mi->p_min_q16 - (mi->p_max_q16 - mi->p_min_q16);   /* a person may sit a whole span off */
        q16_t hi = mi->p_max_q16 + (mi->p_max_q16 - mi->p_min_q16);
        r->lo[m] = lo / 65536.0;
        r->width[m] = ((hi - lo + AU_BINS - 1) / AU_BINS) / 65536.0;
    }
}

static void person_init(struct ref_person *p, uint32_t id, uint64_t t)
{
    memset(p, 0, sizeof *p);
    p->id = id; p->used = 1; p->last_ns = t;
    for (int m = 0; m < AU_N_MEAS; m++) {
        p->c[m][0] = au_measures[m].p_min; p->c[m][1] = au_measures[m].p_rest; p->c[m][2] = au_measures[m].p_max;
        p->gate[m] = 1;
    }
    for (int m = 0; m < NL; m++) p->noise[m] = NOISE_EQ;
}

static struct ref_person *find(struct ref_au *r, uint32_t id)
{
    for (int i = 0; i < r->n; i++) if (r->p[i].used && r->p[i].id == id) return &r->p[i];
    return NULL;
}

static void range_of(const struct ref_au *r, const struct ref_person *p, int m, double o[3])
{
    const struct au_measure_info *mi = &au_measures[m];
    if (m >= NL) { o[0] = mi->p_min; o[1] = mi->p_rest; o[2] = mi->p_max; return; }
    double up = r->s.span_floor * (mi->p_max - mi->p_rest), dn = r->s.span_floor * (mi->p_rest - mi->p_min);
    o[1] = p->c[m][1];
    o[2] = fmax(p->c[m][2], o[1] + up);
    o[0] = fmin(p->c[m][0], o[1] - dn);
}

/* the bin below off and the share of the one above (bin centres at (b + 1/2) width), clamped */
static int split(const struct ref_au *r, int m, double off, double *fr)
{
    double u = off / r->width[m] - 0.5, b = floor(u);
    *fr = u - b;
    if (b < 0) { *fr = 0; return 0; }
    if (b >= AU_BINS - 1) { *fr = 0; return AU_BINS - 1; }
    return (int)b;
}

static void kmeans(const struct ref_au *r, struct ref_person *p, int m)
{
    const struct au_measure_info *mi = &au_measures[m];
    double c[3] = { p->c[m][0], p->c[m][1], p->c[m][2] };
    double pm = r->s.prior_frames, pr = r->s.prior_rest_frames;
    double S[AU_BINS], best = 0;
    for (int b = 0; b < AU_BINS; b++) {
        S[b] = 0;
        for (int j = b - 2; j <= b + 2; j++)
            if (j >= 0 && j < AU_BINS) S[b] += p->hw[m][j];
        best = fmax(best, S[b]);
    }
    if (best > 0) {
        double fr;
        int cb = split(r, m, c[1] - r->lo[m], &fr);
        double cur = S[cb] + (cb + 1 < AU_BINS ? (S[cb + 1] - S[cb]) * fr : 0);
        int one_way = (mi->ch_pos >= 0) != (mi->ch_neg >= 0);
        double A = 0, AC = 0, AS = 0, rem = 1;
        for (int k = 0; k < AU_BINS && rem > 0; k++) {
            int b = one_way && mi->ch_neg >= 0 ? AU_BINS - 1 - k : k;
            if (S[b] <= 0) continue;
            double q = S[b] / best, a;
            if (one_way) {
                a = rem * fmin(1, fmax(0, (q - 0.4) / 0.2));
                rem -= a;
            } else {
                a = pow(q, 16);
            }
            if (a <= 0) continue;
            double W = 0, M = 0;
            for (int j = b - 2; j <= b + 2; j++)
                if (j >= 0 && j < AU_BINS) { W += p->hw[m][j]; M += p->hm[m][j]; }
            A += a; AC += a * M / W; AS += a * S[b];
        }
        double target = one_way && A > 0 ? AS / A : best;
        int young = p->frames <= (uint32_t)llround(r->s.learn_gate_s * 30.0);
        double r0 = young ? 1.25 : 1.5, r1 = young ? 2 : 3;
        double ratio = cur > 0 ? target / cur : r1;
        double tg = fmin(1, fmax(0, (ratio - 1) / (r0 - 1)));
        p->gate[m] = 1 - tg * tg * (3 - 2 * tg);
        if (ratio > r0 && A > 0) {
            double t = ratio >= r1 ? 1 : (ratio - r0) / (r1 - r0), sh = t * t * (3 - 2 * t);
            c[1] += (r->lo[m] + AC / A - c[1]) * sh;
        }
    }
    double prior[3] = { c[1] + mi->p_min - mi->p_rest, c[1], c[1] + mi->p_max - mi->p_rest };
    double hdn = r->s.span_floor * (mi->p_rest - mi->p_min) / 2, hup = r->s.span_floor * (mi->p_max - mi->p_rest) / 2;
    double h3 = fmax(3 * p->sig[m], r->width[m]);
    hdn = fmin(hdn, h3);
    hup = fmin(hup, h3);
    for (int it = 0; it < r->s.kmeans_iters; it++) {
        double bl = c[1] - hdn, bu = c[1] + hup, Wk[3] = { 0 }, Mk[3] = { 0 };
        for (int b = 0; b < AU_BINS; b++) {
            double w = p->hw[m][b];
            if (w <= 0) continue;
            double v = r->lo[m] + p->hm[m][b] / w;
            double f0 = fmin(1, fmax(0, (bl - v) / r->width[m] + 0.5)), f2 = fmin(1, fmax(0, (v - bu) / r->width[m] + 0.5));
            double f[3] = { f0, 1 - f0 - f2, f2 };
            for (int k = 0; k < 3; k++) { Wk[k] += w * f[k]; Mk[k] += w * v * f[k]; }
        }
        for (int j = 0; j < 3; j++) {
            double mass = j == 1 ? pr : pm;
            Wk[j] += mass; Mk[j] += mass * prior[j];
        }
        for (int k = 0; k < 3; k++) if (Wk[k] > 0) c[k] = Mk[k] / Wk[k];
    }
    if (c[0] > c[1]) c[0] = c[1];
    if (c[2] < c[1]) c[2] = c[1];
    double k = p->frames <= (uint32_t)llround(r->s.learn_gate_s * 30.0) ? 1 : r->s.range_step;
    for (int j = 0; j < 3; j++) p->c[m][j] += (c[j] - p->c[m][j]) * k;
}

/* The budgeted refreshes of one frame: the cursor walks (person, measurement) round robin and
 * wraps to 0 after the last one; a slot nobody observed is passed over without spending budget. */
static void refresh_round(struct ref_au *r)
{
    uint32_t total = (uint32_t)r->n * NL, left = total;
    int budget = r->s.refresh_budget;
    while (left-- > 0 && budget > 0) {
        uint32_t at = r->cursor % total;
        r->cursor = r->cursor + 1 >= total ? 0 : r->cursor + 1;
        struct ref_person *who = &r->p[at / NL];
        if (who->used && who->observed) {
            kmeans(r, who, (int)(at % NL));
            budget--;
        }
    }
}

static double gmean(double (*h)[3], const int8_t *g, int ax)
{
    double s = 0; int n = 0;
    for (int k = 0; k < 3; k++) if (g[k] >= 0) { s += h[g[k]][ax]; n++; }
    return n ? s / n : 0;
}
static int gocc(const struct pose_result *ps, const int8_t *g)
{
    for (int k = 0; k < 3; k++) if (g[k] >= 0 && (ps->flags[g[k]] & (POSE_PT_OCCLUDED | POSE_PT_DAMAGED))) return 1;
    return 0;
}

/* The head frame with depth (docs/au.md 2): the rigid fit of the lifted eye corners and nose
 * points to the canonical model, Horn's quaternion (largest eigenvector by shifted power
 * iteration) in double; the pose's frame without depth or with fewer than 6 such points. */
static void ref_head_frame(const struct pose_result *ps, double R[3][3], double t[3], double ang[3])
{
    ang[0] = ps->yaw_q16 / 65536.0; ang[1] = ps->pitch_q16 / 65536.0; ang[2] = ps->roll_q16 / 65536.0;
    static const int idx[] = { 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 39, 42, 45 };
    const int ni = (int)(sizeof idx / sizeof idx[0]);
    for (int i = 0; i < 3; i++) {
        t[i] = ps->t_mm_q4[i] / 16.0;
        for (int j = 0; j < 3; j++) R[i][j] = ps->r_q30[i][j] / 1073741824.0;
    }
    if (ps->method != POSE_KABSCH) return;
    double A[16][3], B[16][3], ca[3] = { 0 }, cb[3] = { 0 };
    int n = 0;
    for (int k = 0; k < ni; k++) {
        int i = idx[k];
        if (!(ps->flags[i] & POSE_PT_DEPTH) || (ps->flags[i] & (POSE_PT_OCCLUDED | POSE_PT_DAMAGED))) continue;
        for (int j = 0; j < 3; j++) { A[n][j] = pose_canon68.pt_mm_q4[i][j] / 16.0; B[n][j] = ps->pt_mm_q4[i][j] / 16.0; }
        n++;
    }
    if (n < 6) return;
    for (int k = 0; k < n; k++)
        for (int j = 0; j < 3; j++) { ca[j] += A[k][j] / n; cb[j] += B[k][j] / n; }
    double S[3][3] = { { 0 } };
    for (int k = 0; k < n; k++)
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) S[a][b] += (A[k][a] - ca[a]) * (B[k][b] - cb[b]);
    double N[4][4] = {
        { S[0][0] + S[1][1] + S[2][2], S[1][2] - S[2][1], S[2][0] - S[0][2], S[0][1] - S[1][0] },
        { S[1][2] - S[2][1], S[0][0] - S[1][1] - S[2][2], S[0][1] + S[1][0], S[2][0] + S[0][2] },
        { S[2][0] - S[0][2], S[0][1] + S[1][0], -S[0][0] + S[1][1] - S[2][2], S[1][2] + S[2][1] },
        { S[0][1] - S[1][0], S[2][0] + S[0][2], S[1][2] + S[2][1], -S[0][0] - S[1][1] + S[2][2] },
    };
    double sh = 0;
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++) sh += fabs(N[a][b]);
    double q[4] = { 1, 0, 0, 0 };
    for (int it = 0; it < 2000; it++) {
        double nq[4], nn = 0;
        for (int a = 0; a < 4; a++) {
            nq[a] = sh * q[a];
            for (int b = 0; b < 4; b++) nq[a] += N[a][b] * q[b];
            nn += nq[a] * nq[a];
        }
        nn = sqrt(nn);
        for (int a = 0; a < 4; a++) q[a] = nq[a] / nn;
    }
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double Q[3][3] = { { w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y) },
                       { 2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x) },
                       { 2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z } };
    for (int a = 0; a < 3; a++) {
        t[a] = cb[a];
        for (int b = 0; b < 3; b++) { R[a][b] = Q[a][b]; t[a] -= Q[a][b] * ca[b]; }
    }
    /* R = Ry Rx Rz */
    ang[0] = atan2(R[0][2], R[2][2]);
    ang[1] = atan2(-R[1][2], sqrt(R[1][0] * R[1][0] + R[1][1] * R[1][1]));
    ang[2] = atan2(R[1][0], R[1][1]);
}

/* measurements and sample weights of one face; 0 if not a face */
/* 1 up to |a| = a0, 0 from 2 a0, smoothstep between */
static double hold_ramp(double a, double a0)
{
    double t = fmin(1, fmax(0, (fabs(a) - a0) / a0));
    return 1 - t * t * (3 - 2 * t);
}

static int measure(const struct ref_au *r, uint32_t *pseed, const struct au_face_in *f, double v[AU_N_MEAS], double w[AU_N_MEAS],
                   double sig[AU_N_MEAS], double lsig[AU_N_MEAS], double lsig0[AU_N_MEAS], double *turn_out, double h[POSE_POINTS][3], double follow[AU_N_MEAS], double *fast, double *sym)
{
    const struct pose_result *ps = f->pose;
    const struct lm_px_q8 *pts = f->pts_raw ? f->pts_raw : f->pts;
    double R[3][3], t[3], ang[3];
    ref_head_frame(ps, R, t, ang);
    for (int i = 0; i < POSE_POINTS; i++) {
        double P[3];
        double d[3] = { (pts[i].x / 256.0 - r->cx) / r->fx, (pts[i].y / 256.0 - r->cy) / r->fy, 1 };
        if (r->s.point_depth && ps->method == POSE_KABSCH && (ps->flags[i] & POSE_PT_DEPTH) && !(ps->flags[i] & POSE_PT_OCCLUDED)) {
            for (int k = 0; k < 3; k++) P[k] = d[k] * (ps->pt_mm_q4[i][2] / 16.0);
        } else {
            /* the model the loop uses (mm_q4) */
            double m[3] = { pose_canon68.pt_mm_q4[i][0] / 16.0, pose_canon68.pt_mm_q4[i][1] / 16.0, pose_canon68.pt_mm_q4[i][2] / 16.0 };
            double p0[3];
            for (int k = 0; k < 3; k++) p0[k] = R[k][0] * m[0] + R[k][1] * m[1] + R[k][2] * m[2] + t[k];
            double num = R[0][2] * p0[0] + R[1][2] * p0[1] + R[2][2] * p0[2];
            double den = R[0][2] * d[0] + R[1][2] * d[1] + R[2][2] * d[2];
            double z = den > 0.25 ? num / den : p0[2];
            for (int k = 0; k < 3; k++) P[k] = d[k] * z;
        }
        for (int k = 0; k < 3; k++)
            h[i][k] = R[0][k] * (P[0] - t[0]) + R[1][k] * (P[1] - t[1]) + R[2][k] * (P[2] - t[2]);
    }
    double ex = (h[42][0] + h[45][0] - h[36][0] - h[39][0]) / 2, ey = (h[42][1] + h[45][1] - h[36][1] - h[39][1]) / 2;
    double iod = sqrt(ex * ex + ey * ey);
    static const int8_t c1[3] = { 36, 39, -1 }, c2[3] = { 42, 45, -1 };
    int iod_occ = gocc(ps, c1) || gocc(ps, c2);
    double z = t[2], wd = z > r->s.near_mm ? pow(r->s.near_mm / z, 2) : 1;
    double yaw = ang[0], pitch = ang[1], roll = ang[2];
    double ym = r->s.yaw_max_deg * M_PI / 180, pm = r->s.pitch_max_deg * M_PI / 180;
    double wf = fmax(0, 1 - pow(yaw / ym, 2)) * fmax(0, 1 - pow(pitch / pm, 2));
    double sy = sin(yaw), sl = 1 - (sy < 0 ? -sy : 0), sr = 1 - (sy > 0 ? sy : 0);
    int valid = iod > 20 && z > 0;
    double base = valid ? r->s.landmark_noise_px * (z / r->fx) / iod : 0;
    double turn = r->s.turn_sigma * (sin(yaw) * sin(yaw) + sin(pitch) * sin(pitch));
    *turn_out = turn;
    double hold = hold_ramp(yaw, r->s.hold_yaw_deg * M_PI / 180) * hold_ramp(pitch, r->s.hold_pitch_deg * M_PI / 180);
    *fast = hold_ramp(yaw, r->s.follow_yaw_deg * M_PI / 180);
    *sym = hold_ramp(yaw, r->s.sym_yaw_deg * M_PI / 180);
    for (int m = 0; m < AU_N_MEAS; m++) {
        const struct au_measure_info *mi = &au_measures[m];
        double val = 0, ww = wd * wf, sg = 0, sl0 = 0, sl00 = 0;
        if (mi->kind == AU_K_DY || mi->kind == AU_K_DX) {
            int ax = mi->kind == AU_K_DY ? 1 : 0;
            double d = gmean(h, mi->b, ax) - gmean(h, mi->a, ax);
            if (mi->kind == AU_K_DX) d = fabs(d);
            val = d / iod;
            double fs = wf;
            if (mi->side == 'L') fs *= sl;
            if (mi->side == 'R') fs *= sr;
            ww = wd * fs;
            if (iod_occ || gocc(ps, mi->a) || gocc(ps, mi->b)) ww = 0;
            int na = 0, nb = 0;
            for (int k = 0; k < 3; k++) { na += mi->a[k] >= 0; nb += mi->b[k] >= 0; }
            sl00 = base * sqrt(1.0 / na + 1.0 / nb);
            sg = sl00 / sqrt(fmax(fs, 1.0 / 64));
            sl0 = sg;
            sg = sqrt(sg * sg + turn * turn);
        } else {
            val = mi->kind == AU_K_YAW ? yaw : mi->kind == AU_K_PITCH ? pitch : roll;
            ww = 1;
        }
        v[m] = val;
        if (r->perturb > 0 && m < NL) { *pseed = *pseed * 1664525u + 1013904223u; v[m] += r->perturb * ((*pseed >> 8) / 16777216.0 - 0.5); }
        w[m] = valid ? ww : 0;
        sig[m] = sg * (1 + r->perturb_sig);
        lsig[m] = sl0;
        lsig0[m] = sl00;
        follow[m] = au_measure_pose_held(m) ? hold : 1;
    }
    return valid;
}

static double dead_width(const struct ref_au *r, double sigw)
{
    return fmin(0.9, r->s.dead_zone + r->s.noise_dead_zone * sigw);
}

static double dead(const struct ref_au *r, int m, double y, double sigw, double open)
{
    if (m >= NL) return y;
    double a = fabs(y), dz = dead_width(r, sigw) * (1 - r->s.onset_open * open);
    if (a <= dz) return 0;
    return (y < 0 ? -1 : 1) * (a - dz) / (1 - dz);
}

static double smooth01(double t)
{
    t = fmin(1, fmax(0, t));
    return t * t * (3 - 2 * t);
}

/* the left / right partner of a row (adjacent, L first), or -1 */
static int partner(int m)
{
    if (au_measures[m].side == 'L' && m + 1 < NL && au_measures[m + 1].side == 'R') return m + 1;
    if (au_measures[m].side == 'R' && m > 0 && au_measures[m - 1].side == 'L') return m - 1;
    return -1;
}

/* 1: row m measures a point of an eye (36..47) */
static int eye_pts(int m)
{
    for (int j = 0; j < 3; j++)
        if ((au_measures[m].a[j] >= 36 && au_measures[m].a[j] <= 47) || (au_measures[m].b[j] >= 36 && au_measures[m].b[j] <= 47)) return 1;
    return 0;
}

/* the trend of the frames before where this innovation agrees with it, over the band, signed as the trend */
static double onset_u(double y, double x, double band, double trend)
{
    double e = x - y, tr = fmax(0, fmin(fabs(trend), trend < 0 ? -e : e));
    return (trend < 0 ? -tr : tr) / band;
}

/* both sides together where they agree: (|a| + |b|) / sqrt 2, at most 2 x the weaker, at least the own */
static double pair_u(double ua, double ub)
{
    if (!(ua * ub > 0)) return fabs(ua);
    double a = fabs(ua), b = fabs(ub);
    return fmax(a, fmin((a + b) / sqrt(2), 2 * fmin(a, b)));
}

void ref_au_frame(struct ref_au *r, const struct au_face_in *faces, int n, uint64_t t, struct ref_out *out)
{
    uint8_t present[AU_MAX_PERSONS] = { 0 };
    struct ref_person *per[AU_MAX_FACES] = { 0 };
    double v[AU_MAX_FACES][AU_N_MEAS], w[AU_MAX_FACES][AU_N_MEAS], sig[AU_MAX_FACES][AU_N_MEAS];
    double lsig[AU_MAX_FACES][AU_N_MEAS], lsig0[AU_MAX_FACES][AU_N_MEAS], turn[AU_MAX_FACES];
    int valid[AU_MAX_FACES] = { 0 };
    double follow[AU_MAX_FACES][AU_N_MEAS], fast[AU_MAX_FACES], sym[AU_MAX_FACES];
    memset(out, 0, sizeof *out);
    for (int i = 0; i < r->n; i++) {
        r->p[i].observed = 0;
        if (r->p[i].used && t > r->p[i].last_ns && (double)(t - r->p[i].last_ns) > r->s.retain_s * 1e9) r->p[i].used = 0;
    }
    for (int k = 0; k < n; k++) {
        struct ref_person *p = find(r, faces[k].id);
        if (p) present[p - r->p] = 1;
    }
    for (int k = 0; k < n; k++) {
        const struct au_face_in *f = &faces[k];
        int meas = f->active && f->pose_ok && f->pose && f->pts;
        struct ref_person *p = find(r, f->id);
        if (!p && meas) {
            int best = -1;
            for (int i = 0; i < r->n; i++) if (!r->p[i].used) { best = i; break; }
            if (best < 0)
                for (int i = 0; i < r->n; i++)
                    if (!present[i] && (best < 0 || r->p[i].last_ns < r->p[best].last_ns)) best = i;
            if (best >= 0) { p = &r->p[best]; person_init(p, f->id, t); present[best] = 1; }
        }
        per[k] = p;
        if (!p) continue;
        p->last_ns = t;
        if (!meas) continue;
        valid[k] = measure(r, &r->pseed, f, v[k], w[k], sig[k], lsig[k], lsig0[k], &turn[k], out->head[k], follow[k], &fast[k], &sym[k]);
        if (!valid[k]) continue;
        p->observed = 1;
        p->frames++;
        for (int m = 0; m < NL; m++)
            for (int b = 0; b < AU_BINS; b++) { p->hw[m][b] *= r->decay; p->hm[m][b] *= r->decay; }
        if (p->frames == 1)
            for (int m = 0; m < NL; m++) {
                if (w[k][m] < r->s.conf_min) continue;
                const struct au_measure_info *mi = &au_measures[m];
                p->c[m][0] = v[k][m] + mi->p_min - mi->p_rest;
                p->c[m][1] = v[k][m];
                p->c[m][2] = v[k][m] + mi->p_max - mi->p_rest;
            }
        for (int m = 0; m < NL; m++) {
            if (w[k][m] < r->s.conf_min) continue;
            p->sig[m] = sig[k][m];
            double ww = w[k][m];
            int side_au = p->base[m] > 0 ? au_measures[m].ch_pos >= 0 : au_measures[m].ch_neg >= 0;
            if (p->frames > (uint32_t)llround(r->s.learn_gate_s * 30.0) && side_au) {
                double tt = fmin(1, fmax(0, (fabs(p->base[m]) - 0.2) / 0.2)), st = tt * tt * (3 - 2 * tt);
                ww *= 1 - (1 - r->s.expressive_weight) * st * p->gate[m];
            }
            double off = v[k][m] - r->lo[m], fr;
            int b = split(r, m, off, &fr);
            p->hw[m][b] += ww * (1 - fr);
            p->hm[m][b] += ww * (1 - fr) * off;
            if (fr > 0) { p->hw[m][b + 1] += ww * fr; p->hm[m][b + 1] += ww * fr * off; }
        }
    }
    refresh_round(r);
    for (int k = 0; k < n; k++) {
        struct ref_person *p = per[k];
        if (!p) continue;
        if (valid[k]) {
            double dt = p->filt_init ? (t - p->last_meas_ns) / 1e9 : 0;
            dt = fmin(fmax(dt, 0.001), 0.2);
            double xs[AU_N_MEAS];
            for (int m = 0; m < AU_N_MEAS; m++) {
                double rg[3];
                range_of(r, p, m, rg);
                double d = v[k][m] - rg[1];
                xs[m] = fmin(1, fmax(-1, d >= 0 ? d / (rg[2] - rg[1]) : d / (rg[1] - rg[0])));
            }
            /* nose-wing and mouth-width pairs: own share sym, the rest the pair's mean */
            static const int pairs[2][2] = { { AU_M_NOSE_L, AU_M_NOSE_R }, { AU_M_WIDTH_L, AU_M_WIDTH_R } };
            for (int i = 0; i < 2 && sym[k] < 1; i++) {
                int a = pairs[i][0], b = pairs[i][1];
                if (w[k][a] < r->s.conf_min || w[k][b] < r->s.conf_min) continue;
                double mean = (xs[a] + xs[b]) / 2;
                xs[a] = mean + sym[k] * (xs[a] - mean);
                xs[b] = mean + sym[k] * (xs[b] - mean);
            }
            double sw[AU_N_MEAS], swf[AU_N_MEAS], u[AU_N_MEAS];
            int step[AU_N_MEAS];
            /* how clearly the head turns: a steady turn (per angle the smaller of this frame's move and
             * the trend of the frames before where they agree in sign, 1.15..1.65 degrees a frame) or a
             * turn's first large step (below); the rows the fit misplaces on a turning head take
             * move_sigma x that more, in quadrature (the pairs of sym_pairs near-frontal only) */
            double turning = 0;
            for (int i = 0; i < 2 && p->filt_init; i++) {
                int a = i ? AU_M_PITCH : AU_M_YAW;
                double d = xs[a] - p->filt[a], tr = p->trend[a];
                if (d * tr > 0) turning = fmax(turning, fmin(fabs(d), fabs(tr)) * (i ? 30 : 45));
            }
            /* a turn's first large step: the yaw's frame-to-frame change, 2..2.75 degrees */
            double jump = p->filt_init ? smooth01((fabs(xs[AU_M_YAW] - p->yaw_last) * 45 - 2.0) / 0.75) : 0;
            /* as far as the yaw's trend of the frames before agrees, 0.5..1.5 degrees a frame */
            double dyaw = xs[AU_M_YAW] - p->yaw_last, tyaw = p->trend[AU_M_YAW];
            jump *= smooth01((dyaw * tyaw > 0 ? fabs(tyaw) * 45 : 0) - 0.5);
            p->yaw_last = xs[AU_M_YAW];
            double smv = r->s.move_sigma * fmax(smooth01((turning - 1.15) / 0.5), jump);
            for (int m = 0; m < AU_N_MEAS; m++) {
                double rg[3];
                range_of(r, p, m, rg);
                double x = xs[m];
                double bl = fmin(1, fmax(0, (x + 0.25) / 0.5));
                double span = (rg[1] - rg[0]) + bl * ((rg[2] - rg[1]) - (rg[1] - rg[0]));
                double smr = au_measure_pose_held(m) ? smv * sym[k] : smv;   /* the pairs: near-frontal only */
                double mv2 = m < NL && au_measure_move_misfit(m) ? smr * smr : 0;
                double sigw = sqrt(sig[k][m] * sig[k][m] + mv2) / span;
                /* the output filter and the dead zone: the row's measured noise where it is lower */
                double sh = m < NL && w[k][m] >= r->s.conf_min ? noise_share(r, p, m, v[k][m], lsig0[k][m]) : 1;
                double sls = lsig[k][m] * sh;
                sw[m] = sigw;
                swf[m] = sh < 1 ? sqrt(sls * sls + turn[k] * turn[k] + mv2) * (1 + r->perturb_sig) / span : sigw;
                step[m] = p->filt_init && w[k][m] >= r->s.conf_min;
                u[m] = step[m] ? onset_u(p->filt[m], x, r->s.attack_sigmas * swf[m] + 0.01, p->trend[m]) : 0;
                if (!p->filt_init) { p->filt[m] = p->base[m] = m < NL ? 0 : x; p->sigw[m] = swf[m]; }
                out->meas[k][m] = v[k][m];
                out->sig[k][m] = sig[k][m];
            }
            /* how closed the eyes read (this frame's weight or the filtered one before, below rest) */
            double shut = 0;
            for (int e = AU_M_EYE_L; e <= AU_M_EYE_R; e++) shut = fmax(shut, smooth01((fmax(-xs[e], -p->filt[e]) - 0.1) / 0.1));
            /* how still the head is: the yaw / pitch rows against their filtered values, 0.5..1.5 degrees a frame */
            double mv = p->filt_init ? fmax(fabs(xs[AU_M_YAW] - p->filt[AU_M_YAW]) * 45, fabs(xs[AU_M_PITCH] - p->filt[AU_M_PITCH]) * 30) : 0;
            double still = 1 - smooth01(mv - 0.5);
            for (int m = 0; m < AU_N_MEAS; m++) {
                if (!step[m]) continue;
                double x = xs[m], sigwf = swf[m], sigw = sw[m];
                double band = r->s.attack_sigmas * sigwf + 0.01, band0 = r->s.attack_sigmas * sigw + 0.01, y = p->filt[m];
                double rt = 2 * M_PI * r->s.trend_hz * dt, e = x - y;
                p->trend[m] += rt / (1 + rt) * (e - p->trend[m]);
                if (x - y > band) y = x - band;
                else if (x - y < -band) y = x + band;
                double fb = sigwf > 0.1 ? r->s.filter_min_hz * 0.1 / sigwf : r->s.filter_min_hz;
                double rr = 2 * M_PI * fb * dt, alpha = rr / (1 + rr);
                double fb0 = sigw > 0.1 ? r->s.filter_min_hz * 0.1 / sigw : r->s.filter_min_hz;
                double rr0 = 2 * M_PI * fb0 * dt;
                double sx = smooth01((x + 0.05) / 0.1);
                double fk = r->s.follow_hz > 0 ? fast[k] * ((au_measures[m].ch_pos >= 0 ? sx : 0) + (au_measures[m].ch_neg >= 0 ? 1 - sx : 0)) : 0;
                /* the follow on the pair's onset ratio; the dead zone opens on the row's own, as far as the other side agrees */
                int o = r->s.pair_onset ? partner(m) : -1;
                double st = fk * smooth01(((o >= 0 && step[o] ? pair_u(u[m], u[o]) : fabs(u[m])) - 0.5) / 0.4);
                double so = fk * smooth01((fabs(u[m]) - 0.3) / 0.4);
                if (o >= 0) so *= step[o] ? smooth01(4 * (u[m] < 0 ? -u[o] : u[o])) : 0;
                /* rows measured from an eye's points: the brows not while the eyes read closed, the others never */
                if (eye_pts(m)) so *= m <= AU_M_BROW_OUT_R ? 1 - shut : 0;
                so *= still;
                if (st > 0) {
                    double rf = 2 * M_PI * (sigwf > 0.1 ? r->s.follow_hz * 0.1 / sigwf : r->s.follow_hz) * dt, af = rf / (1 + rf);
                    if (af > alpha) alpha += (af - alpha) * st;
                }
                y += alpha * (x - y);
                p->filt[m] += follow[k][m] * (y - p->filt[m]);
                /* the learning gate's filter: the same without the fast follow */
                double yb = p->base[m];
                if (x - yb > band0) yb = x - band0;
                else if (x - yb < -band0) yb = x + band0;
                yb += rr0 / (1 + rr0) * (x - yb);
                p->base[m] += follow[k][m] * (yb - p->base[m]);
                p->sigw[m] = sigwf >= p->sigw[m] ? sigwf : p->sigw[m] + 0.08 * (sigwf - p->sigw[m]);
                /* the dead zone's opening: kept while |y| reads beyond the zone, closed from half of it and on a turned head */
                if (m < NL) {
                    double h = dead_width(r, p->sigw[m]) / 2;
                    double keep = h > 0 ? smooth01((fabs(p->filt[m]) - h) / h) : 1;
                    p->open[m] = (p->open[m] + so * (1 - p->open[m])) * keep * fast[k];
                }
            }
            p->filt_init = 1;
            p->last_meas_ns = t;
        }
        for (int m = 0; m < AU_N_MEAS; m++) out->two[k][m] = fmin(1, fmax(-1, dead(r, m, p->filt[m], p->sigw[m], p->open[m])));
        for (int c = 0; c < AU_N_CH; c++) {
            int sign, m = au_channel_source(c, &sign);
            out->w[k][c] = m < 0 ? 0 : fmax(0, sign * out->two[k][m]);
            out->conf[k][c] = m >= 0 && valid[k] ? w[k][m] : 0;
        }
        for (int j = 0; j < AU_ARKIT_N; j++) {
            double s = 0;
            for (int q = 0; q < 3; q++)
                if (au_arkit[j].ch[q] >= 0) s += out->w[k][au_arkit[j].ch[q]] * au_arkit[j].gain_pct[q] / 100.0;
            out->arkit[k][j] = fmin(1, fmax(0, s));
        }
    }
}

/* SPDX-License-Identifier: Apache-2.0 */
/* test_au.c — the AU engine on synthetic expressive faces (au_synth.h): tables, tracking of
 * commanded activations under head motion and distance, onsets, neutral stability, head-turn
 * decoupling, blink isolation, wink leak, jitter, occlusion, person memory, the fixed point
 * against the double reference, no allocation, ARKit mapping, the OpenFace CSV writer. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include "au/au.h"
#include "au_synth.h"
#include "ref_au.h"
#include "../support/alloc_count.h"
#include "../support/test.h"

#define FPS 30.0
#define FRAME_NS 33333333ull
#define MAXF 3600
#define AMP_SMALL_WINK 0.3   /* measured_noise: a wink of 0.3 of the full lid travel */

static uint8_t arena_mem[4 << 20];
static struct avb_arena arena;

static struct au *open_au(const struct au_settings *s)
{
    struct au *au = NULL;
    avb_arena_init(&arena, "test", arena_mem, sizeof arena_mem);
    int rc = au_open(s, NULL, &arena, &au);
    CHECK_EQ_INT(rc, 0);
    return au;
}

static double pearson(const double *x, const double *y, int n)
{
    double mx = 0, my = 0;
    for (int i = 0; i < n; i++) { mx += x[i]; my += y[i]; }
    mx /= n; my /= n;
    double sxy = 0, sxx = 0, syy = 0;
    for (int i = 0; i < n; i++) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
        syy += (y[i] - my) * (y[i] - my);
    }
    return sxx > 0 && syy > 0 ? sxy / sqrt(sxx * syy) : 0;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}
static double pct(double *v, int n, double p)
{
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    int k = (int)ceil(p * n) - 1;
    return v[k < 0 ? 0 : k >= n ? n - 1 : k];
}

/* Expression pulses: 1 s rest, then raised-cosine attack, hold, release, rest. */
static void pulses(double *a, int n, uint32_t seed, double start_s)
{
    uint32_t s = seed * 7919u + 17u;
    int f = 0;
    for (; f < n && f < (int)(start_s * FPS); f++) a[f] = 0;
    while (f < n) {
        double amp = 0.4 + 0.6 * as_uniform(&s);
        int att = 4 + (int)(as_uniform(&s) * 4), hold = 8 + (int)(as_uniform(&s) * 40);
        int rel = 6 + (int)(as_uniform(&s) * 6), gap = 20 + (int)(as_uniform(&s) * 50);
        for (int k = 0; k < att && f < n; k++, f++) a[f] = amp * 0.5 * (1 - cos(M_PI * (k + 1) / att));
        for (int k = 0; k < hold && f < n; k++, f++) a[f] = amp;
        for (int k = 0; k < rel && f < n; k++, f++) a[f] = amp * 0.5 * (1 + cos(M_PI * (k + 1) / rel));
        for (int k = 0; k < gap && f < n; k++, f++) a[f] = 0;
    }
}

/* Head motion: yaw +-ymax, pitch +-pmax, roll +-5 deg, distance 600..1100 mm, slow. */
static void motion(struct as_view *v, int f, double ymax_deg, double pmax_deg, int depth)
{
    double t = f / FPS, d = M_PI / 180;
    v->yaw = ymax_deg * d * sin(2 * M_PI * t / 7.0);
    v->pitch = pmax_deg * d * sin(2 * M_PI * t / 11.0 + 1);
    v->roll = 5 * d * sin(2 * M_PI * t / 13.0 + 2);
    v->t[2] = 850 + 250 * sin(2 * M_PI * t / 17.0);
    v->t[0] = 60 * sin(2 * M_PI * t / 19.0);
    v->t[1] = 30 * sin(2 * M_PI * t / 23.0);
    v->noise_px = getenv("AU_NOISE") ? atof(getenv("AU_NOISE")) : 0.3;
    v->depth = depth;
    v->depth_noise_mm = 1.5;
}

static struct lm_px_q8 g_pts[AU_MAX_FACES][POSE_POINTS];
static struct pose_result g_pose[AU_MAX_FACES];
static struct au_out g_out;

/* One face: fills in[0] for person p with activations a at frame f. */
static void one_face(struct au *au, const struct as_person *p, const double *a, const struct as_view *v,
                     uint32_t id, int f, uint32_t *seed)
{
    struct au_face_in in = { id, 1, g_pts[0], &g_pose[0], 0, NULL };
    in.pose_ok = as_frame(p, a, v, seed, g_pts[0], &g_pose[0]) == 0;
    CHECK_EQ_INT(au_frame(au, &in, 1, (uint64_t)(f + 1) * FRAME_NS, &g_out), 0);
}

static double cmd[MAXF], est[MAXF];

/* Runs channel ch alone through nf frames; fills cmd/est; returns Pearson r over [from, nf). */
static double track_channel(struct au *au, int ch, int nf, uint32_t seed, double person_amount, int depth,
                            int from, double ymax, double pmax, double start_s)
{
    struct as_person p;
    as_person_make(&p, seed, person_amount);
    pulses(cmd, nf, seed + (uint32_t)ch, start_s);
    uint32_t s = seed;
    double a[AU_N_CH];
    for (int f = 0; f < nf; f++) {
        memset(a, 0, sizeof a);
        a[ch] = cmd[f];
        struct as_view v;
        motion(&v, f, ymax, pmax, depth);
        one_face(au, &p, a, &v, 1, f, &s);
        est[f] = g_out.face[0].w_q15[ch] / 32768.0;
    }
    return pearson(cmd + from, est + from, nf - from);
}

static struct au_settings S;

/* The channels the default scene scripts (AU1, AU2, AU4, AU26, AU45): held to r >= 0.85 each. */
static int scene_channel(int c)
{
    int f = au_channels[c].facs;
    return f == 1 || f == 2 || f == 4 || f == 26 || f == 45;
}

static void note_rs(const char *what, const double *r)
{
    char line[1024];
    int n = 0;
    double sum = 0;
    for (int c = 0; c < AU_N_CH; c++) {
        n += snprintf(line + n, sizeof line - (size_t)n, " %s %.2f", au_channels[c].name, r[c]);
        sum += r[c];
    }
    NOTE("%s: mean r %.3f;%s", what, sum / AU_N_CH, line);
}

TEST(tables)
{
    /* every channel is driven by exactly one measurement side; ARKit list complete */
    for (int c = 0; c < AU_N_CH; c++) {
        int sign, n = 0;
        CHECK(au_channel_source(c, &sign) >= 0);
        for (int m = 0; m < AU_N_MEAS; m++) n += (au_measures[m].ch_pos == c) + (au_measures[m].ch_neg == c);
        CHECK_EQ_INT(n, 1);
    }
    CHECK(strcmp(au_arkit[0].name, "eyeBlinkLeft") == 0);
    CHECK(strcmp(au_arkit[17].name, "jawOpen") == 0);
    CHECK(strcmp(au_arkit[43].name, "browInnerUp") == 0);
    CHECK(strcmp(au_arkit[51].name, "tongueOut") == 0);
    for (int i = 0; i < AU_ARKIT_N; i++)
        for (int j = i + 1; j < AU_ARKIT_N; j++) CHECK(strcasecmp(au_arkit[i].name, au_arkit[j].name) != 0);
    /* the priors' rest is what the canonical face measures (frontal, no noise, 700 mm) */
    struct au *au = open_au(&S);
    struct as_person p;
    as_person_make(&p, 0, 0);
    struct as_view v = { 0, 0, 0, { 0, 0, 700 }, 0, 0, 0 };
    uint32_t s = 1;
    one_face(au, &p, NULL, &v, 1, 0, &s);
    for (int m = 0; m < AU_M_YAW; m++) {
        double got = g_out.face[0].meas_q16[m] / 65536.0;
        if (fabs(got - au_measures[m].p_rest) > 0.004) NOTE("%s: %.4f vs prior rest %.4f", au_measures[m].name, got, au_measures[m].p_rest);
        CHECK_NEAR(got, au_measures[m].p_rest, 0.004);
    }
    /* and each channel's synthetic field moves its own measurement the documented way */
    for (int c = 0; c < AU_N_CH; c++) {
        double a[AU_N_CH] = { 0 };
        a[c] = 1;
        one_face(au, &p, a, &v, 1, 1, &s);
        int sign, m = au_channel_source(c, &sign);
        double d = g_out.face[0].meas_q16[m] / 65536.0 - au_measures[m].p_rest;
        CHECK(d * sign > 0.015);
    }
}

TEST(tracks_commanded_activation)
{
    double rs[AU_N_CH];
    for (int c = 0; c < AU_N_CH; c++) {
        struct au *au = open_au(&S);
        rs[c] = track_channel(au, c, 900, 100u + (uint32_t)c, 1.0, 0, 0, 20, 10, 1.0);
        CHECK(rs[c] >= (scene_channel(c) ? 0.85 : -0.05));
    }
    note_rs("30 s per channel, PnP, yaw +-20, pitch +-10, 600..1100 mm, 0.3 px", rs);
    double sum = 0;
    for (int c = 0; c < AU_N_CH; c++) sum += rs[c];
    CHECK(sum / AU_N_CH >= 0.65);   /* docs/au.md 9: lowered from 0.86 (turn_sigma, first-sample rest) */
}

TEST(tracks_with_depth)
{
    double rs[AU_N_CH];
    for (int c = 0; c < AU_N_CH; c++) {
        struct au *au = open_au(&S);
        rs[c] = track_channel(au, c, 900, 300u + (uint32_t)c, 1.0, 1, 0, 20, 10, 1.0);
        CHECK(rs[c] >= (scene_channel(c) ? 0.85 : -0.05));
    }
    note_rs("the same with depth points (1.5 mm depth noise)", rs);
    double sum = 0;
    for (int c = 0; c < AU_N_CH; c++) sum += rs[c];
    CHECK(sum / AU_N_CH >= 0.62);   /* docs/au.md 9: lowered from 0.85 */
}

TEST(first_three_seconds)
{
    double rs[AU_N_CH], sum = 0;
    for (int c = 0; c < AU_N_CH; c++) {
        struct au *au = open_au(&S);
        rs[c] = track_channel(au, c, 90, 500u + (uint32_t)c, 1.0, 0, 0, 10, 5, 0.3);
        sum += rs[c];
    }
    note_rs("first 3 s of a new face (expressions from 0.3 s)", rs);
    CHECK(sum / AU_N_CH >= 0.65);   /* docs/au.md 9: lowered from 0.78 */
}

TEST(onset_latency)
{
    int worst = 0;
    for (int c = 0; c < AU_N_CH; c++) {
        struct au *au = open_au(&S);
        struct as_person p;
        as_person_make(&p, 700u + (uint32_t)c, 1.0);
        uint32_t s = 9;
        double a[AU_N_CH];
        int step = 300, lat = -1;
        double plateau = 0;
        static double e[400];
        for (int f = 0; f < 400; f++) {
            memset(a, 0, sizeof a);
            /* a few expressions to learn from, then a step at frame `step` */
            if ((f > 60 && f < 90) || (f > 150 && f < 200)) a[c] = 1;
            if (f >= step) a[c] = 1;
            struct as_view v;
            motion(&v, f, 10, 5, 0);
            one_face(au, &p, a, &v, 1, f, &s);
            e[f] = g_out.face[0].w_q15[c] / 32768.0;
        }
        for (int f = step + 15; f < step + 45; f++) plateau += e[f] / 30;
        for (int f = step; f < 400; f++)
            if (e[f] >= 0.5 * plateau) { lat = f - step; break; }
        if (lat > worst) worst = lat;
        if (lat < 0 || lat > 2) NOTE("%s: onset latency %d frames (plateau %.2f)", au_channels[c].name, lat, plateau);
        CHECK(lat >= 0 && lat <= 2);
        CHECK(plateau > 0.25);
    }
    NOTE("step onsets: worst latency to half the plateau %d frame(s)", worst);
}

/* A bilateral ramp onset (both sides 0 -> amp over 9 frames, as the default scene's expressions)
 * of channel pair cl / cl + 1 on a near-frontal face: the latency of the mean of the two sides
 * past half its peak over its baseline, against the command's (the eval's definition, frames). */
static int ramp_latency(const struct au_settings *set, int cl, double amp, uint32_t seed)
{
    struct au *au = open_au(set);
    struct as_person p;
    as_person_make(&p, seed, 1.0);
    uint32_t s = seed;
    double a[AU_N_CH];
    enum { RAMP = 300, NF = 350 };
    static double e[NF], c[NF];
    for (int f = 0; f < NF; f++) {
        memset(a, 0, sizeof a);
        /* a few expressions to learn from, then the ramp at RAMP */
        if ((f > 60 && f < 90) || (f > 150 && f < 200)) a[cl] = a[cl + 1] = 1;
        c[f] = f < RAMP ? 0 : amp * fmin(1, (f - RAMP + 1) / 9.0);
        if (f >= RAMP) a[cl] = a[cl + 1] = c[f];
        struct as_view v;
        motion(&v, f, 2, 2, 0);
        one_face(au, &p, a, &v, 1, f, &s);
        e[f] = (g_out.face[0].w_q15[cl] + g_out.face[0].w_q15[cl + 1]) / 65536.0;
    }
    int cc = RAMP, ec = RAMP - 10;
    while (c[cc] < amp / 2) cc++;
    double base = 0, peak = 0;
    for (int f = RAMP - 10; f < RAMP; f++) base += e[f] / 10;
    for (int f = RAMP - 10; f < NF; f++) if (e[f] > peak) peak = e[f];
    while (ec < NF - 1 && e[ec] < base + (peak - base) / 2) ec++;
    return peak - base >= 0.05 ? ec - cc : 99;
}

/* docs/au.md 4 (the dead zone opened by an onset): the bilateral ramps of the brows and the lip
 * corners reach half their peak within 2 frames (1 each); with onset_open 0 and pair_onset off
 * the dead zone's half width comes on top (2, 2, 2, 4). */
TEST(ramp_onset)
{
    static const int pairs[4] = { AU_CH_AU01_L, AU_CH_AU02_L, AU_CH_AU04_L, AU_CH_AU12_L };
    struct au_settings off = S;
    off.onset_open = 0;
    off.pair_onset = false;
    int worst = 0, worst_off = 0, sum = 0, sum_off = 0;
    char line[256] = "";
    size_t ln = 0;
    for (int i = 0; i < 4; i++) {
        int l = ramp_latency(&S, pairs[i], 0.6, 1300u + (uint32_t)i);
        int lo = ramp_latency(&off, pairs[i], 0.6, 1300u + (uint32_t)i);
        ln += (size_t)snprintf(line + ln, sizeof line - ln, " %.4s %+d (%+d)", au_channels[pairs[i]].name, l, lo);
        if (l > worst) worst = l;
        if (lo > worst_off) worst_off = lo;
        sum += l;
        sum_off += lo;
        CHECK(l <= 2);
    }
    NOTE("bilateral 9-frame ramps to 0.6, frontal, 0.3 px: latency of the two sides' mean to half its peak (onset_open 0, pair_onset off):%s", line);
    CHECK(sum < sum_off);
}

TEST(neutral_stability)
{
    double worst_canon = 0, worst_person = 0;
    static double all[6 * 300 * AU_N_CH];
    int na = 0;
    for (int person = 0; person < 6; person++) {
        struct au *au = open_au(&S);
        struct as_person p;
        as_person_make(&p, 900u + (uint32_t)person, person == 0 ? 0 : 1.0);
        uint32_t s = 3;
        for (int f = 0; f < 300; f++) {
            struct as_view v;
            motion(&v, f, 10, 5, 0);
            one_face(au, &p, NULL, &v, 1, f, &s);
            for (int c = 0; c < AU_N_CH; c++) {
                double w = g_out.face[0].w_q15[c] / 32768.0;
                if (person == 0 && w > worst_canon) worst_canon = w;
                if (person > 0 && f >= 60 && w > worst_person) worst_person = w;
                if (f >= 60) all[na++] = w;
            }
        }
    }
    double p99 = pct(all, na, 0.99), p999 = pct(all, na, 0.999);
    NOTE("neutral (6 persons, 10 s, 0.3 px, moving): population face from frame 1 max %.3f; 5 other persons after 2 s max %.3f; all channel-frames after 2 s p99 %.3f, p99.9 %.3f",
         worst_canon, worst_person, p99, p999);
    CHECK(p99 <= 0.05);
    CHECK(worst_canon <= 0.35);     /* docs/au.md 9: raised from 0.3 */
}

/* The turn used by pose_hold and sym_pairs: the engine and the double reference opened with the
 * same settings on one synthetic person; each frame is frontal until frame 240, then turns to 30
 * degrees of yaw over 15 frames and holds it, with AU20_L at a20. */
struct turn_run {
    struct au *au;
    struct ref_au ref;
    struct ref_out rout;
    struct as_person p;
    uint32_t s;
};

static void turn_open(struct turn_run *t, const struct au_settings *set, uint32_t person_seed, uint32_t noise_seed)
{
    t->au = open_au(set);
    ref_au_open(&t->ref, set, NULL);
    as_person_make(&t->p, person_seed, 1.0);
    t->s = noise_seed;
}

static void turn_frame(struct turn_run *t, int f, double a20)
{
    double a[AU_N_CH] = { 0 };
    double g = f < 240 ? 0 : f < 255 ? (f - 239) / 15.0 : 1;
    a[AU_CH_AU20_L] = a20;
    struct as_view v = { 30 * g * M_PI / 180, 0, 0, { 0, 0, 800 }, 0.3, 0, 0 };
    struct au_face_in in = { 1, 1, g_pts[0], &g_pose[0], 0, NULL };
    in.pose_ok = as_frame(&t->p, a, &v, &t->s, g_pts[0], &g_pose[0]) == 0;
    CHECK_EQ_INT(au_frame(t->au, &in, 1, (uint64_t)(f + 1) * FRAME_NS, &g_out), 0);
    ref_au_frame(&t->ref, &in, 1, (uint64_t)(f + 1) * FRAME_NS, &t->rout);
}

/* hold_yaw_deg: the rows the landmark model misplaces on a turned face (nose wing, mouth-corner
 * width) keep their weight while the head is turned. An AU20_L set frontally is released once the
 * head is at 30 degrees of yaw: with the hold its filtered weight stays (the output moves only by
 * the dead zone's sigma, 0.09 measured), without it (the default) it follows the face back to 0;
 * the double reference mirrors the hold. */
static double hold_run(double hold_yaw_deg, double *ref_w)
{
    struct au_settings set = S;
    set.hold_yaw_deg = hold_yaw_deg;
    set.sym_yaw_deg = 90;   /* one-sided at any yaw (sym_pairs below): the hold alone */
    static struct turn_run t;
    turn_open(&t, &set, 1200u, 7);
    double before = 0;
    for (int f = 0; f < 300; f++) {
        turn_frame(&t, f, f >= 150 && f < 270 ? 0.8 : 0);   /* released once turned */
        if (f == 269) before = g_out.face[0].w_q15[AU_CH_AU20_L] / 32768.0;   /* turned, before the release */
    }
    *ref_w = fmax(0, t.rout.two[0][AU_M_WIDTH_L]);
    double after = g_out.face[0].w_q15[AU_CH_AU20_L] / 32768.0;
    NOTE("hold_yaw_deg %.0f: AU20_L at 30 deg yaw %.3f, %.3f after its release (double %.3f)", hold_yaw_deg, before, after, *ref_w);
    CHECK(before >= 0.3);
    CHECK(fabs(after - *ref_w) <= 0.02);
    return after - before;
}

TEST(pose_hold)
{
    double rw;
    CHECK(fabs(hold_run(5, &rw)) <= 0.15);   /* held */
    CHECK(hold_run(90, &rw) <= -0.3);        /* followed the release */
}

/* sym_yaw_deg: a turned face's nose-wing and mouth-width rows take the mean of the two sides. A
 * one-sided AU20_L held while the head turns to 30 degrees: frontal it is one-sided, turned both
 * sides read the same half; the double reference agrees. */
TEST(sym_pairs)
{
    static struct turn_run t;
    turn_open(&t, &S, 1300u, 11);
    double fl = 0, fr = 0, tl = 0, tr = 0, dref = 0;
    for (int f = 0; f < 330; f++) {
        turn_frame(&t, f, f >= 150 ? 0.8 : 0);
        double l = g_out.face[0].two_q15[AU_M_WIDTH_L] / 32768.0, r = g_out.face[0].two_q15[AU_M_WIDTH_R] / 32768.0;
        if (f >= 200 && f < 240) { fl += l / 40; fr += r / 40; }
        if (f >= 290) { tl += l / 40; tr += r / 40; }
        double d = fabs(l - t.rout.two[0][AU_M_WIDTH_L]);
        if (d > dref) dref = d;
    }
    NOTE("one-sided AU20_L 0.8: frontal corner_out L / R %.3f / %.3f, at 30 deg yaw %.3f / %.3f; double max |d| %.3f", fl, fr, tl, tr, dref);
    CHECK(fl >= 0.3 && fr <= 0.05);          /* one-sided while frontal */
    CHECK(fabs(tl - tr) <= 0.05 && tl >= 0.1); /* the pair's mean when turned */
    CHECK(dref <= 0.02);
}

TEST(head_turn_decoupling)
{
    static const double poses[4][2] = { { 30, 0 }, { -30, 0 }, { 0, 20 }, { 0, -20 } };
    double worst = 0;
    static double all[3 * 240 * AU_N_CH];
    int na = 0;
    for (int person = 0; person < 3; person++) {
        struct au *au = open_au(&S);
        struct as_person p;
        as_person_make(&p, 1100u + (uint32_t)person, 1.0);
        uint32_t s = 5;
        int f = 0;
        for (; f < 90; f++) {
            struct as_view v = { 0, 0, 0, { 0, 0, 800 }, 0.3, 0, 0 };
            one_face(au, &p, NULL, &v, 1, f, &s);
        }
        for (int k = 0; k < 4; k++)
            for (int j = 0; j < 60; j++, f++) {
                /* turn over 15 frames, then hold */
                double g = j < 15 ? (j + 1) / 15.0 : 1;
                struct as_view v = { poses[k][0] * g * M_PI / 180, poses[k][1] * g * M_PI / 180, 0, { 0, 0, 800 }, 0.3, 0, 0 };
                one_face(au, &p, NULL, &v, 1, f, &s);
                for (int c = 0; c < AU_N_CH; c++) {
                    double w = g_out.face[0].w_q15[c] / 32768.0;
                    if (w > worst) worst = w;
                    all[na++] = w;
                }
            }
    }
    double p95 = pct(all, na, 0.95), p99 = pct(all, na, 0.99);
    NOTE("neutral at yaw +-30 / pitch +-20 (3 persons): channel weights p95 %.3f, p99 %.3f, max %.3f", p95, p99, worst);
    CHECK(p95 <= 0.1);
}

/* Pulses of the given channels (activation 1); returns the max of watched channels and fills peak. */
static void pulse_run(int n_on, const int *on, double *peak_on, int n_watch, const int *watch, double *max_watch, uint32_t seed)
{
    struct au *au = open_au(&S);
    struct as_person p;
    as_person_make(&p, seed, 1.0);
    uint32_t s = seed;
    double a[AU_N_CH];
    *peak_on = 0;
    *max_watch = 0;
    for (int f = 0; f < 600; f++) {
        memset(a, 0, sizeof a);
        int ph = f % 60;
        double b = f >= 60 && ph < 8 ? sin(M_PI * (ph + 1) / 9.0) : 0; /* ~270 ms blinks every 2 s */
        for (int k = 0; k < n_on; k++) a[on[k]] = b;
        struct as_view v;
        motion(&v, f, 15, 8, 0);
        one_face(au, &p, a, &v, 1, f, &s);
        for (int k = 0; k < n_on; k++) {
            double w = g_out.face[0].w_q15[on[k]] / 32768.0;
            if (w > *peak_on) *peak_on = w;
        }
        for (int k = 0; k < n_watch; k++) {
            double w = g_out.face[0].w_q15[watch[k]] / 32768.0;
            if (w > *max_watch) *max_watch = w;
        }
    }
}

TEST(blink_isolation)
{
    int on[2] = { AU_CH_AU45_L, AU_CH_AU45_R };
    int brows[6] = { AU_CH_AU01_L, AU_CH_AU01_R, AU_CH_AU02_L, AU_CH_AU02_R, AU_CH_AU04_L, AU_CH_AU04_R };
    double peak, leak;
    pulse_run(2, on, &peak, 6, brows, &leak, 1301);
    NOTE("blinks: AU45 peak %.3f, brow channels max %.3f", peak, leak);
    CHECK(peak >= 0.8);
    CHECK(leak <= 0.05);
}

TEST(wink_leak)
{
    int on[1] = { AU_CH_AU45_L }, other[1] = { AU_CH_AU45_R };
    double peak, leak;
    pulse_run(1, on, &peak, 1, other, &leak, 1401);
    NOTE("left wink: AU45_L peak %.3f, AU45_R max %.3f", peak, leak);
    CHECK(peak >= 0.8);
    CHECK(leak <= 0.1);
    int on2[1] = { AU_CH_AU45_R }, other2[1] = { AU_CH_AU45_L };
    pulse_run(1, on2, &peak, 1, other2, &leak, 1402);
    NOTE("right wink: AU45_R peak %.3f, AU45_L max %.3f", peak, leak);
    CHECK(peak >= 0.8);
    CHECK(leak <= 0.1);
}

/* Small winks (AU45_L at amp) on a still frontal face whose landmark noise is noise_px; returns the
 * wink's peak, the largest other channel weight (*leak) and the largest difference from the double
 * reference (*dref). */
static double small_wink_run(const struct au_settings *set, double amp, double noise_px, double *leak, double *dref)
{
    struct au *au = open_au(set);
    static struct ref_au ref;
    static struct ref_out rout;
    ref_au_open(&ref, set, NULL);
    struct as_person p;
    as_person_make(&p, 1451, 1.0);
    uint32_t s = 1452;
    double a[AU_N_CH], peak = 0;
    *leak = *dref = 0;
    for (int f = 0; f < 900; f++) {
        memset(a, 0, sizeof a);
        int ph = f % 90;
        a[AU_CH_AU45_L] = f >= 300 && ph < 8 ? amp * sin(M_PI * (ph + 1) / 9.0) : 0;
        struct as_view v = { 0.02, 0.03, 0, { 0, 0, 800 }, noise_px, 0, 0 };
        one_face(au, &p, a, &v, 1, f, &s);
        struct au_face_in in = { 1, 1, g_pts[0], &g_pose[0], g_out.face[0].valid, NULL };
        ref_au_frame(&ref, &in, 1, (uint64_t)(f + 1) * FRAME_NS, &rout);
        for (int c = 0; c < AU_N_CH; c++) {
            double w = g_out.face[0].w_q15[c] / 32768.0, d = fabs(w - rout.w[0][c]);
            if (d > *dref) *dref = d;
            if (f < 300) continue;
            if (c == AU_CH_AU45_L) { if (w > peak) peak = w; }
            else if (w > *leak) *leak = w;
        }
    }
    return peak;
}

TEST(measured_noise)
{
    /* landmarks 10x quieter than the model's 0.3 px: the rows' measured noise shrinks the band and
     * the dead zone, and a wink too small for the model's band reads; with noise_floor 1 (off) it
     * does not. At the model's noise the two agree closely (the estimate stays near the model). */
    struct au_settings on = S, off = S;
    off.noise_floor = 1;
    double lk_on, lk_off, d_on, d_off;
    double p_on = small_wink_run(&on, AMP_SMALL_WINK, 0.03, &lk_on, &d_on);
    double p_off = small_wink_run(&off, AMP_SMALL_WINK, 0.03, &lk_off, &d_off);
    NOTE("small wink (AU45_L %.2f), 0.03 px landmarks: peak %.3f with the measured noise, %.3f without (noise_floor 1); other channels max %.3f / %.3f; fixed vs double max %.4f / %.4f",
         AMP_SMALL_WINK, p_on, p_off, lk_on, lk_off, d_on, d_off);
    double lm_on, lm_off, dm_on, dm_off;
    double q_on = small_wink_run(&on, AMP_SMALL_WINK, 0.3, &lm_on, &dm_on);
    double q_off = small_wink_run(&off, AMP_SMALL_WINK, 0.3, &lm_off, &dm_off);
    NOTE("the same at the model's 0.3 px: peak %.3f / %.3f, other channels max %.3f / %.3f; fixed vs double max %.4f / %.4f",
         q_on, q_off, lm_on, lm_off, dm_on, dm_off);
    CHECK(p_on >= p_off + 0.1);   /* measured 0.259 / 0.127 */
    CHECK(lk_on <= 0.05);
    CHECK(d_on <= 0.01);
    CHECK(fabs(q_on - q_off) <= 0.02);   /* measured 0.170 / 0.170 */
}

TEST(jitter_held_expression)
{
    static double d[AU_N_CH * 300], dn[AU_N_CH * 300];
    int nd = 0, nn = 0;
    int held[5] = { AU_CH_AU12_L, AU_CH_AU12_R, AU_CH_AU01_L, AU_CH_AU01_R, AU_CH_AU25 };
    struct au *au = open_au(&S);
    struct as_person p;
    as_person_make(&p, 1501, 1.0);
    uint32_t s = 11;
    double a[AU_N_CH];
    double prev[AU_N_CH] = { 0 };
    for (int f = 0; f < 600; f++) {
        memset(a, 0, sizeof a);
        if (f >= 300) { a[AU_CH_AU12_L] = a[AU_CH_AU12_R] = 0.6; a[AU_CH_AU01_L] = a[AU_CH_AU01_R] = 0.5; a[AU_CH_AU25] = 0.5; }
        struct as_view v = { 0.1, 0.05, 0, { 0, 0, 900 }, 0.3, 0, 0 };
        one_face(au, &p, a, &v, 1, f, &s);
        for (int c = 0; c < AU_N_CH; c++) {
            double w = g_out.face[0].w_q15[c] / 32768.0;
            int is_held = 0;
            for (int k = 0; k < 5; k++) is_held |= held[k] == c;
            if (f >= 330 && is_held) d[nd++] = fabs(w - prev[c]);
            if (f >= 330 && !is_held) dn[nn++] = fabs(w - prev[c]);
            prev[c] = w;
        }
        if (f == 599)
            NOTE("held: AU12_L %.3f AU01_L %.3f AU25 %.3f", g_out.face[0].w_q15[AU_CH_AU12_L] / 32768.0,
                 g_out.face[0].w_q15[AU_CH_AU01_L] / 32768.0, g_out.face[0].w_q15[AU_CH_AU25] / 32768.0);
    }
    double p95 = pct(d, nd, 0.95), mx = pct(d, nd, 1.0), p95n = pct(dn, nn, 0.95), mxn = pct(dn, nn, 1.0);
    NOTE("held expression (AU12 0.6, AU1 0.5, AU25 0.5) at 900 mm, 0.3 px noise: frame-to-frame change of the held channels p95 %.4f, max %.4f; other channels p95 %.4f, max %.4f", p95, mx, p95n, mxn);
    CHECK(p95n <= 0.02);
    CHECK(p95 <= 0.02);
    CHECK(g_out.face[0].w_q15[AU_CH_AU12_L] > 8000);
}

TEST(occlusion_and_extreme_pose)
{
    struct au *au = open_au(&S);
    struct as_person p;
    as_person_make(&p, 1601, 1.0);
    uint32_t s = 13;
    double a[AU_N_CH] = { 0 };
    struct as_view v = { 0, 0, 0, { 0, 0, 800 }, 0.3, 0, 0 };
    for (int f = 0; f < 60; f++) {
        a[AU_CH_AU12_L] = f >= 30 ? 1 : 0;
        one_face(au, &p, a, &v, 1, f, &s);
    }
    q15_t held = g_out.face[0].w_q15[AU_CH_AU12_L];
    CHECK(held > 16000);
    CHECK(g_out.face[0].conf_q15[AU_CH_AU12_L] > 30000);
    /* a hand over the mouth: the mouth points flagged occluded, the smile released under it */
    a[AU_CH_AU12_L] = 0;
    struct au_face_in in = { 1, 1, g_pts[0], &g_pose[0], 1, NULL };
    for (int f = 60; f < 70; f++) {
        CHECK_EQ_INT(as_frame(&p, a, &v, &s, g_pts[0], &g_pose[0]), 0);
        for (int i = 48; i < 68; i++) g_pose[0].flags[i] |= POSE_PT_OCCLUDED;
        CHECK_EQ_INT(au_frame(au, &in, 1, (uint64_t)(f + 1) * FRAME_NS, &g_out), 0);
    }
    CHECK_EQ_INT(g_out.face[0].conf_q15[AU_CH_AU12_L], 0);
    CHECK_EQ_INT(g_out.face[0].w_q15[AU_CH_AU12_L], held);        /* held, not released */
    CHECK(g_out.face[0].conf_q15[AU_CH_AU01_L] > 30000);          /* the brows still measured */
    /* extreme yaw: confidence 0 */
    struct as_view vx = { 60 * M_PI / 180, 0, 0, { 0, 0, 800 }, 0.3, 0, 0 };
    one_face(au, &p, a, &vx, 1, 70, &s);
    CHECK(g_out.face[0].conf_q15[AU_CH_AU01_L] < 1000);
    /* coasting track: held, valid 0 */
    struct au_face_in co = { 1, 0, g_pts[0], &g_pose[0], 1, NULL };
    CHECK_EQ_INT(au_frame(au, &co, 1, 72 * FRAME_NS, &g_out), 0);
    CHECK_EQ_INT(g_out.face[0].valid, 0);
    CHECK_EQ_INT(g_out.face[0].w_q15[AU_CH_AU12_L], held);
    CHECK(au_known(au, 1));
}

TEST(person_memory)
{
    struct au_settings s2 = S;
    s2.max_persons = 2;
    s2.retain_s = 10;
    struct au *au = open_au(&s2);
    struct as_person p;
    as_person_make(&p, 1701, 1.0);
    uint32_t s = 17;
    double a[AU_N_CH] = { 0 };
    struct as_view v = { 0, 0, 0, { 0, 0, 800 }, 0.3, 0, 0 };
    int f = 0;
    for (; f < 300; f++) {
        a[AU_CH_AU12_L] = a[AU_CH_AU12_R] = (f / 40) % 2 ? 1.0 : 0;   /* strong smiles */
        one_face(au, &p, a, &v, 7, f, &s);
    }
    q16_t learnt = g_out.face[0].range_q16[AU_M_CORNER_L][1];
    q16_t prior = au_measures[AU_M_CORNER_L].p_rest_q16;
    CHECK(abs(learnt - prior) > 200);                     /* this person's rest differs from the prior */
    /* the track is lost; a new id 9 appears: without a hand-over it starts afresh, its first
     * sample taken as its rest (the learnt ranges are not used) */
    a[AU_CH_AU12_L] = a[AU_CH_AU12_R] = 0;
    one_face(au, &p, a, &v, 9, f++, &s);
    q16_t fresh = g_out.face[0].range_q16[AU_M_CORNER_L][1];
    CHECK_EQ_INT(fresh, g_out.face[0].meas_q16[AU_M_CORNER_L]);
    CHECK_EQ_INT(g_out.face[0].frames, 1);
    CHECK(au_known(au, 7));
    /* the caller says 9 is 7: the ranges come back */
    CHECK_EQ_INT(au_link(au, 9, 7), 0);
    one_face(au, &p, a, &v, 9, f++, &s);
    CHECK(abs(g_out.face[0].range_q16[AU_M_CORNER_L][1] - learnt) < 200);
    CHECK(!au_known(au, 7));
    CHECK_EQ_INT(au_link(au, 11, 7), -ENOENT);
    /* two slots: ids 20 and 21 evict the least recently seen (9) */
    one_face(au, &p, a, &v, 20, f++, &s);
    one_face(au, &p, a, &v, 21, f++, &s);
    CHECK(!au_known(au, 9));
    CHECK(au_known(au, 20) && au_known(au, 21));
    /* forgotten after retain_s */
    one_face(au, &p, a, &v, 21, f + 400, &s);
    CHECK(!au_known(au, 20));
    CHECK_EQ_INT(au_forget(au, 21), 0);
    CHECK(!au_known(au, 21));
    CHECK_EQ_INT(au_forget(au, 21), -ENOENT);
}

/* Four persons with random expressions and motion; fixed vs the double reference. */
static long g_cmp_n, g_cmp_over;
static double g_cmp_sum, g_meas_worst, g_floor_worst, g_sig_worst;
#define PERTURB_IOD 0.00004   /* measurements, +-PERTURB_IOD / 2 white (the fixed path: 0.00002..0.00004) */
#define PERTURB_SIG 0.0002    /* sigmas scaled by 1.0002 (the fixed path: 0.01..0.02 %) */
static double run_vs_ref(const struct au_settings *set, int nf, int depth, int check_alloc, long *allocs)
{
    g_cmp_n = g_cmp_over = 0;
    g_cmp_sum = g_meas_worst = 0;
    struct au *au = open_au(set);
    static struct ref_au ref, ref2;
    static struct ref_out rout2;
    ref_au_open(&ref, set, NULL);
    ref_au_open(&ref2, set, NULL);
    ref2.perturb = PERTURB_IOD;
    ref2.perturb_sig = PERTURB_SIG;
    g_floor_worst = g_sig_worst = 0;
    struct as_person p[AU_MAX_FACES];
    static double act[AU_MAX_FACES][AU_N_CH][MAXF];
    for (int k = 0; k < AU_MAX_FACES; k++) {
        as_person_make(&p[k], 1800u + (uint32_t)k, 1.0);
        for (int c = 0; c < AU_N_CH; c++) pulses(act[k][c], nf, 1900u + (uint32_t)(k * 64 + c), 0.5 + 0.1 * c);
    }
    uint32_t s = 19;
    double worst = 0;
    struct au_face_in in[AU_MAX_FACES];
    static struct ref_out rout;
    long n_alloc = 0;
    for (int f = 0; f < nf; f++) {
        int n = 0;
        for (int k = 0; k < AU_MAX_FACES; k++) {
            if (k == 3 && (f / 300) % 2) continue; /* the fourth face comes and goes */
            double a[AU_N_CH];
            for (int c = 0; c < AU_N_CH; c++) a[c] = act[k][c][f] * (c % 3 == k % 3 ? 1 : 0.5);
            a[AU_CH_AU45_L] = a[AU_CH_AU45_R] = (f + 17 * k) % 90 < 6 ? 1 : 0;
            struct as_view v;
            motion(&v, f + 97 * k, 20, 10, depth);
            v.t[0] += (k - 1.5) * 220;
            in[n] = (struct au_face_in){ 100u + (uint32_t)k, 1, g_pts[n], &g_pose[n], 0, NULL };
            in[n].pose_ok = as_frame(&p[k], a, &v, &s, g_pts[n], &g_pose[n]) == 0;
            n++;
        }
        uint64_t t = (uint64_t)(f + 1) * FRAME_NS;
        if (check_alloc) alloc_count_arm();
        int rc = au_frame(au, in, n, t, &g_out);
        if (check_alloc) { alloc_count_disarm(); n_alloc += alloc_count_allocations(); }
        CHECK_EQ_INT(rc, 0);
        ref_au_frame(&ref, in, n, t, &rout);
        /* the algorithm's own conditioning: the reference against itself with every measurement
         * moved by up to +-PERTURB_IOD (the fixed path's measurement error is below it) */
        ref_au_frame(&ref2, in, n, t, &rout2);
        for (int k = 0; k < n; k++)
            for (int c = 0; c < AU_N_CH; c++) {
                double dd = fabs(rout2.w[k][c] - rout.w[k][c]);
                if (dd > g_floor_worst) g_floor_worst = dd;
            }
        for (int k = 0; k < n; k++) {
            for (int c = 0; c < AU_N_CH; c++) {
                double dd = fabs(g_out.face[k].w_q15[c] / 32768.0 - rout.w[k][c]);
                if (dd > worst) worst = dd;
                g_cmp_n++;
                g_cmp_over += dd > 0.01;
                g_cmp_sum += dd;
            }
            for (int m = 0; m < AU_N_MEAS; m++) {
                double dd = fabs(g_out.face[k].two_q15[m] / 32768.0 - rout.two[k][m]);
                if (dd > worst) worst = dd;
                double dm = fabs(g_out.face[k].meas_q16[m] / 65536.0 - rout.meas[k][m]);
                if (m < AU_M_YAW && g_out.face[k].sigma_q16[m] != Q16_MAX && rout.sig[k][m] > 0) {
                    /* relative, beyond the half step of the Q16 output (the engine keeps it in Q24) */
                    double rs = (fabs(g_out.face[k].sigma_q16[m] / 65536.0 - rout.sig[k][m]) - 0.5 / 65536) / rout.sig[k][m];
                    if (rs > g_sig_worst) g_sig_worst = rs;
                }
                if (dm > g_meas_worst) g_meas_worst = dm;
            }
            for (int j = 0; j < AU_ARKIT_N; j++) {
                double dd = fabs(g_out.face[k].arkit_q15[j] / 32768.0 - rout.arkit[k][j]);
                if (dd > worst) worst = dd;
            }
        }
    }
    if (allocs) *allocs = n_alloc;
    return worst;
}

TEST(fixed_vs_double)
{
    /* The measurements and their sigmas depend on this frame only: they must agree closely. The
     * weights carry state (histograms, k-means ranges, filter) fed back through the learning
     * gate; every step of the algorithm is continuous in its inputs (split bins, soft mode,
     * blended spans), but the rest of an expressive person can walk into a frequent expression
     * (a mean shift that is not contractive), so small differences grow there: the double
     * reference against itself with measurements moved by +-PERTURB_IOD/2 and sigmas by
     * PERTURB_SIG separates by up to 0.03 (printed, the algorithm's own conditioning): the
     * engine keeps the learnt rows' measurements, histogram moments, centroids and ranges in Q24
     * inside, so its own differences stay far below that perturbation. Three
     * sequences: PnP twice (the pose fit starts warm the second time), depth once. */
    double w[3], l[3], f[3], a[3], dm[3], ds[3];
    for (int r = 0; r < 3; r++) {
        w[r] = run_vs_ref(&S, r == 2 ? 1800 : MAXF, r == 2, 0, NULL);
        l[r] = g_floor_worst; f[r] = (double)g_cmp_over / g_cmp_n; a[r] = g_cmp_sum / g_cmp_n;
        dm[r] = g_meas_worst; ds[r] = g_sig_worst;
        NOTE("fixed vs double, 4 faces, %s: measurements max |dm| %.6f IOD, sigma max %.3f %% (beyond the Q16 output step); weights mean |dw| %.5f, %.2f %% over 0.01, max %.3f (double vs double moved by %.0e IOD, sigma x %.4f: max %.3f)",
             r == 0 ? "120 s PnP" : r == 1 ? "120 s PnP again" : "60 s depth", dm[r], 100 * ds[r], a[r], 100 * f[r], w[r], PERTURB_IOD, 1 + PERTURB_SIG, l[r]);
        CHECK(dm[r] <= 0.0001);            /* was 0.0005 (Q16 rays) */
        CHECK(ds[r] <= 0.0005);
        CHECK(a[r] <= 0.005);              /* restored from 0.01 */
        CHECK(f[r] <= 0.01);               /* was 0.03 */
        CHECK(w[r] <= 0.01);               /* any weight; measured 0.004 / 0.003 (0.041 / 0.026 with the k-means, the measurements and the ranges in q16 inside: docs/au.md 9) */
    }
}

TEST(no_allocation)
{
    long n = -1;
    run_vs_ref(&S, 300, 0, 1, &n);
    CHECK_EQ_INT(n, 0);
    /* the counter sees an allocation made while armed */
    alloc_count_arm();
    void *volatile x = malloc(16);
    alloc_count_disarm();
    free(x);
    CHECK(alloc_count_allocations() > 0);
}

TEST(arena_and_settings)
{
    struct au_settings d;
    au_settings_default(&d);
    CHECK(d.enabled);
    CHECK_EQ_INT(d.max_persons, 8);
    CHECK_EQ_INT(d.refresh_budget, 16);
    CHECK_NEAR(d.half_life_s, 120, 1e-9);
    struct avb_cfg_section sec = { "au", au_cfg_keys, 0, "", NULL };
    CHECK_EQ_INT(avb_config_check_schema(&sec, 1), 0);
    for (int mp = 1; mp <= AU_MAX_PERSONS; mp++) {
        d.max_persons = mp;
        size_t need = au_arena_bytes(&d);
        static uint8_t mem[2 << 20];
        struct avb_arena a;
        avb_arena_init(&a, "t", mem, need);
        struct au *au = NULL;
        CHECK_EQ_INT(au_open(&d, NULL, &a, &au), 0);
        CHECK(a.used <= need);
    }
    d.max_persons = 0;
    struct au *au = NULL;
    CHECK_EQ_INT(au_open(&d, NULL, &arena, &au), -EINVAL);
    au_settings_default(&d);
    d.span_floor = 0;
    CHECK_EQ_INT(au_open(&d, NULL, &arena, &au), -EINVAL);
}

TEST(arkit_mapping)
{
    q15_t w[AU_N_CH] = { 0 }, k[AU_ARKIT_N];
    w[AU_CH_AU12_L] = 16384;
    w[AU_CH_AU01_L] = 32767;
    w[AU_CH_AU01_R] = 0;
    w[AU_CH_AU45_R] = 32767;
    au_arkit_weights(w, k);
    CHECK_EQ_INT(k[AU_ARKIT_mouthSmileLeft], 16384);
    CHECK_EQ_INT(k[AU_ARKIT_mouthSmileRight], 0);
    CHECK_NEAR(k[AU_ARKIT_browInnerUp] / 32768.0, 0.5, 0.001);
    CHECK_EQ_INT(k[AU_ARKIT_eyeBlinkRight], 32767);
    CHECK_EQ_INT(k[AU_ARKIT_eyeBlinkLeft], 0);
    CHECK_EQ_INT(k[AU_ARKIT_tongueOut], 0);
    w[AU_CH_AU25] = 32767;
    w[AU_CH_AU26] = 32767;
    au_arkit_weights(w, k);
    CHECK_NEAR(k[AU_ARKIT_mouthLowerDownLeft] / 32768.0, 0.2, 0.001);
    CHECK_NEAR(k[AU_ARKIT_jawOpen] / 32768.0, 1.0, 0.001);
}

static int split(char *line, char **f, int max)
{
    int n = 0;
    char *p = line;
    while (n < max) {
        f[n++] = p;
        char *q = strstr(p, ", ");
        if (!q) break;
        *q = 0;
        p = q + 2;
    }
    char *nl = strchr(f[n - 1], '\n');
    if (nl) *nl = 0;
    return n;
}

TEST(openface_csv)
{
    static char h[AU_CSV_ROW_MAX], r[AU_CSV_ROW_MAX];
    int hn = au_csv_header(h, sizeof h);
    CHECK(hn > 0);
    CHECK(strncmp(h, "frame, face_id, timestamp, confidence, success, pose_Tx, pose_Ty, pose_Tz, pose_Rx, pose_Ry, pose_Rz, x_0, x_1", 105) == 0);
    CHECK(strstr(h, ", x_67, y_0, ") && strstr(h, ", y_67, X_0, ") && strstr(h, ", Z_67, AU01_r, AU02_r, AU04_r, "));
    CHECK(strstr(h, ", AU26_r, AU45_r, avb_AU01_L, ") && strstr(h, "avb_AU12_L") && strstr(h, ", arkit_eyeBlinkLeft, "));
    CHECK(h[hn - 1] == '\n' && strstr(h, "arkit_tongueOut\n"));
    CHECK_EQ_INT(au_csv_header(h, 100), -ENOSPC);
    au_csv_header(h, sizeof h);
    static char *names[600];
    int nc = split(h, names, 600);
    CHECK_EQ_INT(nc, 5 + 6 + 5 * 68 + 17 + AU_N_CH + AU_ARKIT_N);
    /* no two names differ only in case, except OpenFace's own x_i/X_i and y_i/Y_i pairs */
    for (int i = 0; i < nc; i++)
        for (int j = i + 1; j < nc; j++)
            if (strcasecmp(names[i], names[j]) == 0) {
                int of_pair = (names[i][0] == 'x' && names[j][0] == 'X') || (names[i][0] == 'y' && names[j][0] == 'Y');
                if (!of_pair) NOTE("case clash: %s %s", names[i], names[j]);
                CHECK(of_pair && strcmp(names[i] + 1, names[j] + 1) == 0);
            }
    /* a row with known values */
    struct pose_result ps;
    memset(&ps, 0, sizeof ps);
    double R[3][3];
    /* R = Rx(0.1) Ry(0.2) Rz(0.3), OpenFace's convention */
    double a = 0.1, b = 0.2, c = 0.3;
    R[0][0] = cos(b) * cos(c); R[0][1] = -cos(b) * sin(c); R[0][2] = sin(b);
    R[1][0] = cos(a) * sin(c) + cos(c) * sin(a) * sin(b); R[1][1] = cos(a) * cos(c) - sin(a) * sin(b) * sin(c); R[1][2] = -cos(b) * sin(a);
    R[2][0] = sin(a) * sin(c) - cos(a) * cos(c) * sin(b); R[2][1] = cos(c) * sin(a) + cos(a) * sin(b) * sin(c); R[2][2] = cos(a) * cos(b);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) ps.r_q30[i][j] = q30_from_double(R[i][j]);
    ps.t_mm_q4[0] = -1608; ps.t_mm_q4[1] = 8; ps.t_mm_q4[2] = 14400;  /* -100.5, 0.5, 900.0 mm */
    struct lm_px_q8 pts[POSE_POINTS];
    for (int i = 0; i < POSE_POINTS; i++) { pts[i].x = 256 * 300 + 64 * i; pts[i].y = 256 * 200 - 26; }
    static struct au_face_out o;
    memset(&o, 0, sizeof o);
    for (int i = 0; i < POSE_POINTS; i++) { o.pt_cam_mm_q4[i][0] = -16 * i; o.pt_cam_mm_q4[i][1] = 8; o.pt_cam_mm_q4[i][2] = 16 * 900 + 1; }
    o.w_q15[AU_CH_AU12_L] = 32767; o.w_q15[AU_CH_AU12_R] = 16384; o.w_q15[AU_CH_AU26] = 9830;
    au_arkit_weights(o.w_q15, o.arkit_q15);
    struct au_csv_in in = { 1, 3, 1234567890ull, 31457, 1, &ps, pts, &o };
    int rn = au_csv_row(&in, r, sizeof r);
    CHECK(rn > 0);
    static char *v[600];
    int nv = split(r, v, 600);
    CHECK_EQ_INT(nv, nc);
    CHECK(strcmp(v[0], "1") == 0 && strcmp(v[1], "3") == 0 && strcmp(v[2], "1.235") == 0);
    CHECK(strcmp(v[3], "0.96") == 0 && strcmp(v[4], "1") == 0);
    CHECK(strcmp(v[5], "-100.5") == 0 && strcmp(v[6], "0.5") == 0 && strcmp(v[7], "900.0") == 0);
    CHECK(strcmp(v[8], "0.100") == 0 && strcmp(v[9], "0.200") == 0 && strcmp(v[10], "0.300") == 0);
    CHECK(strcmp(v[11], "300.0") == 0 && strcmp(v[12], "300.3") == 0 && strcmp(v[11 + 68], "199.9") == 0);
    CHECK(strcmp(v[11 + 136 + 1], "-1.0") == 0 && strcmp(v[11 + 204], "0.5") == 0 && strcmp(v[11 + 272], "900.1") == 0);
    int au0 = 11 + 340;
    CHECK(strcmp(names[au0 + 8], "AU12_r") == 0 && strcmp(v[au0 + 8], "3.75") == 0);   /* 5 x (1 + 0.5) / 2 */
    CHECK(strcmp(names[au0 + 15], "AU26_r") == 0 && strcmp(v[au0 + 15], "1.50") == 0);
    CHECK(strcmp(v[au0 + 0], "0.00") == 0);
    int ch0 = au0 + 17;
    CHECK(strcmp(names[ch0 + AU_CH_AU12_L], "avb_AU12_L") == 0 && strcmp(v[ch0 + AU_CH_AU12_L], "1.000") == 0);
    int ak0 = ch0 + AU_N_CH;
    CHECK(strcmp(names[ak0 + AU_ARKIT_mouthSmileRight], "arkit_mouthSmileRight") == 0);
    CHECK(strcmp(v[ak0 + AU_ARKIT_mouthSmileRight], "0.500") == 0);
    CHECK_EQ_INT(au_csv_row(&in, r, 200), -ENOSPC);
    in.pose = NULL;
    CHECK_EQ_INT(au_csv_row(&in, r, sizeof r), -EINVAL);
}

/* AU_ONLY=name1,name2 runs only those cases (for figures while tuning). */
#define RUN_AU(name) do { const char *o_ = getenv("AU_ONLY"); if (!o_ || strstr(o_, #name)) RUN(name); } while (0)

/* AU_SET="au.key=value au.key2=value" overrides settings of every case (for figures while tuning;
 * the checks are those of the defaults). */
static void apply_au_set(void)
{
    const char *e = getenv("AU_SET");
    if (!e) return;
    char buf[512], *save = NULL;
    snprintf(buf, sizeof buf, "%s", e);
    struct avb_cfg_section sec = { "au", au_cfg_keys, 0, "", NULL };
    for (char *a = strtok_r(buf, " ,", &save); a; a = strtok_r(NULL, " ,", &save)) {
        if (avb_config_set(a, "AU_SET", &sec, 1, &S) != 0) { fprintf(stderr, "AU_SET: %s rejected\n", a); exit(2); }
        NOTE("AU_SET: %s", a);
    }
}

int main(void)
{
    au_settings_default(&S);
    apply_au_set();
    RUN_AU(tables);
    RUN_AU(tracks_commanded_activation);
    RUN_AU(tracks_with_depth);
    RUN_AU(first_three_seconds);
    RUN_AU(onset_latency);
    RUN_AU(ramp_onset);
    RUN_AU(neutral_stability);
    RUN_AU(head_turn_decoupling);
    RUN_AU(pose_hold);
    RUN_AU(sym_pairs);
    RUN_AU(blink_isolation);
    RUN_AU(wink_leak);
    RUN_AU(measured_noise);
    RUN_AU(jitter_held_expression);
    RUN_AU(occlusion_and_extreme_pose);
    RUN_AU(person_memory);
    RUN_AU(fixed_vs_double);
    RUN_AU(no_allocation);
    RUN_AU(arena_and_settings);
    RUN_AU(arkit_mapping);
    RUN_AU(openface_csv);
    return test_summary();
}

/* SPDX-License-Identifier: Apache-2.0 */
/* au_eval.c — avb-au-eval: scores an AU estimate against the ground truth of a synthetic scene.
 *
 * usage: avb-au-eval TRUTH.csv ESTIMATE.csv [--face N] [--offset K] [--guard N] [thresholds]
 *   TRUTH.csv    written by avb-mkscene --script (build/default-scene/truth.csv)
 *   ESTIMATE.csv OpenFace 2.0 layout plus avb_AUnn_L/R and arkit_<name> columns (src/host/scene/au_csv.h,
 *                which also holds the mapping of targets to columns)
 *   --face N     face_id to read (default 0); --offset K: estimate frame = truth frame + K (default 0)
 *   --guard N    frames after a change of the command that do not count as held or neutral (default 5)
 * Each estimate column is compared with the commanded activation of its AU on its side (the sum of
 * the scripted targets of that AU, au_activation in au_csv.h; a bilateral column sees the mean of
 * the two sides). Per target (and per extra one-sided column) it prints:
 *   r         Pearson correlation of command and estimate over every matched frame
 *   r<3s      the same over the frames before 3 s (how soon the estimate is usable)
 *   latency   mean over the command's episodes (runs of command > 0) of: first frame the estimate
 *             passes half its peak over its pre-episode baseline, minus the command's first frame at
 *             half its peak (frames; + = late); "found" counts the episodes the estimate shows at all
 *             (its peak rises >= 0.05 over the baseline)
 *   jitter    95th percentile of |estimate(f) - estimate(f-1)| on held expressions (command > 0 and
 *             unchanged for the last guard frames)
 * and over the whole sequence:
 *   neutral   fraction of neutral frames (no target commanded, yaw and pitch within 2 degrees, at or
 *             after 5 s, guard frames after any command) on which every one-sided column (avb_*_L/R;
 *             without them every AUnn_r / 5) is <= 0.05
 *   turn leak largest AU column value on neutral-face frames turned >= 10 degrees (yaw or pitch)
 *   blink     largest change of a brow column (AU1, AU2, AU4) over its baseline during blinks
 *             (AU45 / eyeBlink* commanded, nothing else) and guard frames after
 *   wink      largest value of the other eye's column during a one-sided eyeBlink, and its ratio
 *             to the winking eye's peak
 * Thresholds (each optional; the result line lists every one that is missed, exit status 1):
 *   --min-r X --min-r3 X --max-latency N --max-jitter X --min-neutral X --max-turn-leak X
 *   --max-blink-brow X --max-wink X          (r, latency and jitter apply to every primary pair)
 * Exit status: 0 all thresholds met, 1 a threshold missed, 2 bad arguments or input. */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "au_csv.h"

struct ev_opts {
    int face, offset, guard;
    double min_r, min_r3, max_latency, max_jitter, min_neutral, max_turn_leak, max_blink_brow, max_wink;
};

struct ev_ctx {
    const struct au_table *gt, *est;
    const int *row_of;
    int n, t_first, t_end;
    const double *t;
    const unsigned char *expr;     /* any target commanded */
    const unsigned char *frontal;  /* yaw and pitch within 2 degrees */
};

static double ev_est(const struct ev_ctx *c, int col, double scale, int i)
{
    if (col < 0 || c->row_of[i] < 0) return NAN;
    return au_table_at(c->est, c->row_of[i], col) * scale;
}

static double ev_pearson(const double *x, const double *y, int n)
{
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    int m = 0;
    for (int i = 0; i < n; i++) {
        if (isnan(x[i]) || isnan(y[i])) continue;
        sx += x[i]; sy += y[i]; sxx += x[i] * x[i]; syy += y[i] * y[i]; sxy += x[i] * y[i]; m++;
    }
    if (m < 3) return NAN;
    double vx = sxx - sx * sx / m, vy = syy - sy * sy / m, cv = sxy - sx * sy / m;
    if (vx <= 1e-12 * m) return NAN;          /* the command does not change: r is undefined */
    if (vy <= 1e-12 * m) return 0.0;          /* a flat estimate of a changing command */
    return cv / sqrt(vx * vy);
}

static int ev_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double ev_p95(double *v, int n)
{
    if (n == 0) return NAN;
    qsort(v, (size_t)n, sizeof *v, ev_cmp);
    int k = (int)ceil(0.95 * n) - 1;
    return v[k < 0 ? 0 : k];
}

struct ev_pair_stats { double r, r3, latency, jitter; int episodes, found, frames; };

static void ev_pair(const struct ev_ctx *c, const struct au_pair *p, int guard, struct ev_pair_stats *s)
{
    const int n = c->n;
    double *cmd = malloc(sizeof(double) * n), *est = malloc(sizeof(double) * n), *d = malloc(sizeof(double) * n);
    memset(s, 0, sizeof *s);
    s->r = s->r3 = s->latency = s->jitter = NAN;
    if (!cmd || !est || !d) goto out;
    int n3 = 0;
    for (int i = 0; i < n; i++) {
        cmd[i] = p->au ? au_activation(c->gt, i, p->au, p->col_side) : au_table_at(c->gt, i, p->gt_col);
        est[i] = ev_est(c, p->est_col, p->scale, i);
        if (!isnan(est[i])) s->frames++;
        if (c->t[i] < 3.0) n3 = i + 1;
    }
    if (p->est_col < 0) goto out;
    s->r = ev_pearson(cmd, est, n);
    s->r3 = ev_pearson(cmd, est, n3);
    /* latency per episode */
    double lat_sum = 0;
    for (int a = 0; a < n;) {
        if (!(cmd[a] > 1e-6)) { a++; continue; }
        int b = a;
        while (b + 1 < n && cmd[b + 1] > 1e-6) b++;
        int next = b + 1;
        while (next < n && !(cmd[next] > 1e-6)) next++;
        double peak = 0;
        for (int i = a; i <= b; i++) if (cmd[i] > peak) peak = cmd[i];
        int ccross = a;
        while (cmd[ccross] < peak / 2) ccross++;
        int w0 = a - 10 < 0 ? 0 : a - 10, w1 = b + 30 < next - 1 ? b + 30 : next - 1;
        if (w1 >= n) w1 = n - 1;
        double base = 0;
        int nb = 0;
        for (int i = w0; i < a; i++) if (!isnan(est[i])) { base += est[i]; nb++; }
        base = nb ? base / nb : 0;
        double ep = -INFINITY;
        for (int i = w0; i <= w1; i++) if (!isnan(est[i]) && est[i] > ep) ep = est[i];
        s->episodes++;
        if (ep - base >= 0.05) {
            int ecross = w0;
            while (ecross <= w1 && !(est[ecross] >= base + (ep - base) / 2)) ecross++;
            lat_sum += ecross - ccross;
            s->found++;
        }
        a = b + 1;
    }
    if (s->found) s->latency = lat_sum / s->found;
    /* jitter on held expressions */
    int nd = 0;
    for (int i = guard > 0 ? guard : 1; i < n; i++) {
        if (!(cmd[i] > 1e-6) || isnan(est[i]) || isnan(est[i - 1])) continue;
        int held = 1;
        for (int k = 1; k <= guard && held; k++) held = cmd[i - k] == cmd[i];
        if (held) d[nd++] = fabs(est[i] - est[i - 1]);
    }
    s->jitter = ev_p95(d, nd);
out:
    free(cmd); free(est); free(d);
}

/* Estimate columns of AU-like outputs: avb_AU*, AUnn_r (scaled 0.2) and arkit_*. */
static int ev_is_au_col(const char *name, double *scale)
{
    size_t l = strlen(name);
    *scale = 1.0;
    if (!strncmp(name, "avb_AU", 6) || !strncmp(name, "arkit_", 6)) return 1;
    if (!strncmp(name, "AU", 2) && l >= 4 && !strcmp(name + l - 2, "_r")) { *scale = 0.2; return 1; }
    return 0;
}

static int ev_is_one_sided(const char *name)
{
    size_t l = strlen(name);
    return !strncmp(name, "avb_AU", 6) && l > 8 && name[l - 2] == '_' && (name[l - 1] == 'L' || name[l - 1] == 'R');
}

static int ev_is_brow(const char *name)
{
    static const char *const brow[] = { "AU01_r", "AU02_r", "AU04_r", "avb_AU01_", "avb_AU1_", "avb_AU02_", "avb_AU2_",
                                        "avb_AU04_", "avb_AU4_", "arkit_browInnerUp", "arkit_browOuterUp", "arkit_browDown" };
    for (size_t i = 0; i < sizeof brow / sizeof brow[0]; i++)
        if (!strncmp(name, brow[i], strlen(brow[i]))) return 1;
    return 0;
}

static int ev_is_blink_target(const char *name)
{
    return !strcmp(name, "AU45") || !strcmp(name, "eyeBlinkLeft") || !strcmp(name, "eyeBlinkRight");
}

static int ev_number(const char *s, double *v)
{
    char *end;
    *v = strtod(s, &end);
    return end == s || *end ? -1 : 0;
}

static void ev_usage(void)
{
    fprintf(stderr, "usage: avb-au-eval TRUTH.csv ESTIMATE.csv [--face N] [--offset K] [--guard N]\n"
                    "       [--min-r X] [--min-r3 X] [--max-latency N] [--max-jitter X] [--min-neutral X]\n"
                    "       [--max-turn-leak X] [--max-blink-brow X] [--max-wink X]\n");
}

static int ev_parse(int argc, char **argv, struct ev_opts *o)
{
    *o = (struct ev_opts){ 0, 0, 5, NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN };
    static const struct { const char *name; size_t off; } th[] = {
        { "--min-r", offsetof(struct ev_opts, min_r) }, { "--min-r3", offsetof(struct ev_opts, min_r3) },
        { "--max-latency", offsetof(struct ev_opts, max_latency) }, { "--max-jitter", offsetof(struct ev_opts, max_jitter) },
        { "--min-neutral", offsetof(struct ev_opts, min_neutral) }, { "--max-turn-leak", offsetof(struct ev_opts, max_turn_leak) },
        { "--max-blink-brow", offsetof(struct ev_opts, max_blink_brow) }, { "--max-wink", offsetof(struct ev_opts, max_wink) },
    };
    for (int a = 3; a < argc; a += 2) {
        if (a + 1 >= argc) { fprintf(stderr, "avb-au-eval: %s needs a value\n", argv[a]); return -1; }
        double v;
        if (ev_number(argv[a + 1], &v)) { fprintf(stderr, "avb-au-eval: %s: '%s' is not a number\n", argv[a], argv[a + 1]); return -1; }
        int done = 0;
        if (!strcmp(argv[a], "--face")) { o->face = (int)v; done = 1; }
        else if (!strcmp(argv[a], "--offset")) { o->offset = (int)v; done = 1; }
        else if (!strcmp(argv[a], "--guard")) { o->guard = (int)v; done = 1; if (v < 0 || v > 60) { fprintf(stderr, "avb-au-eval: --guard must be 0..60\n"); return -1; } }
        for (size_t i = 0; i < sizeof th / sizeof th[0] && !done; i++)
            if (!strcmp(argv[a], th[i].name)) { *(double *)((char *)o + th[i].off) = v; done = 1; }
        if (!done) { fprintf(stderr, "avb-au-eval: unknown option %s\n", argv[a]); return -1; }
    }
    return 0;
}

static char ev_fail[4096];
static void ev_miss(const char *fmt, const char *what, double v, double lim)
{
    size_t l = strlen(ev_fail);
    snprintf(ev_fail + l, sizeof ev_fail - l, fmt, what, v, lim);
}

static void ev_fmt(char *buf, size_t len, const char *fmt, double v)
{
    if (isnan(v)) snprintf(buf, len, "-");
    else snprintf(buf, len, fmt, v);
}

int main(int argc, char **argv)
{
    struct ev_opts o;
    if (argc < 3 || ev_parse(argc, argv, &o)) { ev_usage(); return 2; }
    struct au_table gt, est;
    if (au_table_load(argv[1], &gt)) return 2;
    if (au_table_load(argv[2], &est)) { au_table_free(&gt); return 2; }
    int first, end;
    int ts = au_table_col(&gt, "timestamp_s"), cy = au_table_col(&gt, "yaw_deg"), cp = au_table_col(&gt, "pitch_deg");
    if (au_gt_targets(&gt, &first, &end) || cp < 0 || gt.n_rows < 2) {
        if (gt.n_rows < 2) fprintf(stderr, "%s: fewer than 2 frames\n", gt.path);
        return 2;
    }
    const int n = gt.n_rows;
    int *row_of = malloc(sizeof(int) * n);
    double *t = malloc(sizeof(double) * n);
    unsigned char *expr = malloc((size_t)n), *frontal = malloc((size_t)n);
    if (!row_of || !t || !expr || !frontal) { fprintf(stderr, "avb-au-eval: out of memory\n"); return 2; }
    int matched = au_align(&gt, &est, o.face, o.offset, row_of);
    if (matched < 0) return 2;
    for (int i = 0; i < n; i++) {
        t[i] = au_table_at(&gt, i, ts);
        expr[i] = 0;
        for (int c = first; c < end; c++) if (fabs(au_table_at(&gt, i, c)) > 1e-6) expr[i] = 1;
        frontal[i] = fabs(au_table_at(&gt, i, cy)) < 2.0 && fabs(au_table_at(&gt, i, cp)) < 2.0;
    }
    struct ev_ctx c = { &gt, &est, row_of, n, first, end, t, expr, frontal };
    printf("truth %s: %d frames, %d targets; estimate %s: %d rows, %d frames matched (face %d, offset %+d)\n",
           gt.path, n, end - first, est.path, est.n_rows, matched, o.face, o.offset);
    if (matched == 0) { fprintf(stderr, "avb-au-eval: no estimate row matches a truth frame\n"); return 2; }

    struct au_pair pairs[AU_MAX_PAIRS];
    int np = au_map_build(&gt, &est, pairs, AU_MAX_PAIRS);
    printf("%-16s %-22s %5s %7s %7s %9s %7s %8s\n", "target", "estimate column", "scale", "r", "r<3s", "latency", "found", "jitter");
    for (int k = 0; k < np; k++) {
        const struct au_pair *p = &pairs[k];
        struct ev_pair_stats s;
        ev_pair(&c, p, o.guard, &s);
        char r[16], r3[16], lat[16], jit[16], found[16];
        ev_fmt(r, sizeof r, "%.3f", s.r);
        ev_fmt(r3, sizeof r3, "%.3f", s.r3);
        ev_fmt(lat, sizeof lat, "%+.1f", s.latency);
        ev_fmt(jit, sizeof jit, "%.4f", s.jitter);
        snprintf(found, sizeof found, "%d/%d", s.found, s.episodes);
        printf("%-16s %-22s %5.2f %7s %7s %9s %7s %8s%s\n", p->primary ? p->target : "", p->column, p->scale, r, r3, lat,
               found, jit, p->est_col < 0 ? "  (no estimate column)" : "");
        if (!p->primary) continue;
        char what[128];
        snprintf(what, sizeof what, "%.31s/%.47s", p->target, p->column);
        if (!isnan(o.min_r) && !(s.r >= o.min_r)) ev_miss("r of %s %.3f < %g; ", what, s.r, o.min_r);
        if (!isnan(o.min_r3) && !(s.r3 >= o.min_r3) && !isnan(s.r3)) ev_miss("r<3s of %s %.3f < %g; ", what, s.r3, o.min_r3);
        if (!isnan(o.max_latency) && !(fabs(s.latency) <= o.max_latency)) ev_miss("latency of %s %.1f > %g frames; ", what, s.latency, o.max_latency);
        if (!isnan(o.max_latency) && s.found < s.episodes) ev_miss("%s shows %.0f of %g episodes; ", what, (double)s.found, (double)s.episodes);
        if (!isnan(o.max_jitter) && !(s.jitter <= o.max_jitter) && !isnan(s.jitter)) ev_miss("jitter of %s %.4f > %g; ", what, s.jitter, o.max_jitter);
    }

    /* neutral stability: one-sided columns (or AUnn_r / 5) on settled neutral frames after 5 s */
    int n_side = 0;
    for (int j = 0; j < est.n_cols; j++) n_side += ev_is_one_sided(est.names[j]);
    int n_neutral = 0, n_stable = 0, since = 1 << 20;
    for (int i = 0; i < n; i++) {
        since = expr[i] || !frontal[i] ? 0 : since + 1;
        if (!since || since <= o.guard || t[i] < 5.0 || row_of[i] < 0) continue;
        int ok = 1;
        for (int j = 0; j < est.n_cols; j++) {
            double sc;
            int use = n_side ? ev_is_one_sided(est.names[j]) : ev_is_au_col(est.names[j], &sc) && !strncmp(est.names[j], "AU", 2);
            if (use && au_table_at(&est, row_of[i], j) * (n_side ? 1.0 : 0.2) > 0.05) ok = 0;
        }
        n_neutral++;
        n_stable += ok;
    }
    double stable = n_neutral ? (double)n_stable / n_neutral : NAN;
    printf("neutral: %d of %d settled neutral frames (t >= 5 s, guard %d) have every %s <= 0.05: %.3f\n", n_stable, n_neutral, o.guard,
           n_side ? "one-sided column (avb_*_L/R)" : "AUnn_r / 5", stable);
    if (!isnan(o.min_neutral) && !(stable >= o.min_neutral)) ev_miss("%sneutral stability %.3f < %g; ", "", stable, o.min_neutral);

    /* head-turn leakage */
    int n_turn = 0, worst_col = -1, worst_frame = 0;
    double leak = NAN;
    for (int i = 0; i < n; i++) {
        if (expr[i] || row_of[i] < 0) continue;
        if (!(fabs(au_table_at(&gt, i, cy)) >= 10.0 || fabs(au_table_at(&gt, i, cp)) >= 10.0)) continue;
        n_turn++;
        for (int j = 0; j < est.n_cols; j++) {
            double sc;
            if (!ev_is_au_col(est.names[j], &sc)) continue;
            double v = au_table_at(&est, row_of[i], j) * sc;
            if (isnan(leak) || v > leak) { leak = v; worst_col = j; worst_frame = (int)au_table_at(&gt, i, 0); }
        }
    }
    if (n_turn && worst_col >= 0)
        printf("turn leak: %d neutral-face frames turned >= 10 deg; largest AU %.3f (%s, frame %d)\n", n_turn, leak, est.names[worst_col], worst_frame);
    else printf("turn leak: no turned neutral-face frames\n");
    if (!isnan(o.max_turn_leak) && n_turn && !(leak <= o.max_turn_leak)) ev_miss("%sturn leak %.3f > %g; ", "", leak, o.max_turn_leak);

    /* blink isolation: brow columns against their baseline before each blink */
    double brow = NAN;
    int brow_col = -1, n_blinks = 0;
    for (int a = 0; a < n;) {
        int blink = 0, other = 0;
        for (int cc = first; cc < end; cc++) {
            if (!(au_table_at(&gt, a, cc) > 1e-6)) continue;
            if (ev_is_blink_target(gt.names[cc])) blink = 1; else other = 1;
        }
        if (!blink || other) { a++; continue; }
        int b = a;
        while (b + 1 < n && expr[b + 1]) b++;
        n_blinks++;
        for (int j = 0; j < est.n_cols; j++) {
            double sc;
            if (!ev_is_brow(est.names[j]) || !ev_is_au_col(est.names[j], &sc)) continue;
            double base = 0;
            int nb = 0;
            for (int i = a - 10 < 0 ? 0 : a - 10; i < a; i++)
                if (row_of[i] >= 0) { base += au_table_at(&est, row_of[i], j) * sc; nb++; }
            if (!nb) continue;
            base /= nb;
            for (int i = a; i <= b + o.guard && i < n; i++) {
                if (row_of[i] < 0) continue;
                double dv = fabs(au_table_at(&est, row_of[i], j) * sc - base);
                if (isnan(brow) || dv > brow) { brow = dv; brow_col = j; }
            }
        }
        a = b + 1;
    }
    if (n_blinks && brow_col >= 0) printf("blink: %d blink and wink episodes; largest brow change %.3f (%s)\n", n_blinks, brow, est.names[brow_col]);
    else printf("blink: %s\n", n_blinks ? "no brow column in the estimate" : "no blink in the truth");
    if (!isnan(o.max_blink_brow) && brow_col >= 0 && !(brow <= o.max_blink_brow)) ev_miss("%sblink brow change %.3f > %g; ", "", brow, o.max_blink_brow);

    /* wink leakage: the other eye during a one-sided eyeBlink */
    int cl = au_table_col(&gt, "eyeBlinkLeft"), cr = au_table_col(&gt, "eyeBlinkRight"), c45 = au_table_col(&gt, "AU45");
    char nm[48];
    int el = au_table_col(&est, "arkit_eyeBlinkLeft"), er = au_table_col(&est, "arkit_eyeBlinkRight");
    if (el < 0) { snprintf(nm, sizeof nm, "avb_AU45_L"); el = au_table_col(&est, nm); }
    if (er < 0) { snprintf(nm, sizeof nm, "avb_AU45_R"); er = au_table_col(&est, nm); }
    double wink = NAN, wink_peak = NAN;
    int n_wink = 0;
    for (int i = 0; i < n; i++) {
        double l = cl >= 0 ? au_table_at(&gt, i, cl) : 0, r = cr >= 0 ? au_table_at(&gt, i, cr) : 0, b = c45 >= 0 ? au_table_at(&gt, i, c45) : 0;
        int side = b > 1e-6 ? 0 : (l > 1e-6) == (r > 1e-6) ? 0 : l > 1e-6 ? 1 : 2;
        if (!side || row_of[i] < 0) continue;
        int other = side == 1 ? er : el, self = side == 1 ? el : er;
        if (other < 0 || self < 0) continue;
        n_wink++;
        double v = au_table_at(&est, row_of[i], other), s = au_table_at(&est, row_of[i], self);
        if (isnan(wink) || v > wink) wink = v;
        if (isnan(wink_peak) || s > wink_peak) wink_peak = s;
    }
    if (n_wink) printf("wink: %d one-sided blink frames; other eye at most %.3f, %.0f%% of the winking eye's peak %.3f\n", n_wink, wink,
                       wink_peak > 0 ? 100.0 * wink / wink_peak : 0.0, wink_peak);
    else printf("wink: %s\n", cl < 0 && cr < 0 ? "no wink in the truth" : "no eye columns (avb_AU45_L/R, arkit_eyeBlink*) in the estimate");
    if (!isnan(o.max_wink) && n_wink && !(wink <= o.max_wink)) ev_miss("%swink leak %.3f > %g; ", "", wink, o.max_wink);

    int failed = ev_fail[0] != 0;
    printf("result: %s%s\n", failed ? "FAIL: " : "PASS", ev_fail);
    free(row_of); free(t); free(expr); free(frontal);
    au_table_free(&gt);
    au_table_free(&est);
    return failed ? 1 : 0;
}

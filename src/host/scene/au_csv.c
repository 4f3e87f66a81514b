/* SPDX-License-Identifier: Apache-2.0 */
/* au_csv.c — CSV tables, frame alignment and the target -> estimate column mapping (au_csv.h). */
#include "au_csv.h"
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The ARKit targets of the basis: name (without Left/Right when sided), FACS AU, sided. */
static const struct { const char *name; int au, sided; } au_arkit[] = {
    { "browInnerUp", 1, 0 }, { "browOuterUp", 2, 1 }, { "browDown", 4, 1 }, { "eyeWide", 5, 1 },
    { "cheekSquint", 6, 1 }, { "eyeSquint", 7, 1 }, { "noseSneer", 9, 1 }, { "mouthUpperUp", 10, 1 },
    { "mouthSmile", 12, 1 }, { "mouthDimple", 14, 1 }, { "mouthFrown", 15, 1 }, { "mouthLowerDown", 16, 1 },
    { "mouthShrugLower", 17, 0 }, { "mouthShrugUpper", 17, 0 }, { "mouthPucker", 18, 0 },
    { "mouthStretch", 20, 1 }, { "mouthFunnel", 22, 0 }, { "mouthPress", 24, 1 }, { "jawOpen", 26, 0 },
    { "mouthClose", 8, 0 }, { "mouthRollLower", 28, 0 }, { "mouthRollUpper", 28, 0 }, { "jawForward", 29, 0 },
    { "jaw", 30, 1 }, { "cheekPuff", 34, 0 }, { "eyeBlink", 45, 1 },
};
/* The 17 intensity AUs OpenFace 2.0 writes as AUnn_r. */
static const int au_openface[] = { 1, 2, 4, 5, 6, 7, 9, 10, 12, 14, 15, 17, 20, 23, 25, 26, 45 };

static char *au_trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = 0;
    return s;
}

/* Splits line at ',' in place; returns the number of fields (at most max). */
static int au_split(char *line, char **f, int max)
{
    int n = 0;
    for (char *p = line;;) {
        char *c = strchr(p, ',');
        if (c) *c = 0;
        if (n < max) f[n] = au_trim(p);
        n++;
        if (!c) break;
        p = c + 1;
    }
    return n;
}

void au_table_free(struct au_table *t)
{
    if (t->names)
        for (int i = 0; i < t->n_cols; i++) free(t->names[i]);
    free(t->names);
    free(t->v);
    memset(t, 0, sizeof *t);
}

int au_table_load(const char *path, struct au_table *t)
{
    memset(t, 0, sizeof *t);
    snprintf(t->path, sizeof t->path, "%s", path);
    FILE *f = fopen(path, "r");
    if (!f) { int e = errno; fprintf(stderr, "%s: %s\n", path, strerror(e)); return -e; }
    size_t cap = 1 << 16;
    char *line = malloc(cap);
    char **fld = NULL;
    int r = -EINVAL, ln = 0, cap_rows = 0;
    if (!line) { r = -ENOMEM; goto out; }
    for (;;) {
        /* one whole line, however long (OpenFace rows are ~700 fields) */
        size_t len = 0;
        int c = 0;
        while ((c = fgetc(f)) != EOF && c != '\n') {
            if (len + 2 > cap) {
                char *nl = realloc(line, cap * 2);
                if (!nl) { r = -ENOMEM; goto out; }
                line = nl; cap *= 2;
            }
            line[len++] = (char)c;
        }
        line[len] = 0;
        if (c == EOF && len == 0) break;
        ln++;
        char *s = au_trim(line);
        if (!*s) { if (c == EOF) break; continue; }
        if (!t->names) {
            int n = 1;
            for (const char *q = s; *q; q++) n += *q == ',';
            char *copy = strdup(s);
            if (!copy) { r = -ENOMEM; goto out; }
            fld = calloc((size_t)n, sizeof *fld);
            t->names = calloc((size_t)n, sizeof *t->names);
            if (!fld || !t->names) { free(copy); r = -ENOMEM; goto out; }
            au_split(copy, fld, n);
            t->n_cols = n;
            for (int i = 0; i < n; i++) {
                if (!*fld[i]) { fprintf(stderr, "%s:%d: column %d has no name\n", path, ln, i + 1); free(copy); goto out; }
                for (int j = 0; j < i; j++)
                    if (!strcmp(t->names[j], fld[i])) { fprintf(stderr, "%s:%d: column '%s' appears twice\n", path, ln, fld[i]); free(copy); goto out; }
                t->names[i] = strdup(fld[i]);
                if (!t->names[i]) { free(copy); r = -ENOMEM; goto out; }
            }
            free(copy);
        } else {
            int n = au_split(s, fld, t->n_cols);
            if (n != t->n_cols) { fprintf(stderr, "%s:%d: %d fields, the header has %d\n", path, ln, n, t->n_cols); goto out; }
            if (t->n_rows == cap_rows) {
                cap_rows = cap_rows ? 2 * cap_rows : 256;
                double *nv = realloc(t->v, (size_t)cap_rows * t->n_cols * sizeof *nv);
                if (!nv) { r = -ENOMEM; goto out; }
                t->v = nv;
            }
            for (int i = 0; i < n; i++) {
                char *end;
                double v = strtod(fld[i], &end);
                if (end == fld[i] || *end) { fprintf(stderr, "%s:%d: column '%s': '%s' is not a number\n", path, ln, t->names[i], fld[i]); goto out; }
                t->v[(long)t->n_rows * t->n_cols + i] = v;
            }
            t->n_rows++;
        }
        if (c == EOF) break;
    }
    if (!t->names) { fprintf(stderr, "%s: empty (no header line)\n", path); goto out; }
    r = 0;
out:
    free(line);
    free(fld);
    fclose(f);
    if (r) au_table_free(t);
    return r;
}

int au_table_col(const struct au_table *t, const char *name)
{
    for (int i = 0; i < t->n_cols; i++)
        if (!strcmp(t->names[i], name)) return i;
    return -1;
}

int au_align(const struct au_table *gt, const struct au_table *est, int face_id, int offset, int *row_of)
{
    int gf = au_table_col(gt, "frame"), ef = au_table_col(est, "frame");
    if (gf < 0) { fprintf(stderr, "%s: no 'frame' column\n", gt->path); return -EINVAL; }
    if (ef < 0) { fprintf(stderr, "%s: no 'frame' column\n", est->path); return -EINVAL; }
    int fid = au_table_col(est, "face_id"), ok = au_table_col(est, "success");
    int matched = 0;
    for (int i = 0; i < gt->n_rows; i++) {
        row_of[i] = -1;
        double want = au_table_at(gt, i, gf) + offset;
        for (int j = 0; j < est->n_rows; j++) {
            if (au_table_at(est, j, ef) != want) continue;
            if (fid >= 0 && au_table_at(est, j, fid) != face_id) continue;
            if (ok >= 0 && au_table_at(est, j, ok) == 0) break;
            row_of[i] = j;
            matched++;
            break;
        }
    }
    return matched;
}

int au_target_info(const char *name, int *au, int *side)
{
    if (name[0] == 'A' && name[1] == 'U' && isdigit((unsigned char)name[2])) {
        char *end;
        long n = strtol(name + 2, &end, 10);
        if (*end || n < 1 || n > 99) return -1;
        *au = (int)n;
        *side = 0;
        return 0;
    }
    for (size_t i = 0; i < sizeof au_arkit / sizeof au_arkit[0]; i++) {
        size_t l = strlen(au_arkit[i].name);
        if (strncmp(name, au_arkit[i].name, l)) continue;
        const char *rest = name + l;
        if (!au_arkit[i].sided && !*rest) { *au = au_arkit[i].au; *side = 0; return 0; }
        if (au_arkit[i].sided && !strcmp(rest, "Left")) { *au = au_arkit[i].au; *side = 1; return 0; }
        if (au_arkit[i].sided && !strcmp(rest, "Right")) { *au = au_arkit[i].au; *side = 2; return 0; }
    }
    return -1;
}

int au_gt_targets(const struct au_table *gt, int *first, int *end)
{
    int ts = au_table_col(gt, "timestamp_s"), yaw = au_table_col(gt, "yaw_deg");
    if (ts < 0 || yaw < ts) { fprintf(stderr, "%s: not a ground-truth table (columns timestamp_s ... yaw_deg expected)\n", gt->path); return -EINVAL; }
    *first = ts + 1;
    *end = yaw;
    return 0;
}

static int au_is_openface(int au)
{
    for (size_t i = 0; i < sizeof au_openface / sizeof au_openface[0]; i++)
        if (au_openface[i] == au) return 1;
    return 0;
}

/* The estimate column "avb_AUnn_S" (or avb_AUn_S) of side 1/2, or -1. */
static int au_avb_col(const struct au_table *est, int au, int side, char *name, size_t len)
{
    const char s = side == 1 ? 'L' : 'R';
    snprintf(name, len, "avb_AU%02d_%c", au, s);
    int c = au_table_col(est, name);
    if (c < 0 && au < 10) {
        snprintf(name, len, "avb_AU%d_%c", au, s);
        c = au_table_col(est, name);
    }
    return c;
}

double au_activation(const struct au_table *gt, int row, int au, int side)
{
    if (side == 0) return 0.5 * (au_activation(gt, row, au, 1) + au_activation(gt, row, au, 2));
    int first, end, a, s;
    double sum = 0;
    if (au_gt_targets(gt, &first, &end)) return 0;
    for (int c = first; c < end; c++)
        if (!au_target_info(gt->names[c], &a, &s) && a == au && (s == 0 || s == side)) sum += au_table_at(gt, row, c);
    return sum < 0 ? 0 : sum > 1 ? 1 : sum;
}

static void au_pair_add(struct au_pair *p, int *n, int max, const char *target, int gt_col, const char *column,
                        int est_col, double scale, int au, int side, int col_side, int primary)
{
    if (*n >= max) return;
    struct au_pair *q = &p[(*n)++];
    memset(q, 0, sizeof *q);
    snprintf(q->target, sizeof q->target, "%s", target);
    snprintf(q->column, sizeof q->column, "%s", column);
    q->gt_col = gt_col; q->est_col = est_col; q->scale = scale; q->au = au; q->side = side;
    q->col_side = col_side; q->primary = primary;
}

int au_map_build(const struct au_table *gt, const struct au_table *est, struct au_pair *p, int max)
{
    int first, end, n = 0;
    if (au_gt_targets(gt, &first, &end)) return 0;
    for (int c = first; c < end; c++) {
        const char *tg = gt->names[c];
        int au = 0, side = 0, col = -1;
        char name[48] = "-";
        double scale = 1.0;
        if (au_target_info(tg, &au, &side)) { au_pair_add(p, &n, max, tg, c, "-", -1, 1, 0, 0, 0, 1); continue; }
        int arkit = !(tg[0] == 'A' && tg[1] == 'U');
        if (arkit) {
            snprintf(name, sizeof name, "arkit_%s", tg);
            col = au_table_col(est, name);
        }
        if (col < 0 && side) col = au_avb_col(est, au, side, name, sizeof name);
        if (col < 0 && !side && au_is_openface(au)) {
            snprintf(name, sizeof name, "AU%02d_r", au);
            col = au_table_col(est, name);
            scale = 0.2;
        }
        if (col < 0) { snprintf(name, sizeof name, "-"); scale = 1; }
        au_pair_add(p, &n, max, tg, c, name, col, scale, au, side, side, 1);
        if (!arkit)     /* a bilateral FACS command: the engine's one-sided outputs follow it too */
            for (int s = 1; s <= 2; s++) {
                char nm[48];
                int oc = au_avb_col(est, au, s, nm, sizeof nm);
                if (oc >= 0) au_pair_add(p, &n, max, tg, c, nm, oc, 1.0, au, side, s, 0);
            }
    }
    return n;
}

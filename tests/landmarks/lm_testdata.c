/* SPDX-License-Identifier: Apache-2.0 */
/* lm_testdata.c — builds the landmark test set (see lm_testdata.h) and runs the dlib oracle. */
#include "lm_testdata.h"
#include "landmarks/lm_internal.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef LM_BUILD_DIR
#define LM_BUILD_DIR "build"
#endif
#ifndef LM_DAT_PATH
#define LM_DAT_PATH "/usr/share/dlib/shape_predictor_68_face_landmarks.dat"
#endif

const char *lmt_blob_path(void) { return LM_BUILD_DIR "/models/lm68.bin"; }
const char *lmt_ref_path(void) { return LM_BUILD_DIR "/models/lm68_ref.bin"; }
const char *lmt_dat_path(void) { return LM_DAT_PATH; }
const char *lmt_oracle_path(void) { return LM_BUILD_DIR "/tools/lm_oracle"; }

static int exists(const char *p) { struct stat st; return stat(p, &st) == 0; }

uint8_t *lmt_read_pgm(const char *path, int *w, int *h)
{
    FILE *f = fopen(path, "rb");
    int maxv = 0;
    if (!f)
        return NULL;
    if (fscanf(f, "P5 %d %d %d", w, h, &maxv) != 3 || maxv != 255 || *w < 1 || *h < 1 || fgetc(f) == EOF) {
        fclose(f);
        return NULL;
    }
    uint8_t *p = malloc((size_t)*w * (size_t)*h);
    if (p && fread(p, 1, (size_t)*w * (size_t)*h, f) != (size_t)*w * (size_t)*h) {
        free(p);
        p = NULL;
    }
    fclose(f);
    return p;
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s)
        s[n] = 0;
    fclose(f);
    return s;
}

/* Value of attribute name='...' inside [p, end); -1 if absent. */
static long attr(const char *p, const char *end, const char *name)
{
    char key[32];
    snprintf(key, sizeof key, " %s='", name);
    const char *q = strstr(p, key);
    if (!q || q >= end)
        return -1;
    return strtol(q + strlen(key), NULL, 10);
}

/* Decodes data/sub/file once into a PGM (lm_oracle, OpenCV) and loads it; returns the image index. */
static int add_image(struct lmt_set *s, const char *data, const char *sub, const char *file)
{
    for (int i = 0; i < s->nimg; i++)
        if (!strcmp(s->img[i].name, file))
            return i;
    if (s->nimg == LMT_MAX_IMAGES)
        return -ENOSPC;
    struct lmt_image *im = &s->img[s->nimg];
    char cmd[2048], tmp[700];
    snprintf(im->name, sizeof im->name, "%s", file);
    snprintf(im->pgm, sizeof im->pgm, "%s/test-data/landmarks/%s.pgm", LM_BUILD_DIR, file);
    /* decode to a per-process name, then rename: concurrent `make test` runs never see a torn file */
    snprintf(tmp, sizeof tmp, "%s.%d.tmp", im->pgm, (int)getpid());
    snprintf(cmd, sizeof cmd, "mkdir -p %s/test-data/landmarks && %s decode '%s' '%s/%s/%s'", LM_BUILD_DIR,
             lmt_oracle_path(), tmp, data, sub, file);
    if (system(cmd) != 0 || rename(tmp, im->pgm) != 0 || !(im->pix = lmt_read_pgm(im->pgm, &im->w, &im->h))) {
        remove(tmp);
        snprintf(s->why, sizeof s->why, "decoding %s/%s/%s failed", data, sub, file);
        return -EIO;
    }
    return s->nimg++;
}

static int load_xml(struct lmt_set *s, const char *data, const char *xml_name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/faces/dlib-examples/%s", data, xml_name);
    char *x = slurp(path);
    if (!x) {
        snprintf(s->why, sizeof s->why, "%s missing", path);
        return -ENOENT;
    }
    int img = -1;
    for (const char *p = x; (p = strchr(p, '<')) != NULL; p++) {
        if (!strncmp(p, "<image file='", 13)) {
            char file[64] = "";
            sscanf(p + 13, "%63[^']", file);
            if ((img = add_image(s, data, "faces/dlib-examples", file)) < 0) {
                free(x);
                return img;
            }
        } else if (!strncmp(p, "<box ", 5) && img >= 0 && s->n < LMT_MAX_CASES) {
            const char *end = strchr(p, '>');
            struct lmt_case *c = &s->c[s->n++];
            memset(c, 0, sizeof *c);
            c->img = img;
            c->box.left = (int32_t)attr(p, end, "left");
            c->box.top = (int32_t)attr(p, end, "top");
            c->box.right = c->box.left + (int32_t)attr(p, end, "width") - 1;
            c->box.bottom = c->box.top + (int32_t)attr(p, end, "height") - 1;
            const char *close = strstr(p, "</box>");
            for (const char *q = p; close && (q = strstr(q + 1, "<part ")) != NULL && q < close;) {
                const char *qe = strchr(q, '>');
                long k = attr(q, qe, "name");
                if (k >= 0 && k < LM_POINTS) {
                    c->xml[k][0] = (int)attr(q, qe, "x");
                    c->xml[k][1] = (int)attr(q, qe, "y");
                    c->has_xml++;
                }
            }
            c->has_xml = c->has_xml == LM_POINTS;
        }
    }
    free(x);
    return 0;
}

/* The square box (left, top, size) under which the mean shape fits the labels in least squares. */
static void box_from_labels(const struct lm_model *m, const double t[LM_POINTS][2], struct lm_box *b)
{
    double mu = 0, mv = 0, mx = 0, my = 0, num = 0, den = 0;
    for (int i = 0; i < LM_POINTS; i++) {
        mu += m->mean_q24[2 * i] / 16777216.0;
        mv += m->mean_q24[2 * i + 1] / 16777216.0;
        mx += t[i][0];
        my += t[i][1];
    }
    mu /= LM_POINTS; mv /= LM_POINTS; mx /= LM_POINTS; my /= LM_POINTS;
    for (int i = 0; i < LM_POINTS; i++) {
        double u = m->mean_q24[2 * i] / 16777216.0 - mu, v = m->mean_q24[2 * i + 1] / 16777216.0 - mv;
        num += u * (t[i][0] - mx) + v * (t[i][1] - my);
        den += u * u + v * v;
    }
    double size = num / den;
    b->left = (int32_t)lround(mx - size * mu);
    b->top = (int32_t)lround(my - size * mv);
    b->right = b->left + (int32_t)lround(size);
    b->bottom = b->top + (int32_t)lround(size);
}

static int load_lfpw(struct lmt_set *s, const char *data, const struct lm_model *m)
{
    for (int k = 1; k <= 5; k++) {
        char png[64], pts[1024];
        snprintf(png, sizeof png, "image_%04d.png", k);
        snprintf(pts, sizeof pts, "%s/faces/lfpw-train/image_%04d.pts", data, k);
        FILE *f = fopen(pts, "r");
        if (!f) {
            snprintf(s->why, sizeof s->why, "%s missing", pts);
            return -ENOENT;
        }
        struct lmt_case *c = &s->c[s->n];
        memset(c, 0, sizeof *c);
        char line[256];
        int got = 0, in_pts = 0;
        while (fgets(line, sizeof line, f) && got < LM_POINTS) {
            if (line[0] == '{') { in_pts = 1; continue; }
            if (in_pts && sscanf(line, "%lf %lf", &c->truth[got][0], &c->truth[got][1]) == 2) {
                c->truth[got][0] -= 1.0;            /* iBUG .pts are 1-based */
                c->truth[got][1] -= 1.0;
                got++;
            }
        }
        fclose(f);
        if (got != LM_POINTS) {
            snprintf(s->why, sizeof s->why, "%s: %d points, expected 68", pts, got);
            return -EBADMSG;
        }
        int img = add_image(s, data, "faces/lfpw-train", png);
        if (img < 0)
            return img;
        c->img = img;
        c->has_truth = 1;
        box_from_labels(m, c->truth, &c->box);
        s->n++;
    }
    return 0;
}

static int run_dlib(struct lmt_set *s, int reps)
{
    char list[700], cmd[2400], line[4096];
    snprintf(list, sizeof list, "%s/test-data/landmarks/cases.%d.txt", LM_BUILD_DIR, (int)getpid());
    FILE *f = fopen(list, "w");
    if (!f)
        return -EIO;
    for (int i = 0; i < s->n; i++)
        fprintf(f, "%s %d %d %d %d\n", s->img[s->c[i].img].pgm, s->c[i].box.left, s->c[i].box.top,
                s->c[i].box.right, s->c[i].box.bottom);
    fclose(f);
    snprintf(cmd, sizeof cmd, "%s fit '%s' '%s' %d", lmt_oracle_path(), lmt_dat_path(), list, reps);
    FILE *p = popen(cmd, "r");
    if (!p)
        return -EIO;
    int k = 0;
    while (fgets(line, sizeof line, p)) {
        if (!strncmp(line, "pts", 3) && k < s->n) {
            char *q = line + 3;
            for (int j = 0; j < LM_POINTS; j++) {
                s->c[k].dlib[j][0] = (int)strtol(q, &q, 10);
                s->c[k].dlib[j][1] = (int)strtol(q, &q, 10);
            }
            k++;
        } else if (!strncmp(line, "load_ms ", 8)) {
            s->dlib_load_ms = atof(line + 8);
        } else if (!strncmp(line, "us_per_face_pass ", 17)) {
            s->dlib_us_pass = atof(line + 17);
        } else if (!strncmp(line, "us_per_face_warm ", 17)) {
            s->dlib_us_warm = atof(line + 17);
        }
    }
    int prc = pclose(p);
    remove(list);
    if (prc != 0 || k != s->n) {
        snprintf(s->why, sizeof s->why, "%s failed (%d of %d faces)", cmd, k, s->n);
        return -EIO;
    }
    return 0;
}

int lmt_load(struct lmt_set *s, const char *data, const struct lm_model *m, int dlib_reps)
{
    memset(s, 0, sizeof *s);
    if (!data) {
        snprintf(s->why, sizeof s->why, "../shared/data absent");
        return -ENOENT;
    }
    if (!exists(lmt_oracle_path()) || !exists(lmt_dat_path())) {
        snprintf(s->why, sizeof s->why, "dlib oracle %s or model %s absent", lmt_oracle_path(), lmt_dat_path());
        return -ENOENT;
    }
    int rc = load_xml(s, data, "training_with_face_landmarks.xml");
    if (!rc)
        rc = load_xml(s, data, "testing_with_face_landmarks.xml");
    if (!rc)
        rc = load_lfpw(s, data, m);
    if (!rc)
        rc = run_dlib(s, dlib_reps);
    return rc;
}

void lmt_free(struct lmt_set *s)
{
    for (int i = 0; i < s->nimg; i++)
        free(s->img[i].pix);
    s->nimg = 0;
}

double lmt_nme(const double p[LM_POINTS][2], const double r[LM_POINTS][2])
{
    double iod = hypot(r[36][0] - r[45][0], r[36][1] - r[45][1]), e = 0;
    for (int i = 0; i < LM_POINTS; i++)
        e += hypot(p[i][0] - r[i][0], p[i][1] - r[i][1]);
    return e / LM_POINTS / iod;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* scene_script.c — parser and sampler of the synthetic scene's expression script (scene_script.h). */
#include "scene_script.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const struct { const char *name; enum ss_kind kind; double max; } ss_pose[] = {
    { "yaw", SS_YAW, 60.0 }, { "pitch", SS_PITCH, 45.0 }, { "roll", SS_ROLL, 45.0 },
};

static struct ss_channel *ss_channel_get(struct ss_script *s, const char *name, enum ss_kind kind)
{
    for (int i = 0; i < s->n_channels; i++)
        if (!strcmp(s->ch[i].name, name)) return &s->ch[i];
    if (s->n_channels == SS_MAX_CHANNELS) return NULL;
    struct ss_channel *c = &s->ch[s->n_channels++];
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name);
    c->kind = kind;
    return c;
}

static int ss_key_add(struct ss_channel *c, double t, double v)
{
    if (c->n_keys == c->cap_keys) {
        int cap = c->cap_keys ? 2 * c->cap_keys : 16;
        struct ss_key *k = realloc(c->keys, (size_t)cap * sizeof *k);
        if (!k) return -ENOMEM;
        c->keys = k;
        c->cap_keys = cap;
    }
    c->keys[c->n_keys++] = (struct ss_key){ t, v };
    return 0;
}

static int ss_number(const char *tok, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(tok, &end);
    if (end == tok || *end || errno || !isfinite(v)) return -EINVAL;
    *out = v;
    return 0;
}

#define SS_ERR(...) do { fprintf(stderr, "%s:%d: ", what, line); fprintf(stderr, __VA_ARGS__); \
    fputc('\n', stderr); return -EINVAL; } while (0)

/* One NAME=V assignment at the times t[0..n-1] with the values v * f[0..n-1]. */
static int ss_assign(struct ss_script *s, const char *tok, const double *t, const double *f, int n,
                     const char *what, int line, ss_name_ok_fn name_ok, void *ctx)
{
    const char *eq = strchr(tok, '=');
    if (!eq || eq == tok) SS_ERR("'%s' is not NAME=VALUE", tok);
    char name[SS_NAME_LEN];
    size_t len = (size_t)(eq - tok);
    if (len >= sizeof name) SS_ERR("name '%.*s' is longer than %d characters", (int)len, tok, SS_NAME_LEN - 1);
    memcpy(name, tok, len);
    name[len] = 0;
    double v;
    if (ss_number(eq + 1, &v)) SS_ERR("'%s': the value is not a number", tok);
    enum ss_kind kind = SS_TARGET;
    double max = 1.0;
    for (size_t i = 0; i < sizeof ss_pose / sizeof ss_pose[0]; i++)
        if (!strcmp(name, ss_pose[i].name)) { kind = ss_pose[i].kind; max = ss_pose[i].max; }
    if (kind == SS_TARGET && name_ok && !name_ok(ctx, name)) SS_ERR("unknown target '%s' (not in the basis)", name);
    if (fabs(v) > max) SS_ERR("'%s': %s must be within +/-%g%s", tok, name, max, kind == SS_TARGET ? "" : " degrees");
    struct ss_channel *c = ss_channel_get(s, name, kind);
    if (!c) SS_ERR("more than %d channels", SS_MAX_CHANNELS);
    for (int i = 0; i < n; i++) {
        if (c->n_keys && t[i] < c->keys[c->n_keys - 1].t_s)
            SS_ERR("key of %s at %.3f s comes before its previous key at %.3f s", name, t[i], c->keys[c->n_keys - 1].t_s);
        if (ss_key_add(c, t[i], v * f[i])) SS_ERR("out of memory");
    }
    return 0;
}

int ss_parse(struct ss_script *s, const char *text, const char *what, ss_name_ok_fn name_ok, void *ctx)
{
    memset(s, 0, sizeof *s);
    s->fps = 30;
    double duration = -1, last = 0;
    int line = 0;
    const char *p = text;
    while (*p) {
        line++;
        const char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        char buf[1024];
        if (n >= sizeof buf) { fprintf(stderr, "%s:%d: line longer than %zu characters\n", what, line, sizeof buf - 1); goto fail; }
        memcpy(buf, p, n);
        buf[n] = 0;
        p += n + (e != NULL);
        char *hash = strchr(buf, '#');
        if (hash) *hash = 0;
        char *tok[64];
        int nt = 0;
        for (char *sv, *t = strtok_r(buf, " \t\r", &sv); t; t = strtok_r(NULL, " \t\r", &sv)) {
            if (nt == 64) { fprintf(stderr, "%s:%d: more than 64 words\n", what, line); goto fail; }
            tok[nt++] = t;
        }
        if (!nt) continue;
        double num[5];
        if (!strcmp(tok[0], "fps")) {
            if (nt != 2 || ss_number(tok[1], &num[0]) || num[0] < 1 || num[0] > 240 || num[0] != floor(num[0])) {
                fprintf(stderr, "%s:%d: fps must be one whole number 1..240\n", what, line); goto fail; }
            s->fps = (int)num[0];
        } else if (!strcmp(tok[0], "duration")) {
            if (nt != 2 || ss_number(tok[1], &duration) || duration <= 0 || duration > 600) {
                fprintf(stderr, "%s:%d: duration must be one number of seconds in (0, 600]\n", what, line); goto fail; }
        } else if (!strcmp(tok[0], "key") || !strcmp(tok[0], "pulse")) {
            int pulse = tok[0][0] == 'p', nn = pulse ? 4 : 1;
            if (nt < 1 + nn + 1) { fprintf(stderr, "%s:%d: %s needs %s and at least one NAME=VALUE\n", what, line, tok[0],
                                           pulse ? "T RISE HOLD FALL" : "a time"); goto fail; }
            for (int i = 0; i < nn; i++)
                if (ss_number(tok[1 + i], &num[i]) || num[i] < 0 || num[i] > 600) {
                    fprintf(stderr, "%s:%d: '%s' is not a time in seconds (0..600)\n", what, line, tok[1 + i]); goto fail; }
            double t[4], f[4];
            int nk;
            if (pulse) {
                t[0] = num[0]; t[1] = t[0] + num[1]; t[2] = t[1] + num[2]; t[3] = t[2] + num[3];
                f[0] = 0; f[1] = 1; f[2] = 1; f[3] = 0;
                nk = 4;
            } else {
                t[0] = num[0]; f[0] = 1;
                nk = 1;
            }
            for (int i = 1 + nn; i < nt; i++)
                if (ss_assign(s, tok[i], t, f, nk, what, line, name_ok, ctx)) goto fail;
            if (t[nk - 1] > last) last = t[nk - 1];
        } else {
            fprintf(stderr, "%s:%d: unknown statement '%s' (fps, duration, key, pulse)\n", what, line, tok[0]);
            goto fail;
        }
    }
    s->duration_s = duration > 0 ? duration : last;
    if (s->duration_s <= 0) { fprintf(stderr, "%s: no duration and no key after 0 s\n", what); goto fail; }
    return 0;
fail:
    ss_free(s);
    return -EINVAL;
}

int ss_load(struct ss_script *s, const char *path, ss_name_ok_fn name_ok, void *ctx)
{
    FILE *f = fopen(path, "r");
    if (!f) { int e = errno; fprintf(stderr, "%s: %s\n", path, strerror(e)); return -e; }
    char *text = malloc((1u << 20) + 1);
    if (!text) { fclose(f); return -ENOMEM; }
    size_t n = fread(text, 1, 1u << 20, f);
    int big = !feof(f) && fgetc(f) != EOF;
    fclose(f);
    if (big) { fprintf(stderr, "%s: larger than 1 MiB\n", path); free(text); return -EINVAL; }
    text[n] = 0;
    int r = ss_parse(s, text, path, name_ok, ctx);
    free(text);
    return r;
}

void ss_free(struct ss_script *s)
{
    for (int i = 0; i < s->n_channels; i++) free(s->ch[i].keys);
    s->n_channels = 0;
}

double ss_sample(const struct ss_channel *c, double t)
{
    double t0 = 0, v0 = 0;
    for (int i = 0; i < c->n_keys; i++) {
        const struct ss_key *k = &c->keys[i];
        if (t < k->t_s) {
            if (k->t_s <= t0) return k->v;
            return v0 + (k->v - v0) * (t - t0) / (k->t_s - t0);
        }
        t0 = k->t_s;
        v0 = k->v;
    }
    return v0;
}

double ss_value(const struct ss_script *s, const char *name, double t)
{
    for (int i = 0; i < s->n_channels; i++)
        if (!strcmp(s->ch[i].name, name)) return ss_sample(&s->ch[i], t);
    return 0;
}

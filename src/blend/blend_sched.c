/* SPDX-License-Identifier: Apache-2.0 */
/* blend_sched.c — weight schedule parser and sampler (format in blend_sched.h). */
#include "blend/blend_sched.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "blend/blend_eval.h"
#include "core/log.h"

const char blend_sched_demo[] =
    "# built-in demo: face 0 runs through the FACS AU set, face 1 through ARKit shapes\n"
    "fps 30\nfaces 2\nduration 9.5\n"
    "key 0.4 AU1=0 AU2=0\n"
    "key 1.0 AU1=1 AU2=1 AU5=0.6\n"
    "key 1.6 AU1=0 AU2=0 AU5=0\n"
    "key 1.9 AU45=0\nkey 2.05 AU45=1\nkey 2.2 AU45=0\n"
    "key 2.4 AU12=0 AU6=0\nkey 3.2 AU12=1 AU6=0.8\nkey 3.8 AU12=0 AU6=0\n"
    "key 4.0 AU26=0 AU25=0\nkey 4.7 AU26=1 AU25=0.6\nkey 5.3 AU26=0 AU25=0\n"
    "key 5.5 AU4=0 AU15=0 AU17=0\nkey 6.2 AU4=1 AU15=1 AU17=0.7\nkey 6.8 AU4=0 AU15=0 AU17=0\n"
    "key 7.0 AU9=0 AU10=0\nkey 7.6 AU9=1 AU10=0.7\nkey 8.2 AU9=0 AU10=0\n"
    "key 8.4 AU20=0 AU14=0\nkey 8.9 AU20=0.8 AU14=0.5\nkey 9.4 AU20=0 AU14=0\n"
    "key 0.5 face=1 mouthSmileLeft=0 eyeBlinkRight=0\n"
    "key 1.5 face=1 mouthSmileLeft=1 eyeBlinkRight=1 browOuterUpLeft=0.8\n"
    "key 2.5 face=1 mouthSmileLeft=0 eyeBlinkRight=0 browOuterUpLeft=0\n"
    "key 3.0 face=1 jawOpen=0 mouthFunnel=0\nkey 4.0 face=1 jawOpen=0.7 mouthFunnel=0.8\n"
    "key 5.0 face=1 jawOpen=0 mouthFunnel=0 mouthPucker=0\nkey 6.0 face=1 mouthPucker=1 jawLeft=0\n"
    "key 7.0 face=1 mouthPucker=0 jawLeft=1 cheekPuff=0\nkey 8.0 face=1 jawLeft=0 cheekPuff=1\n"
    "key 9.0 face=1 cheekPuff=0\n";

#define PERR(...) do { char m_[256]; snprintf(m_, sizeof m_, __VA_ARGS__); \
    LOG_E("blend", "%s:%d: %s", what, line, m_); return -EINVAL; } while (0)

static int parse_line(struct blend_sched *s, char *p, const char *what, int line, const struct blend_basis *b,
                      int32_t *last_ms, int *max_face)
{
    char *save = NULL, *tok = strtok_r(p, " \t\r", &save);
    if (!tok) return 0;
    char *end;
    if (!strcmp(tok, "fps") || !strcmp(tok, "faces") || !strcmp(tok, "duration")) {
        char *v = strtok_r(NULL, " \t\r", &save);
        if (!v) PERR("'%s' needs a value", tok);
        double x = strtod(v, &end);
        if (*end || !isfinite(x)) PERR("'%s': '%s' is not a number", tok, v);
        if (strtok_r(NULL, " \t\r", &save)) PERR("'%s' takes one value", tok);
        if (!strcmp(tok, "fps")) {
            if (x != floor(x) || x < 1 || x > 240) PERR("fps %s: expected an integer 1..240", v);
            s->fps = (int)x;
        } else if (!strcmp(tok, "faces")) {
            if (x != floor(x) || x < 1 || x > BLEND_MAX_FACES) PERR("faces %s: expected 1..%d", v, BLEND_MAX_FACES);
            s->n_faces = (int)x;
        } else {
            if (x <= 0 || x > 3600) PERR("duration %s: expected 0 < seconds <= 3600", v);
            s->duration_ms = (int32_t)lrint(x * 1000.0);
        }
        return 0;
    }
    if (strcmp(tok, "key")) PERR("unknown statement '%s' (fps, faces, duration or key)", tok);
    char *ts = strtok_r(NULL, " \t\r", &save);
    if (!ts) PERR("'key' needs a time in seconds");
    double t = strtod(ts, &end);
    if (*end || !isfinite(t) || t < 0 || t > 3600) PERR("key time '%s': expected 0..3600 seconds", ts);
    int face = 0, n = 0;
    while ((tok = strtok_r(NULL, " \t\r", &save))) {
        char *eq = strchr(tok, '=');
        if (!eq) PERR("'%s': expected NAME=WEIGHT or face=N", tok);
        *eq = 0;
        if (!strcmp(tok, "face")) {
            long f = strtol(eq + 1, &end, 10);
            if (*end || eq[1] == 0 || f < 0 || f >= BLEND_MAX_FACES) PERR("face '%s': expected 0..%d", eq + 1, BLEND_MAX_FACES - 1);
            face = (int)f;
            continue;
        }
        int ti = blend_basis_find(b, tok);
        if (ti < 0) PERR("unknown target '%s' (see the basis names: `avatarbox basis --list`)", tok);
        double w = strtod(eq + 1, &end);
        if (*end || eq[1] == 0 || !(w >= -1.0 && w <= 1.0)) PERR("%s=%s: weight must be a number in [-1, 1]", tok, eq + 1);
        int32_t ms = (int32_t)lrint(t * 1000.0);
        int32_t *last = &last_ms[face * BLEND_MAX_TARGETS + ti];
        if (ms <= *last) PERR("%s of face %d: key at %.3f s is not after its previous key", tok, face, t);
        *last = ms;
        if (s->n_keys >= BLEND_SCHED_MAX_KEYS) PERR("more than %d keys", BLEND_SCHED_MAX_KEYS);
        s->keys[s->n_keys++] = (struct blend_key){ ms, (uint8_t)face, (uint8_t)ti, blend_q15_from_double(w) };
        if (face > *max_face) *max_face = face;
        n++;
    }
    if (!n) PERR("key at %s s sets no target", ts);
    return 0;
}

int blend_sched_parse(struct blend_sched *s, const char *text, const char *what, const struct blend_basis *b)
{
    static int32_t last_ms[BLEND_MAX_FACES * BLEND_MAX_TARGETS];
    char buf[1024];
    int line = 0, max_face = 0;
    s->fps = 30;
    s->n_faces = 0;
    s->duration_ms = 0;
    s->n_keys = 0;
    for (int i = 0; i < BLEND_MAX_FACES * BLEND_MAX_TARGETS; i++) last_ms[i] = -1;
    const char *p = text;
    while (*p) {
        const char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) : strlen(p);
        line++;
        if (len >= sizeof buf) PERR("line longer than %zu bytes", sizeof buf - 1);
        memcpy(buf, p, len);
        buf[len] = 0;
        char *hash = strchr(buf, '#');
        if (hash) *hash = 0;
        int rc = parse_line(s, buf, what, line, b, last_ms, &max_face);
        if (rc) return rc;
        p += len + (nl ? 1 : 0);
    }
    if (!s->n_faces) s->n_faces = max_face + 1;
    if (max_face >= s->n_faces) PERR("a key drives face %d but 'faces' is %d", max_face, s->n_faces);
    if (!s->duration_ms) {
        for (int k = 0; k < s->n_keys; k++)
            if (s->keys[k].t_ms > s->duration_ms) s->duration_ms = s->keys[k].t_ms;
        if (!s->duration_ms) PERR("no keys and no duration: nothing to play");
    }
    return 0;
}

int blend_sched_load(struct blend_sched *s, const char *path, const struct blend_basis *b)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        int e = errno;
        LOG_E("blend", "%s: %s", path, strerror(e));
        return -e;
    }
    static char text[1 << 20];
    size_t n = fread(text, 1, sizeof text - 1, f);
    int big = !feof(f);
    fclose(f);
    if (big) {
        LOG_E("blend", "%s: schedule larger than 1 MiB", path);
        return -EFBIG;
    }
    text[n] = 0;
    if (strlen(text) != n) {
        LOG_E("blend", "%s: schedule contains a NUL byte", path);
        return -EINVAL;
    }
    return blend_sched_parse(s, text, path, b);
}

void blend_sched_sample(const struct blend_sched *s, int32_t t, int f, int nt, int16_t *w)
{
    int32_t t0[BLEND_MAX_TARGETS], t1[BLEND_MAX_TARGETS];
    int16_t w0[BLEND_MAX_TARGETS], w1[BLEND_MAX_TARGETS];
    if (nt > BLEND_MAX_TARGETS) nt = BLEND_MAX_TARGETS;
    for (int i = 0; i < nt; i++) { t0[i] = 0; w0[i] = 0; t1[i] = -1; w1[i] = 0; }
    for (int k = 0; k < s->n_keys; k++) {
        const struct blend_key *key = &s->keys[k];
        if (key->face != f || key->target >= nt) continue;
        if (key->t_ms <= t) { t0[key->target] = key->t_ms; w0[key->target] = key->w_q15; }
        else if (t1[key->target] < 0) { t1[key->target] = key->t_ms; w1[key->target] = key->w_q15; }
    }
    for (int i = 0; i < nt; i++) {
        if (t1[i] < 0 || t1[i] <= t0[i]) { w[i] = w0[i]; continue; }
        int64_t num = (int64_t)(w1[i] - w0[i]) * (t - t0[i]);
        w[i] = (int16_t)(w0[i] + num / (t1[i] - t0[i]));
    }
}

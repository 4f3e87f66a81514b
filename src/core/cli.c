/* SPDX-License-Identifier: Apache-2.0 */
/* cli.c — table-driven long options (cli.h). */
#include "core/cli.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const struct avb_cli_opt *find(const struct avb_cli_opt *tab, const char *name)
{
    for (; tab->name; tab++)
        if (!strcmp(tab->name, name)) return tab;
    return NULL;
}

static int whole(const char *s, double lo, double hi, int *out)
{
    char *e;
    errno = 0;
    long v = strtol(s, &e, 10);
    if (e == s || *e || errno || v < lo || v > hi) return -EINVAL;
    *out = (int)v;
    return 0;
}

static int set_value(const struct avb_cli_opt *o, const char *v, char *field)
{
    switch (o->kind) {
    case AVB_CLI_K_STR: *(const char **)(void *)field = v; return 0;
    case AVB_CLI_K_INT: return whole(v, o->min, o->max, (int *)(void *)field);
    case AVB_CLI_K_FLOAT: {
        char *e;
        double d = strtod(v, &e);
        if (e == v || *e || !isfinite(d) || d < o->min || d > o->max) return -EINVAL;
        *(float *)(void *)field = (float)d;
        return 0;
    }
    case AVB_CLI_K_SIZE: {
        char w[16];
        const char *x = strchr(v, 'x');
        if (!x || (size_t)(x - v) >= sizeof w) return -EINVAL;
        memcpy(w, v, (size_t)(x - v));
        w[x - v] = 0;
        struct avb_cli_size s;
        if (whole(w, o->min, o->max, &s.w) || whole(x + 1, o->min, o->max, &s.h)) return -EINVAL;
        *(struct avb_cli_size *)(void *)field = s;
        return 0;
    }
    case AVB_CLI_K_SET: break;
    }
    return -EINVAL;
}

static void expected(const char *cmd, const struct avb_cli_opt *o, const char *v)
{
    if (o->kind == AVB_CLI_K_INT)
        fprintf(stderr, "avatarbox %s: %s '%s': expected a whole number from %.0f to %.0f\n", cmd, o->name, v, o->min, o->max);
    else if (o->kind == AVB_CLI_K_FLOAT)
        fprintf(stderr, "avatarbox %s: %s '%s': expected a number from %g to %g\n", cmd, o->name, v, o->min, o->max);
    else
        fprintf(stderr, "avatarbox %s: %s '%s': expected WxH, each side from %.0f to %.0f\n", cmd, o->name, v, o->min, o->max);
}

int avb_cli_parse(const char *cmd, const struct avb_cli_opt *tab, void *dst, int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        const struct avb_cli_opt *o = find(tab, argv[i]);
        if (!o) { fprintf(stderr, "avatarbox %s: unknown option '%s'\n", cmd, argv[i]); return -EINVAL; }
        char *field = (char *)dst + o->off;
        if (o->kind == AVB_CLI_K_SET) { *(int *)(void *)field = (int)o->min; continue; }
        if (i + 1 >= argc) { fprintf(stderr, "avatarbox %s: %s needs a value\n", cmd, o->name); return -EINVAL; }
        const char *v = argv[++i];
        if (set_value(o, v, field)) { expected(cmd, o, v); return -EINVAL; }
    }
    return 0;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* cap_test_util.h — helpers shared by the capture tests: a temp directory, a log sink that keeps
 * the last error line, running a shell command into a buffer. */
#ifndef AVB_CAP_TEST_UTIL_H
#define AVB_CAP_TEST_UTIL_H
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "core/log.h"

static char t_dir[64];
static char t_log[1024];

static void t_sink(void *ctx, int level, const char *line, int len)
{
    (void)ctx;
    if (level == AVB_LOG_ERROR) snprintf(t_log, sizeof t_log, "%.*s", len, line);
}

static void t_setup(void)
{
    snprintf(t_dir, sizeof t_dir, "/tmp/avb_cap_XXXXXX");
    if (!mkdtemp(t_dir)) { perror("mkdtemp"); exit(1); }
    avb_log_set_sink(t_sink, NULL);
}

static void t_teardown(void)
{
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", t_dir);
    if (system(cmd) != 0) fprintf(stderr, "cleanup of %s failed\n", t_dir);
}

static const char *t_path(const char *name)
{
    static char buf[4][256];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", t_dir, name);
    return buf[k];
}

/* Runs cmd, returns its stdout (static buffer, NUL-terminated) or NULL when it failed. */
static __attribute__((unused)) char *t_shell(const char *cmd, size_t *n_out)
{
    static char out[1 << 20];
    FILE *p = popen(cmd, "r");
    if (!p) return NULL;
    size_t n = fread(out, 1, sizeof out - 1, p);
    out[n] = 0;
    int rc = pclose(p);
    if (n_out) *n_out = n;
    return rc == 0 ? out : NULL;
}

static __attribute__((unused)) int t_have(const char *tool)
{
    char cmd[128];
    snprintf(cmd, sizeof cmd, "command -v %s >/dev/null 2>&1", tool);
    return system(cmd) == 0;
}
#endif

/* SPDX-License-Identifier: Apache-2.0 */
#include "core/log.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

static const char level_char[] = "EWIDT";
static const char *const level_names[] = { "error", "warn", "info", "debug", "trace" };

static void stderr_sink(void *ctx, int level, const char *line, int len)
{
    (void)ctx; (void)level;
    ssize_t r = write(2, line, (size_t)len);
    (void)r;
}

static int initial_threshold(void)
{
    const char *e = getenv("AVATARBOX_LOG");
    int l = e ? avb_log_parse_level(e) : -1;
    return l >= 0 ? l : AVB_LOG_INFO;
}

int avb_log_threshold = AVB_LOG_INFO;
static avb_log_sink_fn sink = stderr_sink;
static void *sink_ctx;

__attribute__((constructor)) static void log_init_from_env(void) { avb_log_threshold = initial_threshold(); }

void avb_log_set_level(int level)
{
    if (level < AVB_LOG_ERROR) level = AVB_LOG_ERROR;
    if (level > AVB_LOG_TRACE) level = AVB_LOG_TRACE;
    avb_log_threshold = level;
}

int avb_log_parse_level(const char *s)
{
    if (s[0] >= '0' && s[0] <= '4' && s[1] == 0) return s[0] - '0';
    for (int i = 0; i <= AVB_LOG_TRACE; i++)
        if (strcasecmp(s, level_names[i]) == 0) return i;
    return -EINVAL;
}

void avb_log_set_sink(avb_log_sink_fn fn, void *ctx)
{
    sink = fn ? fn : stderr_sink;
    sink_ctx = fn ? ctx : NULL;
}

void avb_vlog(int level, const char *module, const char *fmt, va_list ap)
{
    char buf[512];
    if (level < 0) level = 0;
    if (level > AVB_LOG_TRACE) level = AVB_LOG_TRACE;
    int n = snprintf(buf, sizeof buf, "%c %s: ", level_char[level], module);
    if (n < 0) return;
    int m = vsnprintf(buf + n, sizeof buf - (size_t)n, fmt, ap);
    if (m < 0) m = 0;
    int len = n + m;
    if (len > (int)sizeof buf - 2) len = (int)sizeof buf - 2;
    buf[len++] = '\n';
    buf[len] = 0;
    sink(sink_ctx, level, buf, len);
}

void avb_log(int level, const char *module, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    avb_vlog(level, module, fmt, ap);
    va_end(ap);
}

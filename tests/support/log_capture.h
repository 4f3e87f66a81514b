/* SPDX-License-Identifier: Apache-2.0 */
/* log_capture.h — the log of a test case caught in one buffer, so the case can check the messages
 * that bad input must give (core/log.h sinks).
 *
 *   capture_start();  ...code that logs...;  capture_stop();
 *   CHECK(strstr(logbuf, "line 3: unknown key") != NULL);
 *
 * logbuf holds every line since capture_start (NUL-terminated, loglen bytes); lines beyond its
 * 16 KiB are dropped. One test binary, one thread logging at a time. Header only. */
#ifndef TESTS_LOG_CAPTURE_H
#define TESTS_LOG_CAPTURE_H
#include <string.h>
#include "core/log.h"

static char logbuf[16384];
static size_t loglen;

static void capture(void *ctx, int level, const char *line, int len)
{
    (void)ctx; (void)level;
    if (loglen + (size_t)len < sizeof logbuf) { memcpy(logbuf + loglen, line, (size_t)len); loglen += (size_t)len; logbuf[loglen] = 0; }
}
static void capture_start(void) { loglen = 0; logbuf[0] = 0; avb_log_set_sink(capture, NULL); }
static void capture_stop(void) { avb_log_set_sink(NULL, NULL); }
#endif

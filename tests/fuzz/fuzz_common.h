/* SPDX-License-Identifier: Apache-2.0 */
/* fuzz_common.h — shared bits of the libFuzzer targets: a silent log sink (the loaders log every bad
 * input; writing that to stderr would dominate the run), a memfd holding the input for readers
 * that take a path (fz_input_path: both at once), and CRC fix-ups so mutations reach the
 * structure checks behind a checksum. */
#ifndef AVB_FUZZ_COMMON_H
#define AVB_FUZZ_COMMON_H
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include "core/log.h"

static void fz_quiet_sink(void *ctx, int level, const char *line, int len) { (void)ctx; (void)level; (void)line; (void)len; }

static inline void fz_quiet(void)
{
    if (!getenv("FUZZ_LOG")) avb_log_set_sink(fz_quiet_sink, NULL);
}

/* The input as a file: /proc/self/fd/N of a memfd rewritten for every input. */
static inline const char *fz_as_file(const uint8_t *data, size_t size)
{
    static int fd = -1;
    static char path[64];
    if (fd < 0) {
        fd = memfd_create("fuzz-input", 0);
        if (fd < 0) return NULL;
        snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    }
    if (ftruncate(fd, 0) || pwrite(fd, data, size, 0) != (ssize_t)size) return NULL;
    return path;
}

/* The input as a file for the readers that take a path, the log silenced at the first input. */
static inline const char *fz_input_path(const uint8_t *data, size_t size)
{
    static int quiet;
    if (!quiet) { fz_quiet(); quiet = 1; }
    return fz_as_file(data, size);
}

static inline void fz_put_le32(uint8_t *p, uint32_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24); }
static inline uint32_t fz_le32(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }
#endif

/* SPDX-License-Identifier: Apache-2.0 */
/* arena_file.c — avb_arena_read_file (arena_file.h). */
#include "core/arena_file.h"
#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "core/log.h"

int avb_arena_read_file(struct avb_arena *a, const char *path, size_t max_bytes, size_t align, const char *mod,
                        const char *hint, struct avb_file_bytes *out)
{
    out->p = NULL;
    out->len = 0;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        LOG_E(mod, "%s: cannot open: %s%s%s%s", path, strerror(e), hint ? " (" : "", hint ? hint : "", hint ? ")" : "");
        return -e;
    }
    struct stat st = { 0 };
    if (fstat(fd, &st) || st.st_size <= 0 || (uint64_t)st.st_size > max_bytes) {
        LOG_E(mod, "%s: size %lld: not a file of 1 .. %zu bytes", path, (long long)st.st_size, max_bytes);
        close(fd);
        return -EINVAL;
    }
    size_t n = (size_t)st.st_size, got = 0;
    uint8_t *p = avb_arena_alloc(a, n, align, path);
    if (!p) {
        close(fd);
        return -ENOMEM;
    }
    while (got < n) {
        ssize_t r = read(fd, p + got, n - got);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) {
            int e = r < 0 ? errno : EIO;
            LOG_E(mod, "%s: read failed at byte %zu: %s", path, got, strerror(e));
            close(fd);
            return -e;
        }
        got += (size_t)r;
    }
    close(fd);
    out->p = p;
    out->len = n;
    return 0;
}

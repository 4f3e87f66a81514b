/* SPDX-License-Identifier: Apache-2.0 */
/* replay_guard.c — the streams' read windows on the capture (replay.h). The iso payloads are read
 * from the file while replaying; when another program truncates or rewrites it under the replay,
 * the read comes back short and the stream ends there (replay_xfer.c warns once), so a shrinking
 * file never takes the process down (a mapping of it would raise SIGBUS). */
#include <errno.h>
#include <string.h>
#include <unistd.h>
#include "replay/replay.h"
#include "core/log.h"

const uint8_t *rp_window_at(struct rp_window *w, uint64_t off, uint32_t len)
{
    if (w->len && off >= w->off && off + len <= w->off + w->len) return w->buf + (off - w->off);
    w->len = 0;
    if (!w->buf || len > RP_WINDOW_BYTES) {
        LOG_E("replay", "%s: a %u-byte packet at offset %llu is larger than the %u-byte read window", rp.path, len,
              (unsigned long long)off, RP_WINDOW_BYTES);
        return NULL;
    }
    size_t got = 0;
    while (got < RP_WINDOW_BYTES) {
        ssize_t k = pread(rp.fd, w->buf + got, RP_WINDOW_BYTES - got, (off_t)(off + got));
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) { LOG_E("replay", "%s: read at offset %llu: %s", rp.path, (unsigned long long)(off + got), strerror(errno)); return NULL; }
        if (k == 0) break; /* the end of the file */
        got += (size_t)k;
    }
    if (got < len) return NULL; /* the file no longer holds the packet */
    w->off = off;
    w->len = got;
    return w->buf;
}

void rp_window_drop(struct rp_window *w) { w->len = 0; }

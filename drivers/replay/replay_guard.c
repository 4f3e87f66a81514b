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

/* ---- the shared ring (replay.h) ---- */

/* The file offset of the next packet with bytes of stream o (a few packets ahead at most), or
 * UINT64_MAX when it has none to come: inactive, ended, or only empty packets next. */
static uint64_t next_off(const struct libusb_device *d, const struct rp_stream *o)
{
    if (!o->active || d->gone || o->shrunk) return UINT64_MAX;
    for (uint32_t i = o->pos, end = o->pos + 64; i < o->n && i < end; i++)
        if (o->pkt[i].len) return o->pkt[i].off;
    return UINT64_MAX;
}

/* 1 when moving the ring's start up to new_lo (or dropping it: new_lo = UINT64_MAX) takes away
 * the next packet of an active stream other than s that it holds now. */
static int ring_in_use(const struct rp_stream *s, uint64_t new_lo)
{
    for (int i = 0; i < rp.n_devs; i++)
        for (int k = 0; k < rp.devs[i].n_streams; k++) {
            const struct rp_stream *o = &rp.devs[i].streams[k];
            if (o == s) continue;
            uint64_t n = next_off(&rp.devs[i], o);
            if (n != UINT64_MAX && n >= rp.ring.lo && n < rp.ring.hi && n < new_lo) return 1;
        }
    return 0;
}

/* Reads the file's bytes [rp.ring.hi, hi) into the ring (its start moves up to keep RP_RING_BYTES).
 * 0, or -EIO (a read error, logged). A read that ends early (the end of the file) leaves hi lower. */
static int ring_fill(uint64_t hi)
{
    struct rp_ring *g = &rp.ring;
    while (g->hi < hi) {
        uint64_t pos = g->hi % RP_RING_BYTES;
        size_t want = RP_RING_BYTES - pos;
        if (want > hi - g->hi) want = (size_t)(hi - g->hi);
        ssize_t k = pread(rp.fd, g->buf + pos, want, (off_t)g->hi);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) {
            LOG_E("replay", "%s: read at offset %llu: %s", rp.path, (unsigned long long)g->hi, strerror(errno));
            g->lo = g->hi = 0;
            return -EIO;
        }
        if (k == 0) break;
        g->hi += (uint64_t)k;
        if (g->hi - g->lo > RP_RING_BYTES) g->lo = g->hi - RP_RING_BYTES;
    }
    return 0;
}

/* The ring's bytes [off, off + len) when it holds them (one piece, or copied into s->win). */
static const uint8_t *ring_get(struct rp_stream *s, uint64_t off, uint32_t len)
{
    const struct rp_ring *g = &rp.ring;
    if (off < g->lo || off + len > g->hi) return NULL;
    uint64_t pos = off % RP_RING_BYTES;
    if (pos + len <= RP_RING_BYTES) return g->buf + pos;
    size_t first = (size_t)(RP_RING_BYTES - pos);
    memcpy(s->win.buf, g->buf + pos, first);
    memcpy(s->win.buf + first, g->buf, len - first);
    s->win.off = off;
    s->win.len = len;
    return s->win.buf;
}

const uint8_t *rp_stream_bytes(struct rp_stream *s, uint64_t off, uint32_t len)
{
    struct rp_window *w = &s->win;
    if (w->len && off >= w->off && off + len <= w->off + w->len) return w->buf + (off - w->off);
    struct rp_ring *g = &rp.ring;
    if (!g->buf || len > RP_WINDOW_BYTES) return rp_window_at(w, off, len);
    const uint8_t *p = ring_get(s, off, len);
    if (p) return p;
    uint64_t hi = off + len, step = RP_RING_STEP;
    if (g->hi > g->lo && off >= g->lo && off <= g->hi + step) { /* ahead of the ring, close: extend it */
        uint64_t to = g->hi + (hi - g->hi + step - 1) / step * step;
        uint64_t new_lo = to - g->lo > RP_RING_BYTES ? to - RP_RING_BYTES : g->lo;
        if (off < new_lo || ring_in_use(s, new_lo)) return rp_window_at(w, off, len);
    } else { /* empty, or far from where it is: start it here unless another stream reads there */
        if (g->hi > g->lo && ring_in_use(s, UINT64_MAX)) return rp_window_at(w, off, len);
        g->lo = g->hi = off;
    }
    if (ring_fill(g->hi + (hi - g->hi + step - 1) / step * step)) return NULL;
    return ring_get(s, off, len); /* NULL: the file no longer holds the packet */
}

void rp_ring_drop(void) { rp.ring.lo = rp.ring.hi = 0; }

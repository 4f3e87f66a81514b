/* SPDX-License-Identifier: Apache-2.0 */
/* replay_xfer.c — asynchronous transfers, the event loop, pacing and the stats file.
 *
 * A transfer moves: idle -> submitted (an iso IN goes to its endpoint's stream queue, a control or
 * bulk OUT is answered at once, a bulk IN without recorded data waits) -> done (status set) ->
 * callback (inside libusb_handle_events*, lock released, so the callback may resubmit, cancel or even
 * run handle_events again, as libfreenect does when a device disappears) -> idle.
 * Iso packets are copied in recorded order into packet slot i = buffer + sum of the lengths of
 * packets 0..i-1 (libusb's layout; i * slot for equal lengths), each truncated to its slot
 * (LIBUSB_TRANSFER_OVERFLOW) with its recorded status. A packet is due at
 * wall_base + (ts - cap_base) / speed, where the base is taken when the stream is started; speed 0
 * makes everything due at once. A recorded -EPIPE completion gives LIBUSB_TRANSFER_STALL; a recorded
 * -ESHUTDOWN/-ENODEV completes the transfer with LIBUSB_TRANSFER_NO_DEVICE and marks the device (and
 * the devices that left with it in the capture) gone: every pending transfer completes NO_DEVICE and
 * every later call returns LIBUSB_ERROR_NO_DEVICE. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/uio.h>
#include <unistd.h>
#include "replay/replay.h"
#include "core/log.h"

enum { X_IDLE, X_SUBMITTED, X_DONE };

struct rp_xfer {
    _Alignas(16) struct rp_xfer *next;
    struct rp_queue *q;
    struct libusb_device *dev;
    uint64_t deadline_ns;      /* 0 = no timeout */
    uint32_t fill_off;
    int state, filled, worst;
};
#define XPUB(x) ((struct libusb_transfer *)((x) + 1))
#define XPRIV(t) (((struct rp_xfer *)(void *)(t)) - 1)

static void q_push(struct rp_queue *q, struct rp_xfer *x)
{
    x->next = NULL;
    x->q = q;
    if (q->tail) q->tail->next = x; else q->head = x;
    q->tail = x;
    q->n++;
}

static struct rp_xfer *q_pop(struct rp_queue *q)
{
    struct rp_xfer *x = q->head;
    if (!x) return NULL;
    q->head = x->next;
    if (!q->head) q->tail = NULL;
    q->n--;
    x->next = NULL;
    x->q = NULL;
    return x;
}

static void q_remove(struct rp_xfer *x)
{
    struct rp_queue *q = x->q;
    if (!q) return;
    struct rp_xfer **pp = &q->head, *prev = NULL;
    while (*pp && *pp != x) { prev = *pp; pp = &(*pp)->next; }
    if (!*pp) return;
    *pp = x->next;
    if (q->tail == x) q->tail = prev;
    q->n--;
    x->next = NULL;
    x->q = NULL;
}

int rp_ms_errno_to_status(int err)
{
    switch (err) {
    case 0: return LIBUSB_TRANSFER_COMPLETED;
    case -EPIPE: return LIBUSB_TRANSFER_STALL;
    case -EOVERFLOW: return LIBUSB_TRANSFER_OVERFLOW;
    case -ENODEV: case -ESHUTDOWN: return LIBUSB_TRANSFER_NO_DEVICE;
    case -ENOENT: case -ECONNRESET: return LIBUSB_TRANSFER_CANCELLED;
    default: return LIBUSB_TRANSFER_ERROR;
    }
}

/* Moves x to the done queue with status st (iso: actual_length = sum of the packets'). */
static void complete(struct rp_xfer *x, int st)
{
    struct libusb_transfer *t = XPUB(x);
    q_remove(x);
    t->status = (enum libusb_transfer_status)st;
    if (t->type == LIBUSB_TRANSFER_TYPE_ISOCHRONOUS) {
        int sum = 0;
        for (int i = 0; i < t->num_iso_packets; i++) {
            if (i >= x->filled) { t->iso_packet_desc[i].actual_length = 0;
                                  t->iso_packet_desc[i].status = (enum libusb_transfer_status)st; }
            sum += (int)t->iso_packet_desc[i].actual_length;
        }
        t->actual_length = sum;
    }
    if (st == LIBUSB_TRANSFER_CANCELLED) rp.st.cancelled++;
    else if (st == LIBUSB_TRANSFER_STALL) rp.st.stalls++;
    else if (st == LIBUSB_TRANSFER_NO_DEVICE) rp.st.no_device++;
    else if (st == LIBUSB_TRANSFER_TIMED_OUT) rp.st.timeouts++;
    rp.st.transfers++;
    x->state = X_DONE;
    q_push(&rp.done, x);
    rp_signal();
}

/* Under rp.lock. The fd is written once until the next drain: it is readable or it is not, however
 * many transfers completed meanwhile (two system calls per event loop pass, not one per transfer). */
void rp_signal(void)
{
    uint64_t one = 1;
    if (rp.event_fd < 0 || rp.event_armed) return;
    if (write(rp.event_fd, &one, sizeof one) < 0) { /* full counter: already readable */ }
    rp.event_armed = 1;
}

static void drain_signal(void)
{
    uint64_t v;
    if (rp.event_fd < 0 || !rp.event_armed) return;
    if (read(rp.event_fd, &v, sizeof v) < 0) { /* EAGAIN: nothing pending */ }
    rp.event_armed = 0;
}

static void flush_queue(struct rp_queue *q, struct libusb_device *d, int st)
{
    struct rp_xfer *x = q->head;
    while (x) {
        struct rp_xfer *nx = x->next;
        if (!d || x->dev == d) complete(x, st);
        x = nx;
    }
}

void rp_device_gone(struct libusb_device *d)
{
    if (d->gone) return;
    d->gone = 1;
    LOG_I("replay", "%s: device bus %u addr %u left (as recorded)", rp.path, d->bus, d->addr);
    for (int i = 0; i < d->n_streams; i++) { flush_queue(&d->streams[i].q, NULL, LIBUSB_TRANSFER_NO_DEVICE); d->streams[i].active = 0; }
    flush_queue(&rp.waiting, d, LIBUSB_TRANSFER_NO_DEVICE);
    d->reply_state = 0;
    for (int i = 0; i < rp.n_devs; i++) /* the devices that left in the same unplug */
        if (rp.devs[i].gone_recorded && rp.devs[i].bus == d->bus && !rp.devs[i].gone) rp_device_gone(&rp.devs[i]);
    struct libusb_device *hub = d->parent;
    if (hub && hub->parent && !hub->gone) { /* a Kinect's own hub leaves with its last device */
        int left = 0;
        for (int i = 0; i < rp.n_devs; i++) left += rp.devs[i].parent == hub && !rp.devs[i].gone;
        if (!left) hub->gone = 1;
    }
    pthread_cond_broadcast(&rp.cond);
}

static struct rp_stream *stream_of(struct libusb_device *d, uint8_t ep)
{
    for (int i = 0; i < d->n_streams; i++) if (d->streams[i].ep == ep) return &d->streams[i];
    return NULL;
}

void rp_stream_set(struct libusb_device *d, uint8_t ep, int on)
{
    struct rp_stream *s = stream_of(d, ep);
    if (!s || s->active == on) return;
    s->active = on;
    if (on) {
        s->wall_base_ns = avb_now_ns();
        s->cap_base_us = s->pos < s->n ? s->pkt[s->pos].ts_us : 0;
        s->last_due_ns = s->wall_base_ns;
    }
    LOG_D("replay", "%s: stream 0x%02x %s at packet %u of %u", rp.path, ep, on ? "started" : "stopped", s->pos, s->n);
    pthread_cond_broadcast(&rp.cond);
}

static uint64_t due_ns(const struct rp_stream *s, const struct rp_pkt *p)
{
    if (rp.speed_q16 == 0) return 0;
    int64_t dt = p->ts_us - s->cap_base_us;
    if (dt < 0) dt = 0;
    return s->wall_base_ns + (uint64_t)((((unsigned __int128)dt * 1000u) << 16) / rp.speed_q16);
}

/* ---- reading ahead straight into the transfer buffers ----
 * When a pass of the event loop has many packets due at once (SPEED=0, or catching up), the
 * packets every queued transfer will take are known before they are filled: each stream's packets
 * from its position on, in order, into the slots of its queued transfers (the rules of
 * stream_fill and put_packet, stopping at anything they treat specially: not yet due, the end of
 * the capture, a departure, an overflowing packet). pre_plan lists them, and pre_read reads them
 * from the file in offset order with preadv, every packet straight into its slot and the bytes
 * between them (record headers, slot padding) into a sink, one call for up to PRE_SPAN_BYTES of
 * the file. put_packet then finds its packet already in place (pre_done: the same packet, slot and
 * length as planned, and wholly read) instead of copying it from the ring; anything else (a short
 * read: the file shrank; a plan that does not match) takes the ring or window path as before. The
 * plan lives for one pass. This saves the copy from the ring into the slots: the capture's bytes
 * are copied once, by the kernel, into the client's buffers (libusb's own usbfs path copies once
 * too). */
#define PRE_MAX 4096               /* packets planned per pass (16 transfers x 16 packets x 2 streams = 512) */
#define PRE_SPAN_BYTES (512u << 10) /* file bytes per preadv */
#define PRE_GAP_BYTES (16u << 10)   /* a larger gap between two planned packets ends the call */
#define PRE_MIN_BYTES (128u << 10)  /* fewer planned bytes in a pass: not worth it (the ring reads them) */
#define PRE_IOV 512
struct pre_ent { uint64_t off; uint8_t *dst; uint32_t len; uint32_t ok; };
static struct pre_ent pre[PRE_MAX];
static uint32_t pre_count;
static uint8_t pre_sink[PRE_GAP_BYTES];

/* Plans stream s's packets into its queued transfers; returns the bytes planned. */
static uint64_t pre_plan_stream(struct libusb_device *d, struct rp_stream *s, uint64_t now)
{
    s->pre_first = pre_count;
    s->pre_pos = s->pos;
    s->pre_n = 0;
    if (!s->active || d->gone || s->shrunk) return 0;
    uint64_t bytes = 0;
    uint32_t pos = s->pos;
    for (struct rp_xfer *x = s->q.head; x; x = x->next) {
        struct libusb_transfer *t = XPUB(x);
        uint32_t fill_off = x->fill_off;
        for (int i = x->filled; i < t->num_iso_packets; i++) {
            if (pos >= s->n || pre_count >= PRE_MAX) return bytes;
            const struct rp_pkt *p = &s->pkt[pos];
            if (due_ns(s, p) > now || p->urb_status == -ENODEV || p->urb_status == -ESHUTDOWN) return bytes;
            uint32_t slot = t->iso_packet_desc[i].length;
            if (fill_off > (uint32_t)t->length) slot = 0;
            else if (slot > (uint32_t)t->length - fill_off) slot = (uint32_t)t->length - fill_off;
            if (p->len > slot) return bytes; /* overflow: put_packet's own path */
            pre[pre_count++] = (struct pre_ent){ p->off, t->buffer + fill_off, p->len, 0 };
            s->pre_n++;
            bytes += p->len;
            fill_off += t->iso_packet_desc[i].length;
            pos++;
        }
    }
    return bytes;
}

/* One preadv: the planned packets es[0..n) (file order) from file offset at, gaps into the sink. */
static void pre_flush(struct pre_ent **es, int n, struct iovec *iov, int niov, uint64_t at)
{
    if (!n) return;
    ssize_t k;
    do k = preadv(rp.fd, iov, niov, (off_t)at); while (k < 0 && errno == EINTR);
    uint64_t end = k > 0 ? at + (uint64_t)k : at;
    for (int i = 0; i < n; i++) es[i]->ok = es[i]->off + es[i]->len <= end;
}

/* Reads every planned packet of every stream, merged in file order. */
static void pre_read(void)
{
    static struct pre_ent *batch[PRE_IOV];
    static struct iovec iov[PRE_IOV];
    struct rp_stream *ss[RP_MAX_DEVS * RP_MAX_STREAMS];
    uint32_t next[RP_MAX_DEVS * RP_MAX_STREAMS];
    int ns = 0;
    for (int i = 0; i < rp.n_devs; i++)
        for (int k = 0; k < rp.devs[i].n_streams; k++)
            if (rp.devs[i].streams[k].pre_n) { ss[ns] = &rp.devs[i].streams[k]; next[ns++] = 0; }
    int nb = 0, niov = 0;
    uint64_t at = 0, end = 0;
    for (;;) {
        int best = -1;
        for (int j = 0; j < ns; j++)
            if (next[j] < ss[j]->pre_n &&
                (best < 0 || pre[ss[j]->pre_first + next[j]].off < pre[ss[best]->pre_first + next[best]].off))
                best = j;
        if (best < 0) break;
        struct pre_ent *e = &pre[ss[best]->pre_first + next[best]++];
        if (!e->len) { e->ok = 1; continue; }
        if (nb && (e->off < end || e->off - end > PRE_GAP_BYTES || niov + 2 > PRE_IOV || e->off + e->len - at > PRE_SPAN_BYTES)) {
            pre_flush(batch, nb, iov, niov, at);
            nb = niov = 0;
        }
        if (!nb) at = end = e->off;
        if (e->off > end) iov[niov++] = (struct iovec){ pre_sink, (size_t)(e->off - end) };
        iov[niov++] = (struct iovec){ e->dst, e->len };
        batch[nb++] = e;
        end = e->off + e->len;
    }
    pre_flush(batch, nb, iov, niov, at);
}

/* Plans and reads this pass's packets of device d's streams when there are enough of them. */
static void pre_fetch(struct libusb_device *d, uint64_t now)
{
    pre_count = 0;
    uint64_t bytes = 0;
    for (int k = 0; k < d->n_streams; k++) bytes += pre_plan_stream(d, &d->streams[k], now);
    if (bytes < PRE_MIN_BYTES) {
        for (int k = 0; k < d->n_streams; k++) d->streams[k].pre_n = 0;
        return;
    }
    pre_read();
}

/* 1 when packet p's n bytes are already in b, read there by pre_fetch in this pass. */
static int pre_done(const struct rp_stream *s, const struct rp_pkt *p, const uint8_t *b, uint32_t n)
{
    if (s->pos < s->pre_pos || s->pos - s->pre_pos >= s->pre_n) return 0;
    const struct pre_ent *e = &pre[s->pre_first + (s->pos - s->pre_pos)];
    return e->ok && e->off == p->off && e->dst == b && e->len == n;
}

/* Copies one recorded packet into the transfer's next slot: 0, or -EFAULT when its bytes are no
 * longer in the capture file (it shrank under the replay; nothing was delivered). */
static int put_packet(struct rp_stream *s, struct rp_xfer *x, const struct rp_pkt *p)
{
    struct libusb_transfer *t = XPUB(x);
    struct libusb_iso_packet_descriptor *pd = &t->iso_packet_desc[x->filled];
    uint32_t slot = pd->length, n = p->len;
    if (x->fill_off > (uint32_t)t->length) slot = 0;
    else if (slot > (uint32_t)t->length - x->fill_off) slot = (uint32_t)t->length - x->fill_off;
    int st = rp_ms_errno_to_status(p->status);
    if (n > slot) { n = slot; st = LIBUSB_TRANSFER_OVERFLOW; }
    uint8_t *b = t->buffer + x->fill_off;
    if (n && !pre_done(s, p, b, n)) {
        const uint8_t *src = rp_stream_bytes(s, p->off, n);
        if (!src) return -EFAULT;
        memcpy(b, src, n);
    }
    pd->actual_length = n;
    pd->status = (enum libusb_transfer_status)st;
    x->fill_off += pd->length;
    x->filled++;
    if (p->urb_status == -EPIPE && !x->worst) x->worst = -EPIPE;
    s->st_packets++; /* the end-of-frame check below reads the copy, never the mapping */
    s->st_bytes += n;
    if (n >= KIN_PKT_HDR_BYTES && kin_pkt_magic_ok(b) && (b[KIN_PKT_OFF_FLAG] & KIN_PKT_POS_MASK) == KIN_PKT_POS_EOF)
        s->st_frames++; /* end-of-frame flag */
    return 0;
}

/* The capture file lost the bytes of packet p: the stream ends there, as at the end of a capture
 * (transfers stay pending, like a device gone idle), with one warning. */
static void capture_shrank(struct rp_stream *s, const struct rp_pkt *p)
{
    s->n = s->pos;
    if (!s->shrunk)
        LOG_W("replay", "%s: the file shrank while being replayed: record %u (endpoint 0x%02x, packet %u) is no "
              "longer readable; the stream ends there, as if the device went idle", rp.path, p->record, s->ep, s->pos);
    s->shrunk = 1;
}

/* Fills the stream's first queued transfer with the packets due by now; 1 when it completed it
 * (or the device left), 0 when it is waiting for packets or has nothing queued. */
static int stream_fill(struct libusb_device *d, struct rp_stream *s, uint64_t now, uint64_t *wake)
{
    if (s->q.head && s->active && !d->gone) {
        struct rp_xfer *x = s->q.head;
        struct libusb_transfer *t = XPUB(x);
        while (x->filled < t->num_iso_packets) {
            if (s->pos >= s->n) {
                if (!rp.loop || s->n == 0) {
                    if (!s->ended) { s->ended = 1; LOG_I("replay", "%s: end of capture on 0x%02x after %llu packets",
                                                          rp.path, s->ep, (unsigned long long)s->st_packets);
                                     rp_write_stats(); }
                    return 0;
                }
                s->pos = 0;
                s->st_loops++;
                s->cap_base_us = s->pkt[0].ts_us;
                s->wall_base_ns = s->last_due_ns + 1000000; /* 1 ms between the end and the restart */
            }
            const struct rp_pkt *p = &s->pkt[s->pos];
            uint64_t due = due_ns(s, p);
            if (due > now) { if (due < *wake) *wake = due; return 0; }
            if (due > s->last_due_ns) s->last_due_ns = due;
            if (put_packet(s, x, p)) { capture_shrank(s, p); continue; }
            s->pos++;
            if ((p->urb_status == -ENODEV || p->urb_status == -ESHUTDOWN) &&
                (s->pos >= s->n || s->pkt[s->pos].record != p->record)) {
                /* the last packet of the completion showing the departure (the index keeps nothing
                 * after it until a return): what made it, then gone */
                complete(x, LIBUSB_TRANSFER_NO_DEVICE);
                rp_device_gone(d);
                rp_hp_left(p, now);
                return 1;
            }
        }
        complete(x, x->worst ? rp_ms_errno_to_status(x->worst) : LIBUSB_TRANSFER_COMPLETED);
        return 1;
    }
    return 0;
}

static void check_timeouts(struct rp_queue *q, uint64_t now, uint64_t *wake)
{
    struct rp_xfer *x = q->head;
    while (x) {
        struct rp_xfer *nx = x->next;
        if (x->deadline_ns && x->deadline_ns <= now) complete(x, LIBUSB_TRANSFER_TIMED_OUT);
        else if (x->deadline_ns && x->deadline_ns < *wake) *wake = x->deadline_ns;
        x = nx;
    }
}

static void progress(uint64_t now, uint64_t *wake)
{
    rp_hp_tick(now, wake);
    for (int i = 0; i < rp.n_devs; i++) {
        /* a device's streams take turns, one transfer each: they move through the capture side by
         * side (the order of the recording, where their completions alternate), so the shared ring
         * reads the file once for all of them */
        pre_fetch(&rp.devs[i], now);
        for (int moved = 1; moved;) {
            moved = 0;
            for (int k = 0; k < rp.devs[i].n_streams; k++) moved |= stream_fill(&rp.devs[i], &rp.devs[i].streams[k], now, wake);
        }
        for (int k = 0; k < rp.devs[i].n_streams; k++) {
            rp.devs[i].streams[k].pre_n = 0; /* the plan lives for this pass */
            check_timeouts(&rp.devs[i].streams[k].q, now, wake);
        }
    }
    check_timeouts(&rp.waiting, now, wake);
}

/* ---- libusb API ---- */

struct libusb_transfer *libusb_alloc_transfer(int iso_packets)
{
    if (iso_packets < 0) return NULL;
    size_t n = sizeof(struct rp_xfer) + sizeof(struct libusb_transfer) +
               (size_t)iso_packets * sizeof(struct libusb_iso_packet_descriptor);
    struct rp_xfer *x = calloc(1, n);
    if (!x) return NULL;
    XPUB(x)->num_iso_packets = iso_packets;
    return XPUB(x);
}

void libusb_free_transfer(struct libusb_transfer *t)
{
    if (!t) return;
    struct rp_xfer *x = XPRIV(t);
    pthread_mutex_lock(&rp.lock);
    if (x->state != X_IDLE) {
        LOG_W("replay", "libusb_free_transfer of a transfer still in flight (endpoint 0x%02x)", t->endpoint);
        q_remove(x);
    }
    pthread_mutex_unlock(&rp.lock);
    if (t->flags & LIBUSB_TRANSFER_FREE_BUFFER) free(t->buffer);
    free(x);
}

int libusb_submit_transfer(struct libusb_transfer *t)
{
    struct rp_xfer *x = XPRIV(t);
    struct libusb_device_handle *h = t->dev_handle;
    if (!h || !h->used) return LIBUSB_ERROR_INVALID_PARAM;
    pthread_mutex_lock(&rp.lock);
    struct libusb_device *d = h->dev;
    int r = 0;
    if (x->state != X_IDLE) { r = LIBUSB_ERROR_BUSY; goto out; }
    if (d->gone || rp_hp_stale(h)) { r = LIBUSB_ERROR_NO_DEVICE; goto out; }
    x->dev = d;
    x->filled = 0;
    x->fill_off = 0;
    x->worst = 0;
    x->state = X_SUBMITTED;
    x->deadline_ns = t->timeout ? avb_now_ns() + (uint64_t)t->timeout * 1000000u : 0;
    t->actual_length = 0;
    if (t->type == LIBUSB_TRANSFER_TYPE_ISOCHRONOUS) {
        if (t->num_iso_packets < 1 || t->length < 0) { x->state = X_IDLE; r = LIBUSB_ERROR_INVALID_PARAM; goto out; }
        struct rp_stream *s = stream_of(d, t->endpoint);
        if ((t->endpoint & 0x80) && (r = rp_hp_submit_fault(d)) != 0) { x->state = X_IDLE; goto out; }
        if (!(t->endpoint & 0x80)) { /* iso OUT: the device takes everything */
            for (int i = 0; i < t->num_iso_packets; i++) {
                t->iso_packet_desc[i].actual_length = t->iso_packet_desc[i].length;
                t->iso_packet_desc[i].status = LIBUSB_TRANSFER_COMPLETED;
            }
            x->filled = t->num_iso_packets;
            complete(x, LIBUSB_TRANSFER_COMPLETED);
        } else q_push(s ? &s->q : &rp.waiting, x);
    } else if (t->type == LIBUSB_TRANSFER_TYPE_CONTROL) {
        if (t->length < 8 || t->length < 8 + (int)avb_le16(t->buffer + 6)) {
            x->state = X_IDLE; r = LIBUSB_ERROR_INVALID_PARAM; goto out;
        }
        int n = rp_answer_control(d, t->buffer, t->buffer + 8);
        if (n >= 0) { t->actual_length = n; complete(x, LIBUSB_TRANSFER_COMPLETED); }
        else complete(x, n == LIBUSB_ERROR_PIPE ? LIBUSB_TRANSFER_STALL
                         : n == LIBUSB_ERROR_NO_DEVICE ? LIBUSB_TRANSFER_NO_DEVICE : LIBUSB_TRANSFER_ERROR);
    } else { /* bulk, interrupt */
        int done = 0, n = rp_answer_bulk(d, t->endpoint, t->buffer, t->length, &done);
        if (n == LIBUSB_ERROR_TIMEOUT) q_push(&rp.waiting, x);
        else {
            t->actual_length = done;
            complete(x, n == 0 ? LIBUSB_TRANSFER_COMPLETED : n == LIBUSB_ERROR_PIPE ? LIBUSB_TRANSFER_STALL
                        : n == LIBUSB_ERROR_NO_DEVICE ? LIBUSB_TRANSFER_NO_DEVICE : LIBUSB_TRANSFER_ERROR);
        }
    }
    pthread_cond_broadcast(&rp.cond);
out:
    pthread_mutex_unlock(&rp.lock);
    return r;
}

int libusb_cancel_transfer(struct libusb_transfer *t)
{
    struct rp_xfer *x = XPRIV(t);
    pthread_mutex_lock(&rp.lock);
    int r = LIBUSB_ERROR_NOT_FOUND;
    if (x->state == X_SUBMITTED) {
        complete(x, LIBUSB_TRANSFER_CANCELLED);
        r = 0;
        pthread_cond_broadcast(&rp.cond);
    }
    pthread_mutex_unlock(&rp.lock);
    return r;
}

/* Runs the callbacks of the transfers done when called (not of those completed meanwhile). */
static void run_done(void)
{
    int n = rp.done.n;
    struct rp_xfer *x;
    while (n-- > 0 && (x = q_pop(&rp.done))) {
        struct libusb_transfer *t = XPUB(x);
        x->state = X_IDLE;
        rp.st.callbacks++;
        uint8_t flags = t->flags; /* read before: the callback may free the transfer itself */
        pthread_mutex_unlock(&rp.lock);
        if (t->callback) t->callback(t);
        if (flags & LIBUSB_TRANSFER_FREE_TRANSFER) libusb_free_transfer(t);
        pthread_mutex_lock(&rp.lock);
    }
}

static uint64_t tv_ns(const struct timeval *tv)
{
    if (!tv) return 60ull * 1000000000ull; /* libusb_handle_events' own 60 s */
    if (tv->tv_sec < 0 || tv->tv_usec < 0) return 0;
    return (uint64_t)tv->tv_sec * 1000000000ull + (uint64_t)tv->tv_usec * 1000ull;
}

int libusb_handle_events_timeout_completed(libusb_context *ctx, struct timeval *tv, int *completed)
{
    (void)ctx;
    uint64_t now = avb_now_ns(), end = now + tv_ns(tv);
    pthread_mutex_lock(&rp.lock);
    if (!rp.loaded) { pthread_mutex_unlock(&rp.lock); return LIBUSB_ERROR_INVALID_PARAM; }
    for (;;) {
        if (completed && *completed) break;
        uint64_t wake = UINT64_MAX;
        progress(now, &wake);
        if (rp.done.head) { run_done(); break; }
        if (rp.interrupt) { rp.interrupt = 0; break; }
        if (now >= end) break;
        uint64_t until = wake < end ? wake : end;
        struct timespec ts = { (time_t)(until / 1000000000ull), (long)(until % 1000000000ull) };
        pthread_cond_timedwait(&rp.cond, &rp.lock, &ts);
        now = avb_now_ns();
    }
    drain_signal();
    if (rp.done.head) rp_signal(); /* callbacks left for the next call: the fd stays readable */
    pthread_mutex_unlock(&rp.lock);
    return 0;
}

int libusb_handle_events_timeout(libusb_context *ctx, struct timeval *tv)
{
    return libusb_handle_events_timeout_completed(ctx, tv, NULL);
}

int libusb_handle_events(libusb_context *ctx) { return libusb_handle_events_timeout_completed(ctx, NULL, NULL); }

int libusb_handle_events_completed(libusb_context *ctx, int *completed)
{
    return libusb_handle_events_timeout_completed(ctx, NULL, completed);
}

int libusb_handle_events_locked(libusb_context *ctx, struct timeval *tv)
{
    return libusb_handle_events_timeout_completed(ctx, tv, NULL);
}

void libusb_interrupt_event_handler(libusb_context *ctx)
{
    (void)ctx;
    pthread_mutex_lock(&rp.lock);
    rp.interrupt = 1;
    pthread_cond_broadcast(&rp.cond);
    pthread_mutex_unlock(&rp.lock);
}

int libusb_get_next_timeout(libusb_context *ctx, struct timeval *tv)
{
    (void)ctx;
    pthread_mutex_lock(&rp.lock);
    uint64_t now = avb_now_ns(), wake = UINT64_MAX;
    int r = 0;
    if (rp.loaded) {
        progress(now, &wake);
        if (rp.done.head) wake = now;
    }
    if (wake != UINT64_MAX) {
        uint64_t d = wake > now ? wake - now : 0;
        tv->tv_sec = (time_t)(d / 1000000000ull);
        tv->tv_usec = (suseconds_t)(d % 1000000000ull / 1000u);
        r = 1;
    }
    pthread_mutex_unlock(&rp.lock);
    return r;
}

void rp_xfer_reset(void)
{
    rp.done = (struct rp_queue){ 0 };
    rp.waiting = (struct rp_queue){ 0 };
    rp.interrupt = 0;
}

/* ---- stats ---- */

static int put(char *b, int n, int cap, const char *k, unsigned long long v)
{
    int m = snprintf(b + n, (size_t)(cap - n), "%s %llu\n", k, v);
    return m > 0 && n + m < cap ? n + m : n;
}

void rp_write_stats(void)
{
    if (!rp.stats_path[0]) return;
    char b[2048], k[32];
    int n = snprintf(b, sizeof b, "capture %s\n", rp.path), ended = 0;
    for (int ep = 0x81; ep <= 0x8f; ep++) {
        unsigned long long pk = 0, by = 0, fr = 0, lo = 0, en = 0, any = 0;
        for (int i = 0; i < rp.n_devs; i++) {
            struct rp_stream *s = stream_of(&rp.devs[i], (uint8_t)ep);
            if (!s) continue;
            any = 1; pk += s->st_packets; by += s->st_bytes; fr += s->st_frames; lo += s->st_loops;
            en |= (unsigned)s->ended;
        }
        if (!any) continue;
        ended |= (int)en;
        snprintf(k, sizeof k, "ep%02x_packets", ep); n = put(b, n, sizeof b, k, pk);
        snprintf(k, sizeof k, "ep%02x_bytes", ep); n = put(b, n, sizeof b, k, by);
        snprintf(k, sizeof k, "ep%02x_frames", ep); n = put(b, n, sizeof b, k, fr);
        snprintf(k, sizeof k, "ep%02x_loops", ep); n = put(b, n, sizeof b, k, lo);
        snprintf(k, sizeof k, "ep%02x_ended", ep); n = put(b, n, sizeof b, k, en);
    }
    int gone = 0;
    for (int i = 0; i < rp.n_devs; i++) gone |= rp.devs[i].gone;
    n = put(b, n, sizeof b, "end_of_capture", (unsigned)ended);
    n = put(b, n, sizeof b, "device_gone", (unsigned)gone);
    n = put(b, n, sizeof b, "gm_matched", rp.st.gm_matched);
    n = put(b, n, sizeof b, "gm_unmatched", rp.st.gm_unmatched);
    n = put(b, n, sizeof b, "ctl_matched", rp.st.ctl_matched);
    n = put(b, n, sizeof b, "ctl_default", rp.st.ctl_default);
    n = put(b, n, sizeof b, "ctl_unmatched", rp.st.ctl_unmatched);
    n = put(b, n, sizeof b, "transfers", rp.st.transfers);
    n = put(b, n, sizeof b, "callbacks", rp.st.callbacks);
    n = put(b, n, sizeof b, "cancelled", rp.st.cancelled);
    n = put(b, n, sizeof b, "stalls", rp.st.stalls);
    n = put(b, n, sizeof b, "no_device", rp.st.no_device);
    n = put(b, n, sizeof b, "timeouts", rp.st.timeouts);
    n = rp_hp_write_stats(b, n, sizeof b);
    int fd = open(rp.stats_path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) { LOG_E("replay", "cannot write stats file %s (AVATARBOX_REPLAY_STATS): %s", rp.stats_path, strerror(errno)); return; }
    if (write(fd, b, (size_t)n) != n) LOG_E("replay", "short write to stats file %s", rp.stats_path);
    close(fd);
}

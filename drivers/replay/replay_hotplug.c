/* SPDX-License-Identifier: Apache-2.0 */
/* replay_hotplug.c — devices that leave and come back (docs/replay.md, "Hot-plug"; the records:
 * docs/capture-format.md, "Hot-plug events").
 *
 * Index: every hot-plug record (cap_hotplug_kind) is kept in a fixed table (RP_HP_MAX events) with
 * its record number and timestamp; a stream keeps the packets after a "returned" record (the
 * index stops a stream at its device's departure only until the device is recorded back).
 * Replay: when a stream reaches the completion that shows the departure (rp_device_gone), each
 * device that left gets its return scheduled at now + (returned ts - left ts) / SPEED from its own
 * next "returned" record, or never without one (the device is gone for good). Until then it is
 * unlisted, opens fail with LIBUSB_ERROR_NO_DEVICE and transfers complete NO_DEVICE (replay_xfer.c).
 * At the return (checked by rp_hp_tick on every listing, open and event-loop pass) it is listed
 * again as a fresh device: claims and alternate settings cleared, handles opened before the
 * departure stay dead (a generation per device, one per handle), and its streams continue at the
 * first packet recorded after the "returned" record, delivered once a new open starts them.
 * AVATARBOX_REPLAY_REOPEN=busy:N,nomem:N,submit:N (read at libusb_init) makes the reopen after
 * every return of a camera fail the way a real one can: its first N interface claims
 * LIBUSB_ERROR_BUSY (a previous process still holds it), then its first N iso submits
 * LIBUSB_ERROR_NO_MEM (the usbfs memory limit), then N more LIBUSB_ERROR_IO.
 * All state is static (no allocation); called with rp.lock held. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "replay/replay.h"
#include "core/log.h"

struct hp_event {
    int64_t ts_us;
    uint32_t record;
    uint16_t bus;
    uint8_t addr, kind;
};

static struct hp_event ev[RP_HP_MAX];
static unsigned n_ev, n_dropped;
static uint64_t ret_due_ns[RP_MAX_DEVS];   /* 0 = not scheduled, UINT64_MAX = never */
static uint32_t ret_record[RP_MAX_DEVS];   /* the "returned" record the device comes back with */
static uint32_t dev_gen[RP_MAX_DEVS];
static uint32_t h_gen[RP_MAX_HANDLES];
static uint64_t n_left, n_returned;
/* AVATARBOX_REPLAY_REOPEN faults, armed again at every return of a camera */
static unsigned cfg_busy, cfg_nomem, cfg_io, left_busy, left_nomem, left_io;

int rp_hp_parse_env(void)
{
    cfg_busy = cfg_nomem = cfg_io = left_busy = left_nomem = left_io = 0;
    const char *e = getenv("AVATARBOX_REPLAY_REOPEN");
    if (!e || !*e) return 0;
    char buf[128];
    snprintf(buf, sizeof buf, "%s", e);
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        char *c = strchr(t, ':'), *end = NULL;
        unsigned long n = c ? strtoul(c + 1, &end, 10) : 0;
        if (c) *c = 0;
        unsigned *dst = !strcmp(t, "busy") ? &cfg_busy : !strcmp(t, "nomem") ? &cfg_nomem : !strcmp(t, "submit") ? &cfg_io : NULL;
        if (!dst || !c || end == c + 1 || *end || n > 1000) {
            LOG_E("replay", "AVATARBOX_REPLAY_REOPEN=%s: want busy:N,nomem:N,submit:N (N 0..1000), e.g. busy:2,nomem:1", e);
            return -EINVAL;
        }
        *dst = (unsigned)n;
    }
    return 0;
}

int rp_hp_claim_fault(const struct libusb_device *d)
{
    if (d->kind != RP_KIND_CAMERA || !left_busy) return 0;
    left_busy--;
    LOG_D("replay", "%s: claim of bus %u addr %u: LIBUSB_ERROR_BUSY (AVATARBOX_REPLAY_REOPEN)", rp.path, d->bus, d->addr);
    return LIBUSB_ERROR_BUSY;
}

int rp_hp_submit_fault(const struct libusb_device *d)
{
    if (d->kind != RP_KIND_CAMERA) return 0;
    if (left_nomem) { left_nomem--; return LIBUSB_ERROR_NO_MEM; }
    if (left_io) { left_io--; return LIBUSB_ERROR_IO; }
    return 0;
}

void rp_hp_reset(void)
{
    n_ev = n_dropped = 0;
    memset(ret_due_ns, 0, sizeof ret_due_ns);
    memset(ret_record, 0, sizeof ret_record);
    memset(dev_gen, 0, sizeof dev_gen);
    memset(h_gen, 0, sizeof h_gen);
    n_left = n_returned = 0;
}

int rp_hp_index(const struct usb_event *e, int64_t ts_us, uint32_t record)
{
    int k = cap_hotplug_kind(e);
    if (!k) return 0;
    if (n_ev >= RP_HP_MAX) {
        if (!n_dropped++)
            LOG_W("replay", "%s: record %u: more than %d hot-plug records; the later ones are ignored", rp.path, record, RP_HP_MAX);
        return k;
    }
    ev[n_ev++] = (struct hp_event){ ts_us, record, e->busnum, e->devnum, (uint8_t)k };
    return k;
}

/* The first event of kind k of device d recorded after record r, or NULL. */
static const struct hp_event *next_event(const struct libusb_device *d, int k, uint32_t r)
{
    for (unsigned i = 0; i < n_ev; i++)
        if (ev[i].kind == k && ev[i].record > r && ev[i].bus == d->bus && ev[i].addr == d->addr) return &ev[i];
    return NULL;
}

static uint64_t scaled_ns(int64_t dt_us)
{
    if (rp.speed_q16 == 0 || dt_us <= 0) return 0;
    return (uint64_t)((((unsigned __int128)dt_us * 1000u) << 16) / rp.speed_q16);
}

void rp_hp_left(const struct rp_pkt *p, uint64_t now)
{
    for (int i = 0; i < rp.n_devs; i++) {
        struct libusb_device *d = &rp.devs[i];
        if (!d->gone || ret_due_ns[d->idx] || d->kind == RP_KIND_HUB) continue;
        n_left++;
        const struct hp_event *left = next_event(d, CAP_HOTPLUG_LEFT, p->record);
        const struct hp_event *back = next_event(d, CAP_HOTPLUG_RETURNED, left ? left->record : p->record);
        if (!back) {
            ret_due_ns[d->idx] = UINT64_MAX;
            LOG_I("replay", "%s: device bus %u addr %u: no return recorded after record %u: gone for good", rp.path,
                  d->bus, d->addr, p->record);
            continue;
        }
        int64_t from = left ? left->ts_us : p->ts_us;
        ret_due_ns[d->idx] = now + scaled_ns(back->ts_us - from);
        if (!ret_due_ns[d->idx]) ret_due_ns[d->idx] = 1;
        ret_record[d->idx] = back->record;
        LOG_D("replay", "%s: device bus %u addr %u comes back in %.3f s (record %u)", rp.path, d->bus, d->addr,
              (double)(ret_due_ns[d->idx] - now) / 1e9, back->record);
    }
}

static void come_back(struct libusb_device *d)
{
    d->gone = 0;
    ret_due_ns[d->idx] = 0;
    dev_gen[d->idx]++;
    d->claimed = 0;
    memset(d->alt, 0, sizeof d->alt);
    d->reply_state = 0;
    d->bulk_n = d->bulk_head = 0;
    for (int k = 0; k < d->n_streams; k++) { /* on at the first packet recorded after the return */
        struct rp_stream *s = &d->streams[k];
        while (s->pos < s->n && s->pkt[s->pos].record < ret_record[d->idx]) s->pos++;
        s->active = 0;
        s->ended = 0;
    }
    if (d->parent && d->parent->gone) d->parent->gone = 0; /* its Kinect hub is back with it */
    if (d->kind == RP_KIND_CAMERA) { left_busy = cfg_busy; left_nomem = cfg_nomem; left_io = cfg_io; }
    n_returned++;
    LOG_I("replay", "%s: device bus %u addr %u returned (as recorded, record %u)", rp.path, d->bus, d->addr, ret_record[d->idx]);
}

void rp_hp_tick(uint64_t now, uint64_t *wake)
{
    int any = 0;
    for (int i = 0; i < rp.n_devs; i++) {
        struct libusb_device *d = &rp.devs[i];
        uint64_t due = ret_due_ns[d->idx];
        if (!d->gone || !due || due == UINT64_MAX) continue;
        if (due <= now) { come_back(d); any = 1; }
        else if (wake && due < *wake) *wake = due;
    }
    if (any) pthread_cond_broadcast(&rp.cond);
}

void rp_hp_opened(const struct libusb_device_handle *h)
{
    h_gen[h - rp.handles] = dev_gen[h->dev->idx];
}

int rp_hp_stale(const struct libusb_device_handle *h)
{
    return h_gen[h - rp.handles] != dev_gen[h->dev->idx];
}

int rp_hp_write_stats(char *b, int n, int cap)
{
    int m = snprintf(b + n, (size_t)(cap - n), "hotplug_left %llu\nhotplug_returned %llu\n", (unsigned long long)n_left,
                     (unsigned long long)n_returned);
    return m > 0 && n + m < cap ? n + m : n;
}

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
 * All state is static (no allocation); called with rp.lock held. */
#include <errno.h>
#include <stdio.h>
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

/* SPDX-License-Identifier: Apache-2.0 */
/* replay_index.c — reads the capture once into the replay model (see replay.h). */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include "replay/replay.h"
#include "core/log.h"

#define PENDING_MAX 256 /* control URBs in flight at once in a capture (one per device is normal) */

struct pending { uint64_t urb_id; int dev, ctl, gm, used; };
static struct pending pend[PENDING_MAX];

/* Control and bulk data are copied out of the capture into the index (a few kB: descriptors, camera
 * commands and replies), so only iso payloads are read from the file while replaying (through
 * the stream's read window). They go to chunks that never move (the exchanges point into them),
 * freed with the index. */
#define KEEP_CHUNK_BYTES (16u << 10)
struct keep_chunk { struct keep_chunk *next; size_t used, cap; uint8_t data[]; };
static struct keep_chunk *keep_head;
static int ix_nomem; /* an allocation of the index failed: the load fails once the pass ends */

static const uint8_t *keep(const uint8_t *data, uint32_t n)
{
    if (!data || !n) return NULL;
    if (!keep_head || keep_head->cap - keep_head->used < n) {
        size_t cap = n > KEEP_CHUNK_BYTES ? n : KEEP_CHUNK_BYTES;
        struct keep_chunk *k = malloc(sizeof *k + cap);
        if (!k) { ix_nomem = 1; return NULL; }
        *k = (struct keep_chunk){ keep_head, 0, cap };
        keep_head = k;
    }
    uint8_t *p = keep_head->data + keep_head->used;
    memcpy(p, data, n);
    keep_head->used += n;
    return p;
}

static void keep_free(void)
{
    while (keep_head) { struct keep_chunk *k = keep_head; keep_head = k->next; free(k); }
}

/* Room for need entries of size bytes in *arr (capacity *cap, doubled as it fills: large arrays
 * grow by remapping, their untouched tail is never resident). 0, or -ENOMEM (flagged). */
static int grow(void **arr, uint32_t *cap, uint64_t need, size_t size)
{
    if (need <= *cap) return 0;
    uint64_t c = *cap ? *cap : 64;
    while (c < need) c *= 2;
    void *p = c <= UINT32_MAX ? realloc(*arr, (size_t)c * size) : NULL;
    if (!p) { ix_nomem = 1; return -ENOMEM; }
    *arr = p;
    *cap = (uint32_t)c;
    return 0;
}

/* The packet arrays (megabytes: 16 entries per recorded completion) are mappings of their own,
 * grown by remapping in steps of 2 MiB and marked for transparent huge pages: a fresh 4 KiB page
 * costs a page fault when the index first writes it, and those faults were a fifth of the index's
 * CPU on the default capture. The last step is trimmed to the entries (pages of 4 KiB). */
#define PKT_STEP_BYTES ((size_t)2 << 20)
static size_t pkt_bytes(uint32_t cap) { return ((size_t)cap * sizeof(struct rp_pkt) + 4095) & ~(size_t)4095; }

static int grow_pkts(struct rp_stream *s, uint64_t need)
{
    if (need <= s->ix_cap) return 0;
    size_t old = s->pkt ? pkt_bytes(s->ix_cap) : 0;
    uint64_t want = need * sizeof(struct rp_pkt), bytes = old ? (uint64_t)old * 2 : PKT_STEP_BYTES;
    while (bytes < want) bytes *= 2;
    bytes = (bytes + PKT_STEP_BYTES - 1) & ~(uint64_t)(PKT_STEP_BYTES - 1);
    void *p = bytes / sizeof(struct rp_pkt) > UINT32_MAX ? MAP_FAILED
              : old ? mremap(s->pkt, old, (size_t)bytes, MREMAP_MAYMOVE)
                    : mmap(NULL, (size_t)bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) { ix_nomem = 1; return -ENOMEM; }
    (void)madvise(p, (size_t)bytes, MADV_HUGEPAGE); /* a hint: without it, 4 KiB pages */
    s->pkt = p;
    s->ix_cap = (uint32_t)(bytes / sizeof(struct rp_pkt));
    return 0;
}

static void trim_pkts(struct rp_stream *s)
{
    if (!s->pkt) return;
    size_t old = pkt_bytes(s->ix_cap), keep_b = pkt_bytes(s->n);
    if (!s->n) { munmap(s->pkt, old); s->pkt = NULL; s->ix_cap = 0; return; }
    if (keep_b < old && munmap((uint8_t *)s->pkt + keep_b, old - keep_b) == 0)
        s->ix_cap = (uint32_t)(keep_b / sizeof(struct rp_pkt));
}

static void free_pkts(struct rp_stream *s)
{
    if (s->pkt) munmap(s->pkt, pkt_bytes(s->ix_cap));
    s->pkt = NULL;
    s->ix_cap = 0;
}

/* The array trimmed to its n entries (NULL when empty), after the pass. */
static void *trim(void *arr, uint32_t n, size_t size)
{
    if (!n) { free(arr); return NULL; }
    void *p = realloc(arr, (size_t)n * size);
    return p ? p : arr;
}

/* usbmon's s64 seconds and s32 microseconds as one count of microseconds, the seconds saturated
 * at +-2^52 us (142 years: a crafted timestamp never overflows, here or in the bridging offsets). */
static int64_t ts_us(const struct usb_event *ev)
{
    const int64_t lim = (1ll << 52) / 1000000;
    int64_t sec = ev->ts_sec > lim ? lim : ev->ts_sec < -lim ? -lim : ev->ts_sec;
    return sec * 1000000 + ev->ts_usec;
}

static int is_gone_status(int32_t s) { return s == -ENODEV || s == -ESHUTDOWN; }

static struct libusb_device *find_dev(uint16_t bus, uint8_t addr)
{
    for (int i = 0; i < rp.n_devs; i++)
        if (rp.devs[i].bus == bus && rp.devs[i].addr == addr) return &rp.devs[i];
    return NULL;
}

static struct libusb_device *add_dev(uint16_t bus, uint8_t addr)
{
    struct libusb_device *d = find_dev(bus, addr);
    if (d) return d;
    if (rp.n_devs >= RP_MAX_DEVS - 8) return NULL; /* room for synthesised hubs and motors */
    d = &rp.devs[rp.n_devs];
    memset(d, 0, sizeof *d);
    d->idx = rp.n_devs++; /* in capture order while indexing, sorted by bus and address after */
    d->bus = bus;
    d->addr = addr;
    return d;
}

static struct rp_stream *find_stream(struct libusb_device *d, uint8_t ep, int add)
{
    for (int i = 0; i < d->n_streams; i++)
        if (d->streams[i].ep == ep) return &d->streams[i];
    if (!add || d->n_streams >= RP_MAX_STREAMS) return NULL;
    struct rp_stream *s = &d->streams[d->n_streams++];
    memset(s, 0, sizeof *s);
    s->ep = ep;
    return s;
}

static int is_gm_out(const struct usb_event *ev)
{
    return ev->setup[0] == KIN_CMD_RT_OUT && ev->setup[1] == KIN_CMD_REQ && ev->data &&
           ev->data_len >= KIN_CMD_HDR_BYTES && ev->data[0] == KIN_CMD_MAGIC0 && ev->data[1] == KIN_CMD_MAGIC1;
}

static void parse_string(struct libusb_device *d, uint8_t idx, const uint8_t *p, uint32_t n)
{
    if (n < 2 || p[1] != LIBUSB_DT_STRING) return;
    if (p[0] < n) n = p[0];
    if (idx == 0 || idx >= RP_MAX_STRINGS) return;
    uint32_t o = 0;
    for (uint32_t i = 2; i + 1 < n && o + 1 < RP_MAX_STRLEN; i += 2) {
        uint16_t c = avb_le16(p + i);
        d->str[idx][o++] = c < 0x80 ? (char)c : '?'; /* libusb's ascii conversion also uses '?' */
    }
    d->str[idx][o] = 0;
}

static void parse_descriptor(struct libusb_device *d, const struct rp_ctl *c)
{
    uint8_t type = (uint8_t)(avb_le16(c->setup + 2) >> 8), idx = c->setup[2];
    if (c->status != 0 || !c->in) return;
    if (type == LIBUSB_DT_DEVICE && c->in_len >= LIBUSB_DT_DEVICE_SIZE) {
        const uint8_t *p = c->in;
        struct libusb_device_descriptor *dd = &d->desc;
        dd->bLength = p[0]; dd->bDescriptorType = p[1]; dd->bcdUSB = avb_le16(p + 2);
        dd->bDeviceClass = p[4]; dd->bDeviceSubClass = p[5]; dd->bDeviceProtocol = p[6];
        dd->bMaxPacketSize0 = p[7]; dd->idVendor = avb_le16(p + 8); dd->idProduct = avb_le16(p + 10);
        dd->bcdDevice = avb_le16(p + 12); dd->iManufacturer = p[14]; dd->iProduct = p[15];
        dd->iSerialNumber = p[16]; dd->bNumConfigurations = p[17];
        d->have_desc = 1;
    } else if (type == LIBUSB_DT_CONFIG && c->in_len >= LIBUSB_DT_CONFIG_SIZE) {
        uint16_t total = avb_le16(c->in + 2);
        if (c->in_len >= total && total <= RP_MAX_CONFIG && total >= d->raw_config_len) {
            memcpy(d->raw_config, c->in, total);
            d->raw_config_len = total;
        }
    } else if (type == LIBUSB_DT_STRING) {
        parse_string(d, idx, c->in, c->in_len);
    }
}

static void on_control(struct libusb_device *d, const struct usb_event *ev)
{
    if (ev->type == 'S') {
        if (grow((void **)&d->ctl, &d->ix_ctl_cap, (uint64_t)d->n_ctl + 1, sizeof *d->ctl) < 0 ||
            (is_gm_out(ev) && grow((void **)&d->gm, &d->ix_gm_cap, (uint64_t)d->n_gm + 1, sizeof *d->gm) < 0)) return;
        struct rp_ctl *c = &d->ctl[d->n_ctl++];
        memset(c, 0, sizeof *c); /* grown arrays are not zeroed */
        memcpy(c->setup, ev->setup, 8);
        c->xfer_type = USB_XFER_CONTROL;
        c->status = 1;
        if (!(ev->setup[0] & 0x80) && ev->data) { c->out = keep(ev->data, ev->data_len); c->out_len = c->out ? ev->data_len : 0; }
        int gmi = -1;
        if (is_gm_out(ev) && c->out) {
            struct rp_gm *g = &d->gm[gmi = (int)d->n_gm++];
            memset(g, 0, sizeof *g);
            g->cmd = avb_le16(c->out + KIN_CMD_OFF_CMD);
            g->tag = avb_le16(c->out + KIN_CMD_OFF_TAG);
            g->payload = c->out + KIN_CMD_HDR_BYTES;
            g->plen = (uint16_t)(ev->data_len - KIN_CMD_HDR_BYTES);
            g->out_status = g->in_status = 1;
            c->is_gm = 1;
        }
        int slot = -1;
        for (int i = 0; i < PENDING_MAX && slot < 0; i++) if (!pend[i].used) slot = i;
        if (slot < 0) { LOG_W("replay", "%s: more than %d control URBs in flight, record %zu dropped",
                              rp.path, PENDING_MAX, cap_pcap_record_index(rp.cap)); return; }
        pend[slot] = (struct pending){ ev->urb_id, d->idx, (int)(c - d->ctl), gmi, 1 };
        return;
    }
    if (is_gone_status(ev->status)) d->gone_recorded = 1;
    int slot = -1;
    for (int i = 0; i < PENDING_MAX; i++)
        if (pend[i].used && pend[i].urb_id == ev->urb_id && pend[i].dev == d->idx) slot = i;
    if (slot < 0) return; /* completion of a submit before the capture started */
    struct pending p = pend[slot];
    pend[slot].used = 0;
    struct rp_ctl *c = &d->ctl[p.ctl];
    c->status = ev->status;
    if ((c->setup[0] & 0x80) && ev->data) { c->in = keep(ev->data, ev->data_len); c->in_len = c->in ? ev->data_len : 0; }
    if (p.gm >= 0) { d->gm[p.gm].out_status = ev->status; return; }
    if (c->setup[0] == KIN_CMD_RT_IN && c->setup[1] == KIN_CMD_REQ) { /* a GM reply read */
        c->is_gm = 1;
        if (ev->status == 0 && c->in_len == 0) return; /* "not ready yet": the reader polls again */
        for (int i = (int)d->n_gm - 1; i >= 0; i--) {
            struct rp_gm *g = &d->gm[i];
            if (g->has_reply) break;
            if (ev->status != 0) { g->in_status = ev->status; g->has_reply = 1; break; }
            if (c->in_len >= KIN_CMD_HDR_BYTES && c->in[0] == KIN_RPL_MAGIC0 && c->in[1] == KIN_RPL_MAGIC1 &&
                avb_le16(c->in + KIN_CMD_OFF_CMD) == g->cmd && avb_le16(c->in + KIN_CMD_OFF_TAG) == g->tag) {
                g->reply = c->in;
                g->rlen = (uint16_t)(c->in_len > RP_REPLY_MAX ? RP_REPLY_MAX : c->in_len);
                g->in_status = 0;
                g->has_reply = 1;
                break;
            }
        }
        return;
    }
    if (c->setup[0] == 0x80 && c->setup[1] == LIBUSB_REQUEST_GET_DESCRIPTOR) parse_descriptor(d, c);
}

static void on_bulk(struct libusb_device *d, const struct usb_event *ev)
{
    if (ev->type == 'S' || !(ev->endpoint & 0x80)) {
        if (is_gone_status(ev->status)) d->gone_recorded = 1;
        return;
    }
    if (grow((void **)&d->ctl, &d->ix_ctl_cap, (uint64_t)d->n_ctl + 1, sizeof *d->ctl) < 0) return;
    if (is_gone_status(ev->status)) d->gone_recorded = 1;
    struct rp_ctl *c = &d->ctl[d->n_ctl++];
    memset(c, 0, sizeof *c);
    c->ep = ev->endpoint;
    c->xfer_type = ev->xfer_type;
    c->in = keep(ev->data, ev->data_len);
    c->in_len = c->in ? ev->data_len : 0;
    c->status = ev->status;
}

/* The replay time of a completion of stream s recorded at raw_us: a step of the recording host's
 * clock (forward more than RP_TS_JUMP_US or back more than RP_TS_BACK_US from the previous
 * completion of the same endpoint) is bridged with the endpoint's last regular interval, so the
 * stream neither stalls for the size of the step nor bursts through it. Warned once per step,
 * with the record and its offset. */
static int64_t bridge(struct rp_stream *s, int64_t raw_us)
{
    int64_t t = raw_us + s->ix_off_us;
    if (!s->ix_step_us) { /* the stream's first completion */
        s->ix_last_us = t;
        s->ix_step_us = 2000; /* 16 microframes: a Kinect URB */
        return t;
    }
    int64_t dt = t - s->ix_last_us;
    if (dt > RP_TS_JUMP_US || dt < -RP_TS_BACK_US) {
        int64_t nt = s->ix_last_us + (s->ix_step_us > 100000 ? 100000 : s->ix_step_us);
        s->ix_off_us += nt - t;
        s->ix_jumps++;
        LOG_W("replay", "%s: record %zu at offset %zu: endpoint 0x%02x timestamp jumps by %+.6f s (a clock step "
              "while recording?): bridged with a %.3f ms interval", rp.path, cap_pcap_record_index(rp.cap),
              cap_pcap_record_offset(rp.cap), s->ep, (double)dt / 1e6, (double)(nt - s->ix_last_us) / 1e3);
        t = nt;
    } else if (dt > 0) {
        s->ix_step_us = dt;
    }
    if (t > s->ix_last_us) s->ix_last_us = t;
    return t;
}

static void on_iso(struct libusb_device *d, const struct usb_event *ev, uint8_t *gone_seen)
{
    if (ev->type == 'S' || !(ev->endpoint & 0x80)) return;
    if (ev->status == -ENOENT || ev->status == -ECONNRESET) return; /* unlinked by the host */
    struct rp_stream *s = find_stream(d, ev->endpoint, 1);
    if (!s) return;
    uint32_t n = ev->n_iso ? ev->n_iso : 1;
    if (grow_pkts(s, (uint64_t)s->n + n) < 0) return;
    int si = (int)(s - d->streams);
    if (gone_seen[si]) return;
    int gone = is_gone_status(ev->status);
    int64_t ts = bridge(s, ts_us(ev));
    uint32_t rec = (uint32_t)cap_pcap_record_index(rp.cap);
    for (uint32_t i = 0; i < ev->n_iso; i++) {
        struct rp_pkt *p = &s->pkt[s->n++];
        uint32_t off = ev->iso[i].offset, len = ev->iso[i].length;
        if (off > ev->data_len) len = 0; /* the payload is not read here: its offset is kept */
        else if (len > ev->data_len - off) len = ev->data_len - off; /* cut by snaplen */
        *p = (struct rp_pkt){ len ? cap_pcap_data_offset(rp.cap) + off : 0, ts, len, (int16_t)ev->iso[i].status,
                              (int16_t)ev->status, rec };
    }
    if (ev->n_iso == 0 && (gone || ev->status == -EPIPE))
        s->pkt[s->n++] = (struct rp_pkt){ 0, ts, 0, (int16_t)ev->status, (int16_t)ev->status, rec };
    if (gone) { gone_seen[si] = 1; d->gone_recorded = 1; }
}

/* One pass over the records: devices, streams and exchanges are added as they appear. */
static int scan(void)
{
    struct usb_event ev;
    uint8_t gone_seen[RP_MAX_DEVS][RP_MAX_STREAMS];
    memset(gone_seen, 0, sizeof gone_seen);
    memset(pend, 0, sizeof pend);
    cap_pcap_rewind(rp.cap);
    int r, warned = 0;
    while ((r = cap_pcap_next(rp.cap, &ev)) == 1) {
        if (ev.devnum == 0) continue; /* default address during enumeration */
        struct libusb_device *d = add_dev(ev.busnum, ev.devnum);
        if (!d) { /* beyond the table (warned once): that device's traffic is not replayed */
            if (!warned++)
                LOG_W("replay", "%s: record %zu: more than %d USB devices, bus %u address %u and later ones ignored",
                      rp.path, cap_pcap_record_index(rp.cap), RP_MAX_DEVS - 8, ev.busnum, ev.devnum);
            continue;
        }
        if (rp_hp_index(&ev, ts_us(&ev), (uint32_t)cap_pcap_record_index(rp.cap)) == CAP_HOTPLUG_RETURNED)
            memset(gone_seen[d->idx], 0, sizeof gone_seen[d->idx]); /* its streams go on after the return */
        if (ev.xfer_type == USB_XFER_CONTROL) on_control(d, &ev);
        else if (ev.xfer_type == USB_XFER_ISO) on_iso(d, &ev, gone_seen[d->idx]);
        else on_bulk(d, &ev);
    }
    if (r >= 0 && ix_nomem) {
        LOG_E("replay", "%s: no memory for the index (at record %zu)", rp.path, cap_pcap_record_index(rp.cap));
        r = -ENOMEM;
    }
    return r < 0 ? r : 0;
}

static int cmp_dev(const void *a, const void *b)
{
    const struct libusb_device *x = a, *y = b;
    return x->bus != y->bus ? x->bus - y->bus : x->addr - y->addr;
}

static void *carve(size_t n, size_t size, const char *tag)
{
    return n ? avb_arena_alloc(&rp.arena, n * size, 16, tag) : NULL;
}

int rp_index_load(void)
{
    rp.fd = -1;
    int r = cap_pcap_open(rp.path, &rp.cap);
    if (r < 0) {
        LOG_E("replay", "cannot read capture %s: %s", rp.path, strerror(-r));
        rp.cap = NULL;
        return r;
    }
    cap_pcap_set_lenient(rp.cap, 1); /* damage is warned by record and offset; the intact records replay */
    /* a 4 KiB window, not the whole file: the index reads each record's headers once, the
     * streams read their packets through windows of their own (rp.fd) */
    if ((r = cap_pcap_set_window(rp.cap, 4096)) < 0) goto fail;
    cap_pcap_set_iso_data(rp.cap, 0); /* headers and descriptors only: payloads are read when replayed */
    rp.fd = open(rp.path, O_RDONLY | O_CLOEXEC);
    struct stat st;
    if (rp.fd < 0 || fstat(rp.fd, &st) != 0) {
        r = -errno;
        LOG_E("replay", "cannot read capture %s: %s", rp.path, strerror(errno));
        goto fail;
    }
    rp.size = (uint64_t)st.st_size;
    rp_hp_reset();
    rp.n_devs = 0;
    ix_nomem = 0;
    keep_free();
    if ((r = scan()) < 0) goto fail;
    if (rp.n_devs == 0) {
        LOG_E("replay", "%s: capture holds no USB device traffic", rp.path);
        r = -EINVAL;
        goto fail;
    }
    qsort(rp.devs, (size_t)rp.n_devs, sizeof rp.devs[0], cmp_dev);
    /* the arrays trimmed to size; one arena holds the streams' read windows */
    size_t bytes = 4096;
    int n_streams = 0;
    for (int i = 0; i < rp.n_devs; i++) {
        struct libusb_device *d = &rp.devs[i];
        d->idx = i;
        d->ctl = trim(d->ctl, d->n_ctl, sizeof *d->ctl);
        d->gm = trim(d->gm, d->n_gm, sizeof *d->gm);
        d->ix_ctl_cap = d->n_ctl;
        d->ix_gm_cap = d->n_gm;
        for (int k = 0; k < d->n_streams; k++) {
            struct rp_stream *sm = &d->streams[k];
            trim_pkts(sm);
            bytes += RP_WINDOW_BYTES + 64;
            n_streams++;
        }
    }
    if (n_streams > 1) bytes += RP_RING_BYTES + 64;
    rp.mem = malloc(bytes);
    if (!rp.mem) { r = -ENOMEM; LOG_E("replay", "%s: no memory for the read windows (%zu bytes)", rp.path, bytes); goto fail; }
    avb_arena_init(&rp.arena, "replay", rp.mem, bytes);
    for (int i = 0; i < rp.n_devs; i++)
        for (int k = 0; k < rp.devs[i].n_streams; k++)
            rp.devs[i].streams[k].win = (struct rp_window){ carve(RP_WINDOW_BYTES, 1, "read window"), 0, 0 };
    /* one stream reads through its own window; two or more share the ring (replay.h) */
    rp.ring = (struct rp_ring){ n_streams > 1 ? carve(RP_RING_BYTES, 1, "read ring") : NULL, 0, 0 };
    avb_arena_seal(&rp.arena);
    if ((r = rp_finalize_devices()) < 0) goto fail;
    cap_pcap_close(rp.cap); /* indexed: control data copied, iso packets by offset */
    rp.cap = NULL;
    return 0;
fail:
    rp_index_unload();
    return r;
}

void rp_index_unload(void)
{
    if (rp.cap) cap_pcap_close(rp.cap);
    rp.cap = NULL;
    for (int i = 0; i < rp.n_devs; i++) {
        struct libusb_device *d = &rp.devs[i];
        for (int k = 0; k < d->n_streams; k++) {
            rp_window_drop(&d->streams[k].win);
            free_pkts(&d->streams[k]);
        }
        free(d->ctl);
        free(d->gm);
        d->ctl = NULL;
        d->gm = NULL;
    }
    rp_ring_drop();
    rp.ring.buf = NULL;
    keep_free();
    if (rp.fd >= 0) close(rp.fd);
    rp.fd = -1;
    free(rp.mem);
    rp.mem = NULL;
    rp.n_devs = 0;
    rp.list[0] = NULL;
}

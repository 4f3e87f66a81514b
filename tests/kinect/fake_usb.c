/* SPDX-License-Identifier: Apache-2.0 */
/* fake_usb.c — scripted Kinect behind usb.h for tests (see fake_usb.h). Test code: may use libc freely. */
#include "fake_usb.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/bytes.h"

#define MAX_DEVS 16
#define QCAP 8192
#define PKT_MAX 2048

struct fake_cam fake_cam;
struct fake_faults fake_fault;
struct fake_ctrl fake_log[FAKE_MAX_LOG];
int fake_log_n;
struct fake_cmd fake_cmds[FAKE_MAX_LOG];
int fake_cmds_n;
char fake_ops[4096];
int fake_max_iso = 1920;
int fake_iso_callbacks;
uint8_t fake_bulk_out[64][32];
int fake_bulk_out_len[64], fake_bulk_out_n;

struct fdev { struct usb_dev_info info; char serial[32]; };
static struct fdev devs[MAX_DEVS];
static int n_devs;

struct usb_ctx { int dummy; usb_tap_fn tap; void *tapctx; };
struct usb_dev { struct usb_dev_info info; int id; };

/* reply the camera has ready for the next control IN */
static uint8_t reply[600];
static int reply_len = -1;

struct pq { uint8_t ep; int head, tail; uint32_t len[QCAP]; int status[QCAP]; uint8_t *data; int fail_next; };
static struct pq queues[2];

struct usb_iso {
    struct usb_dev *dev;
    struct usb_iso_cfg cfg;
    uint8_t *bufs;
    int submitted[USB_ISO_MAX_XFERS];
    int next;
    int stopping;
};
static struct usb_iso *isos[4];
static int n_isos;

static uint8_t bulk_q[16][256];
static int bulk_q_len[16], bulk_q_head, bulk_q_tail;

static void op(const char *fmt, int a, int b)
{
    size_t n = strlen(fake_ops);
    if (n < sizeof fake_ops - 32) snprintf(fake_ops + n, sizeof fake_ops - n, fmt, a, b);
}

void fake_reset(void)
{
    n_devs = 0;
    fake_log_n = fake_cmds_n = 0;
    fake_ops[0] = 0;
    fake_max_iso = 1920;
    fake_iso_callbacks = 0;
    memset(&fake_fault, 0, sizeof fake_fault);
    memset(&fake_cam, 0, sizeof fake_cam);
    fake_cam.fixed_len = 322;
    fake_cam.pad[0] = 0; fake_cam.pad[1] = 0; fake_cam.pad[2] = 0;
    fake_cam.zp[0] = 0x40f00000; /* 7.5 cm emitter distance */
    fake_cam.zp[1] = 0x40133333; /* 2.3 cm rgb distance */
    fake_cam.zp[2] = 0x42f00000; /* 120 mm reference distance */
    fake_cam.zp[3] = 0x3dd566cf; /* 0.1042 mm reference pixel size */
    /* registration params of a real 1414 (published dump, wire order) */
    static const int32_t rp[29] = { 2048330528, 1964, 56, -26, 600, 6161, -13, 2825, 684, 5, 6434, 10062, 130801, 0, 0,
                                    170, 136, 2095986, 890, 763, 2096378, 134215474, 134217093, 134216989, 134216925, 0,
                                    134216984, 0, 134214659 };
    memcpy(fake_cam.reg_params, rp, sizeof rp);
    fake_cam.const_shift = 200;
    static const uint8_t ms[10] = { 0, 0, 0x00, 0x10, 0xFC, 0xCD, 0x00, 0x20, 0xF6, 0 }; /* x 16, y -819, z 32, -10 half-deg */
    memcpy(fake_cam.motor_state, ms, 10);
    reply_len = -1;
    for (int i = 0; i < 2; i++) {
        if (!queues[i].data) queues[i].data = malloc((size_t)QCAP * PKT_MAX);
        queues[i].head = queues[i].tail = 0;
        queues[i].fail_next = 0;
        queues[i].ep = (uint8_t)(0x81 + i);
    }
    n_isos = 0;
    bulk_q_head = bulk_q_tail = 0;
    fake_bulk_out_n = 0;
}

int fake_add(uint16_t pid, uint16_t bcd, uint8_t bus, uint8_t addr, uint32_t parent_id, uint8_t n_ifaces, const char *serial)
{
    struct fdev *d = &devs[n_devs];
    memset(d, 0, sizeof *d);
    d->info.vid = 0x045e;
    d->info.pid = pid;
    d->info.bcd_device = bcd;
    d->info.bus = bus;
    d->info.address = addr;
    d->info.parent_id = parent_id;
    d->info.num_interfaces = n_ifaces;
    d->info.i_serial = serial ? 3 : 0;
    d->info.handle = n_devs;
    if (serial) snprintf(d->serial, sizeof d->serial, "%s", serial);
    return n_devs++;
}

static struct pq *queue_for(uint8_t ep) { return &queues[(ep & 0x7F) == 2 ? 1 : 0]; }

void fake_iso_queue(uint8_t ep, const uint8_t *pkt, uint32_t len, int status)
{
    struct pq *q = queue_for(ep);
    if (q->head - q->tail >= QCAP || len > PKT_MAX) { fprintf(stderr, "fake: iso queue full\n"); abort(); }
    int k = q->head % QCAP;
    memcpy(q->data + (size_t)k * PKT_MAX, pkt, len);
    q->len[k] = len;
    q->status[k] = status;
    q->head++;
}
int fake_iso_queued(uint8_t ep) { struct pq *q = queue_for(ep); return q->head - q->tail; }
void fake_iso_fail_next(uint8_t ep, int status) { queue_for(ep)->fail_next = status; }

void fake_bulk_queue(const uint8_t *data, int len)
{
    memcpy(bulk_q[bulk_q_head % 16], data, (size_t)len);
    bulk_q_len[bulk_q_head % 16] = len;
    bulk_q_head++;
}

int fake_reg_writes(uint16_t (*pairs)[2], int max)
{
    int n = 0;
    for (int i = 0; i < fake_cmds_n && n < max; i++)
        if (fake_cmds[i].cmd == 0x03) {
            pairs[n][0] = avb_le16(fake_cmds[i].payload);
            pairs[n][1] = avb_le16(fake_cmds[i].payload + 2);
            n++;
        }
    return n;
}

/* ---- usb.h ---- */
int usb_init(struct usb_ctx **out) { *out = calloc(1, sizeof **out); return *out ? 0 : -ENOMEM; }
void usb_exit(struct usb_ctx *ctx) { free(ctx); }
void usb_set_tap(struct usb_ctx *ctx, usb_tap_fn fn, void *tapctx) { ctx->tap = fn; ctx->tapctx = tapctx; }

int usb_list(struct usb_ctx *ctx, struct usb_dev_info *out, int max)
{
    (void)ctx;
    if (fake_fault.gone) return 0;
    for (int i = 0; i < n_devs && i < max; i++) out[i] = devs[i].info;
    return n_devs;
}
int usb_open(struct usb_ctx *ctx, const struct usb_dev_info *info, struct usb_dev **out)
{
    (void)ctx;
    if (fake_fault.gone) return -ENODEV;
    if (info->handle < 0 || info->handle >= n_devs) return -ENOENT;
    struct usb_dev *d = calloc(1, sizeof *d);
    d->info = devs[info->handle].info;
    d->id = info->handle;
    op("open:%d ", d->id, 0);
    *out = d;
    return 0;
}
void usb_close(struct usb_dev *dev) { if (dev) { op("close:%d ", dev->id, 0); free(dev); } }
const struct usb_dev_info *usb_dev_info(const struct usb_dev *dev) { return &dev->info; }
int usb_get_string(struct usb_dev *dev, uint8_t index, char *buf, size_t len)
{
    if (!index) return -ENOENT;
    snprintf(buf, len, "%s", devs[dev->id].serial);
    return (int)strlen(buf);
}
int usb_claim(struct usb_dev *dev, int iface)
{
    op("claim:%d.%d ", dev->id, iface);
    if (fake_fault.claim_busy) { fake_fault.claim_busy--; return -EBUSY; }
    return fake_fault.gone ? -ENODEV : 0;
}
int usb_release(struct usb_dev *dev, int iface) { op("release:%d.%d ", dev->id, iface); return 0; }
int usb_set_alt(struct usb_dev *dev, int iface, int alt) { op("alt:%d=%d ", dev->id, iface * 100 + alt); return 0; }
int usb_detach_kernel(struct usb_dev *dev, int iface) { op("detach:%d.%d ", dev->id, iface); return 1; }
int usb_attach_kernel(struct usb_dev *dev, int iface) { op("attach:%d.%d ", dev->id, iface); return 0; }
int usb_reset(struct usb_dev *dev) { op("reset:%d%.0d ", dev->id, 0); return 0; }
int usb_max_iso_packet(struct usb_dev *dev, uint8_t ep) { (void)dev; (void)ep; return fake_max_iso > 0 ? fake_max_iso : -EIO; }


/* The camera's answer to one 'GM' command. */
static void camera_command(const uint8_t *d, int len)
{
    uint16_t words = avb_le16(d + 2), cmd = avb_le16(d + 4), tag = avb_le16(d + 6);
    const uint8_t *p = d + 8;
    struct fake_cmd *fc = &fake_cmds[fake_cmds_n < FAKE_MAX_LOG ? fake_cmds_n++ : FAKE_MAX_LOG - 1];
    fc->cmd = cmd; fc->tag = tag; fc->plen = (uint16_t)(len - 8);
    memcpy(fc->payload, p, (size_t)(len - 8 < 32 ? len - 8 : 32));
    (void)words;
    uint8_t *o = reply + 8;
    int n = 0;
    memset(reply, 0, sizeof reply);
    switch (cmd) {
    case 0x02: avb_put_le16(o, 0); avb_put_le16(o + 2, fake_cam.regs[avb_le16(p) & 0x3FF]); n = 4; break;
    case 0x03: fake_cam.regs[avb_le16(p) & 0x3FF] = avb_le16(p + 2); avb_put_le16(o, fake_cam.write_status); n = 2; break;
    case 0x04:
        n = fake_cam.fixed_len;
        for (int i = 0; i < 4; i++) for (int b = 0; b < 4; b++) o[94 + 4 * i + b] = (uint8_t)(fake_cam.zp[i] >> (8 * b));
        break;
    case 0x16:
        switch (avb_le16(p)) {
        case 0x41: avb_put_le16(o + 2, fake_cam.pad[0]); avb_put_le16(o + 4, fake_cam.pad[1]); avb_put_le16(o + 6, fake_cam.pad[2]); n = 8; break;
        case 0x40:
            for (int i = 0; i < 29; i++) for (int b = 0; b < 4; b++) o[2 + 4 * i + b] = (uint8_t)((uint32_t)fake_cam.reg_params[i] >> (8 * b));
            n = 118;
            break;
        case 0x00: avb_put_le16(o + 2, fake_cam.const_shift); n = 4; break;
        default: n = 0;
        }
        break;
    case 0x95: {
        uint16_t reg = avb_le16(p + 2);
        if (reg & 0x8000) fake_cam.cmos[reg & 0x3FF] = avb_le16(p + 4);
        avb_put_le16(o, 1); avb_put_le16(o + 2, reg); avb_put_le16(o + 4, fake_cam.cmos[reg & 0x3FF]);
        n = 6;
        break;
    }
    default: n = 0;
    }
    reply[0] = 'R'; reply[1] = 'B';
    avb_put_le16(reply + 2, (uint16_t)(n / 2));
    avb_put_le16(reply + 4, cmd);
    avb_put_le16(reply + 6, tag);
    reply_len = 8 + n;
}

int usb_control(struct usb_dev *dev, uint8_t rt, uint8_t req, uint16_t value, uint16_t index, uint8_t *data,
                uint16_t len, unsigned timeout_ms)
{
    (void)timeout_ms;
    struct fake_ctrl *l = &fake_log[fake_log_n < FAKE_MAX_LOG ? fake_log_n++ : FAKE_MAX_LOG - 1];
    l->dev_id = dev->id; l->req_type = rt; l->req = req; l->value = value; l->index = index; l->len = len;
    if (!(rt & 0x80) && data) memcpy(l->data, data, len < 128 ? len : 128);
    int ret;
    if (fake_fault.gone) ret = -ENODEV;
    else if (dev->info.pid == 0x02b0) { /* motor */
        if (rt == 0xC0 && req == 0x32) { ret = len < 10 ? len : 10; memcpy(data, fake_cam.motor_state, (size_t)ret); }
        else ret = 0;
    } else if (rt == 0x40 && req == 0) {
        if (fake_fault.stall_out) { fake_fault.stall_out--; ret = -EPIPE; }
        else { camera_command(data, len); ret = len; }
    } else if (rt == 0xC0 && req == 0) {
        if (fake_fault.stall_in) { fake_fault.stall_in--; ret = -EPIPE; }
        else if (fake_fault.zero_reads) { fake_fault.zero_reads--; ret = 0; }
        else if (fake_fault.junk512_reads) { fake_fault.junk512_reads--; memset(data, 0xEE, len); ret = 512; }
        else if (reply_len < 0) ret = 0;
        else {
            uint8_t r[600];
            memcpy(r, reply, sizeof r);
            int n = reply_len;
            if (fake_fault.wrong_tag) { fake_fault.wrong_tag--; avb_put_le16(r + 6, (uint16_t)(avb_le16(r + 6) + 1)); }
            if (fake_fault.wrong_cmd) { fake_fault.wrong_cmd--; avb_put_le16(r + 4, (uint16_t)(avb_le16(r + 4) ^ 0x80)); }
            if (fake_fault.bad_magic) { fake_fault.bad_magic--; r[0] = 'G'; }
            if (fake_fault.bad_len) { fake_fault.bad_len--; avb_put_le16(r + 2, (uint16_t)(avb_le16(r + 2) + 1)); }
            if (fake_fault.short_reply) { n = fake_fault.short_reply; fake_fault.short_reply = 0; }
            if (n > len) n = len;
            memcpy(data, r, (size_t)n);
            ret = n;
            reply_len = -1;
        }
    } else ret = -EPIPE;
    l->ret = ret;
    return ret;
}

int usb_bulk(struct usb_dev *dev, uint8_t ep, uint8_t *data, int len, int *done, unsigned timeout_ms)
{
    (void)dev; (void)timeout_ms;
    if (fake_fault.gone) return -ENODEV;
    if (!(ep & 0x80)) {
        if (fake_bulk_out_n < 64) {
            memcpy(fake_bulk_out[fake_bulk_out_n], data, (size_t)(len < 32 ? len : 32));
            fake_bulk_out_len[fake_bulk_out_n++] = len;
        }
        *done = len;
        return 0;
    }
    if (bulk_q_tail == bulk_q_head) { *done = 0; return -ETIMEDOUT; }
    int n = bulk_q_len[bulk_q_tail % 16];
    if (n > len) n = len;
    memcpy(data, bulk_q[bulk_q_tail % 16], (size_t)n);
    bulk_q_tail++;
    *done = n;
    return 0;
}

/* ---- iso ---- */
size_t usb_iso_arena_bytes(const struct usb_iso_cfg *cfg) { return (size_t)cfg->n_xfers * cfg->n_pkts * cfg->slot + 256; }

int usb_iso_init(struct usb_dev *dev, const struct usb_iso_cfg *cfg, struct avb_arena *arena, struct usb_iso **out)
{
    if (!cfg->n_xfers || cfg->n_xfers > USB_ISO_MAX_XFERS || !cfg->n_pkts || cfg->n_pkts > USB_ISO_MAX_PKTS) return -EINVAL;
    struct usb_iso *iso = calloc(1, sizeof *iso);
    iso->bufs = avb_arena_alloc(arena, (size_t)cfg->n_xfers * cfg->n_pkts * cfg->slot, 64, "fake iso");
    if (!iso->bufs) { free(iso); return -ENOMEM; }
    iso->dev = dev;
    iso->cfg = *cfg;
    isos[n_isos++ & 3] = iso;
    *out = iso;
    return 0;
}

int usb_iso_start(struct usb_iso *iso)
{
    if (fake_fault.gone) return -ENODEV;
    if (fake_fault.iso_start_err) { int e = fake_fault.iso_start_err; fake_fault.iso_start_err = 0; return e; }
    iso->stopping = 0;
    for (int k = 0; k < iso->cfg.n_xfers; k++) iso->submitted[k] = 1;
    op("iso_start:%d@%d ", iso->cfg.ep, fake_cmds_n); /* commands the camera had seen by then */
    return 0;
}

int usb_iso_in_flight(const struct usb_iso *iso)
{
    int n = 0;
    for (int k = 0; k < iso->cfg.n_xfers; k++) n += iso->submitted[k];
    return n;
}
int fake_iso_in_flight(uint8_t ep)
{
    for (int i = 0; i < n_isos && i < 4; i++) if (isos[i]->cfg.ep == ep) return usb_iso_in_flight(isos[i]);
    return 0;
}

/* Completes one transfer of iso with queued packets (or a forced status). Returns 1 if it did. */
static int complete_one(struct usb_iso *iso)
{
    struct pq *q = queue_for(iso->cfg.ep);
    int k = -1;
    for (int j = 0; j < iso->cfg.n_xfers; j++) {
        int c = (iso->next + j) % iso->cfg.n_xfers;
        if (iso->submitted[c]) { k = c; break; }
    }
    if (k < 0) return 0;
    int status = fake_fault.gone ? -ENODEV : q->fail_next;
    if (!status && q->head == q->tail) return 0;
    iso->next = (k + 1) % iso->cfg.n_xfers;
    fake_iso_callbacks++;
    if (status) {
        q->fail_next = 0;
        if (status == -ENODEV || status == -ECONNRESET) iso->submitted[k] = 0;
        if (iso->cfg.on_xfer) iso->cfg.on_xfer(iso->cfg.cb_ctx, status, 0);
        return 1;
    }
    uint8_t *buf = iso->bufs + (size_t)k * iso->cfg.n_pkts * iso->cfg.slot;
    uint32_t lens[USB_ISO_MAX_PKTS];
    int st[USB_ISO_MAX_PKTS];
    for (int i = 0; i < iso->cfg.n_pkts; i++) {
        lens[i] = 0; st[i] = 0;
        if (q->head == q->tail) continue; /* idle microframes */
        int s = q->tail % QCAP;
        uint32_t n = q->len[s] < iso->cfg.slot ? q->len[s] : iso->cfg.slot;
        memcpy(buf + (size_t)i * iso->cfg.slot, q->data + (size_t)s * PKT_MAX, n);
        memset(buf + (size_t)i * iso->cfg.slot + n, 0xA5, iso->cfg.slot - n); /* junk past the packet */
        lens[i] = n; st[i] = q->status[s];
        q->tail++;
    }
    for (int i = 0; i < iso->cfg.n_pkts; i++) iso->cfg.on_packet(iso->cfg.cb_ctx, buf + (size_t)i * iso->cfg.slot, lens[i], st[i]);
    int resub = 0;
    if (fake_fault.resubmit_fail) { /* like libusb: the transfer is no longer submitted */
        fake_fault.resubmit_fail--;
        resub = fake_fault.resubmit_err;
        iso->submitted[k] = 0;
    }
    if (iso->cfg.on_xfer) iso->cfg.on_xfer(iso->cfg.cb_ctx, 0, resub);
    return 1;
}

int usb_handle_events(struct usb_ctx *ctx, int timeout_ms)
{
    (void)ctx; (void)timeout_ms;
    for (int i = 0; i < n_isos && i < 4; i++) {
        struct usb_iso *iso = isos[i];
        if (iso->stopping) continue;
        while (complete_one(iso)) {}
    }
    return 0;
}

int usb_iso_stop(struct usb_iso *iso, int timeout_ms)
{
    (void)timeout_ms;
    iso->stopping = 1;
    for (int k = 0; k < iso->cfg.n_xfers; k++) {
        if (!iso->submitted[k]) continue;
        iso->submitted[k] = 0;
        fake_iso_callbacks++;
        if (iso->cfg.on_xfer) iso->cfg.on_xfer(iso->cfg.cb_ctx, -ECONNRESET, 0);
    }
    op("iso_stop:%d%.0d ", iso->cfg.ep, 0);
    return 0;
}

void usb_iso_free(struct usb_iso *iso)
{
    for (int i = 0; i < n_isos && i < 4; i++)
        if (isos[i] == iso) { isos[i] = isos[--n_isos]; break; }
    free(iso);
}

const char *usb_strerror(int err)
{
    static char b[32];
    snprintf(b, sizeof b, "errno %d", -err);
    return b;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* rp_gen.c — see rp_gen.h. */
#include "rp_gen.h"
#include <errno.h>
#include <string.h>
#include "capture/cap_pcap.h"
#include "core/bytes.h"

struct gen { struct cap_writer *w; int64_t t_us; uint64_t urb; int err; };

static void emit(struct gen *g, struct usb_event *ev)
{
    ev->ts_sec = g->t_us / 1000000;
    ev->ts_usec = (int32_t)(g->t_us % 1000000);
    ev->busnum = RPG_BUS;
    int r = cap_pcap_write(g->w, ev);
    if (r < 0 && !g->err) g->err = r;
}

/* One control exchange: S (setup, OUT data) then C (status, IN data), 50 us apart. */
static void control(struct gen *g, uint8_t dev, uint8_t rt, uint8_t rq, uint16_t val, uint16_t idx,
                    uint16_t wlen, const uint8_t *out, const uint8_t *in, uint32_t in_len, int32_t status)
{
    struct usb_event ev = { 0 };
    ev.urb_id = 0xffff8880000000ull + (g->urb++ << 8);
    ev.type = 'S';
    ev.xfer_type = USB_XFER_CONTROL;
    ev.endpoint = rt & 0x80;
    ev.devnum = dev;
    ev.status = -EINPROGRESS;
    ev.length = wlen;
    ev.has_setup = 1;
    uint8_t s[8] = { rt, rq, (uint8_t)val, (uint8_t)(val >> 8), (uint8_t)idx, (uint8_t)(idx >> 8),
                     (uint8_t)wlen, (uint8_t)(wlen >> 8) };
    memcpy(ev.setup, s, 8);
    if (!(rt & 0x80)) { ev.data = out; ev.data_len = wlen; }
    emit(g, &ev);
    g->t_us += 50;
    ev.type = 'C';
    ev.has_setup = 0;
    memset(ev.setup, 0, 8);
    ev.status = status;
    ev.data = (rt & 0x80) ? in : NULL;
    ev.data_len = (rt & 0x80) ? in_len : 0;
    ev.length = (rt & 0x80) ? in_len : (status ? 0 : wlen);
    emit(g, &ev);
    g->t_us += 50;
}

static void gm(struct gen *g, uint16_t cmd, uint16_t tag, const uint16_t *pl, int nw, uint32_t rlen)
{
    uint8_t out[64], in[512];
    out[0] = 'G'; out[1] = 'M'; out[2] = (uint8_t)nw; out[3] = 0;
    avb_put_le16(out + 4, cmd);
    avb_put_le16(out + 6, tag);
    for (int i = 0; i < nw; i++) avb_put_le16(out + 8 + 2 * i, pl[i]);
    control(g, RPG_CAM, 0x40, 0, 0, 0, (uint16_t)(8 + 2 * nw), out, NULL, 0, 0);
    control(g, RPG_CAM, 0xC0, 0, 0, 0, 512, NULL, in, 0, 0); /* not ready yet */
    in[0] = 'R'; in[1] = 'B'; in[2] = (uint8_t)(rlen / 2); in[3] = 0;
    memcpy(in + 4, out + 4, 4);
    for (uint32_t j = 0; j < rlen; j++) in[8 + j] = (uint8_t)(cmd + j * 3);
    if (cmd == 0x02 && rlen == 4) { in[8] = 0; in[9] = 0; in[10] = RPG_REG_VALUE & 0xff; in[11] = RPG_REG_VALUE >> 8; }
    if (cmd == 0x03) { in[8] = 0; in[9] = 0; }
    control(g, RPG_CAM, 0xC0, 0, 0, 0, 512, NULL, in, 8 + rlen, 0);
}

static void descriptors(struct gen *g, uint8_t dev, uint16_t pid, uint16_t bcd, const char *serial,
                        const uint8_t *cfg, uint16_t cfg_len)
{
    uint8_t dd[18] = { 18, 1, 0x00, 0x02, 0, 0, 0, 64, 0x5e, 0x04, (uint8_t)pid, (uint8_t)(pid >> 8),
                       (uint8_t)bcd, (uint8_t)(bcd >> 8), 1, 2, (uint8_t)(serial ? 3 : 0), 1 };
    control(g, dev, 0x80, 6, 0x0100, 0, 18, NULL, dd, 18, 0);
    control(g, dev, 0x80, 6, 0x0200, 0, cfg_len, NULL, cfg, cfg_len, 0);
    const char *strs[3] = { "Microsoft", pid == 0x02ae ? "Xbox NUI Camera" : "Xbox NUI Motor", serial };
    for (int i = 0; i < 3; i++) {
        if (!strs[i]) continue;
        uint8_t sd[128];
        size_t n = strlen(strs[i]);
        sd[0] = (uint8_t)(2 + 2 * n); sd[1] = 3;
        for (size_t k = 0; k < n; k++) { sd[2 + 2 * k] = (uint8_t)strs[i][k]; sd[3 + 2 * k] = 0; }
        control(g, dev, 0x80, 6, (uint16_t)(0x0301 + i), 0x0409, 255, NULL, sd, sd[0], 0);
    }
}

uint32_t rpg_pkt_len(uint32_t g)
{
    if (g % 5 == 4) return 0;            /* an idle microframe */
    return 12 + 100 + (g % 50) * 33;     /* 112 .. 1729 bytes, within the 1760 depth packet */
}

static void fill_pkt(uint8_t ep, uint32_t g, uint8_t *p)
{
    uint32_t len = rpg_pkt_len(g);
    if (!len) return;
    uint8_t stream = ep == 0x82 ? 0x70 : 0x80;
    uint8_t pos = g % 8 == 0 ? 1 : g % 8 == 7 ? 5 : 2;
    p[0] = 'R'; p[1] = 'B'; p[2] = 0; p[3] = stream | pos; p[4] = 0; p[5] = (uint8_t)g;
    avb_put_be16(p + 6, (uint16_t)len); /* big-endian total length */
    avb_put_le32(p + 8, (uint32_t)g);
    for (uint32_t j = 12; j < len; j++) p[j] = (uint8_t)(g * 7 + j + ep);
}

int rpg_check_pkt(uint8_t ep, uint32_t g, const uint8_t *p, uint32_t len)
{
    static uint8_t ref[RPG_SLOT];
    if (len != rpg_pkt_len(g)) return 1;
    fill_pkt(ep, g, ref);
    for (uint32_t j = 0; j < len; j++) if (p[j] != ref[j]) return (int)j + 1;
    return 0;
}

/* An iso IN submit as usbmon records it: descriptors with the requested lengths, no data. */
static void iso_submit(struct gen *g, uint8_t ep, int urb)
{
    struct usb_iso_packet d[RPG_PKTS];
    for (int i = 0; i < RPG_PKTS; i++) d[i] = (struct usb_iso_packet){ -EXDEV, (uint32_t)(i * RPG_SLOT), RPG_SLOT };
    struct usb_event ev = { 0 };
    ev.urb_id = 0xffff8890000000ull + ((uint64_t)ep << 16) + (uint64_t)(urb % 16);
    ev.type = 'S';
    ev.xfer_type = USB_XFER_ISO;
    ev.endpoint = ep;
    ev.devnum = RPG_CAM;
    ev.status = -EINPROGRESS;
    ev.length = RPG_PKTS * RPG_SLOT;
    ev.n_iso = RPG_PKTS;
    ev.iso = d;
    ev.interval = 1;
    ev.xfer_flags = 0x202;
    emit(g, &ev);
}

static void noise(struct gen *g)
{
    struct usb_event ev = { 0 };
    ev.urb_id = 0xffff88a0000000ull;
    ev.type = 'S'; ev.xfer_type = USB_XFER_CONTROL; ev.endpoint = 0; ev.devnum = 0; ev.has_setup = 1;
    ev.status = -EINPROGRESS;
    uint8_t set_addr[8] = { 0, 5, 9, 0, 0, 0, 0, 0 };   /* SET_ADDRESS 9 at the default address */
    memcpy(ev.setup, set_addr, 8);
    emit(g, &ev);
    ev.type = 'C'; ev.status = 0; ev.has_setup = 0;
    emit(g, &ev);
    static const uint8_t report[4] = { 0, 1, 0xff, 0 };
    struct usb_event m = { 0 };
    m.urb_id = 0xffff88a0001000ull; m.xfer_type = USB_XFER_INTERRUPT; m.endpoint = 0x81; m.devnum = 2;
    m.type = 'C'; m.status = 0; m.data = report; m.data_len = 4; m.length = 4;
    int64_t t = g->t_us;
    emit(g, &m);
    m.busnum = 2;
    struct cap_writer *w = g->w;
    m.ts_sec = t / 1000000; m.ts_usec = (int32_t)(t % 1000000);
    cap_pcap_write(w, &m); /* the same mouse report once more, on bus 2 */
    struct usb_event e = { 0 };
    e.urb_id = 0xffff88a0002000ull; e.type = 'E'; e.xfer_type = USB_XFER_BULK; e.endpoint = 0x02; e.devnum = 7;
    e.status = -EPIPE;
    emit(g, &e);
}

static void iso(struct gen *g, uint8_t ep, int urb, int32_t status)
{
    static uint8_t buf[RPG_PKTS * RPG_SLOT];
    struct usb_iso_packet d[RPG_PKTS];
    struct usb_event ev = { 0 };
    uint32_t total = 0, extent = 0;
    int n = RPG_PKTS;
    memset(buf, 0, sizeof buf);
    if (status == -EPIPE) n = RPG_PKTS;
    for (int i = 0; i < n; i++) {
        uint32_t gi = (uint32_t)(urb * RPG_PKTS + i), len = status ? 0 : rpg_pkt_len(gi);
        if (status == -ESHUTDOWN && i < 5) len = rpg_pkt_len(gi); /* the running URB: 5 packets made it */
        if (len) fill_pkt(ep, gi, buf + i * RPG_SLOT);
        d[i] = (struct usb_iso_packet){ status == -EPIPE ? -EPIPE : 0, (uint32_t)(i * RPG_SLOT), len };
        total += len;
        if (len) extent = (uint32_t)(i * RPG_SLOT) + len;
    }
    ev.urb_id = 0xffff8890000000ull + ((uint64_t)ep << 16) + (uint64_t)(urb % 16);
    ev.type = 'C';
    ev.xfer_type = USB_XFER_ISO;
    ev.endpoint = ep;
    ev.devnum = RPG_CAM;
    ev.status = status;
    ev.length = total;
    ev.data = buf;
    ev.data_len = extent;
    ev.n_iso = (uint32_t)n;
    ev.iso = d;
    ev.interval = 1;
    ev.xfer_flags = 0x202;
    emit(g, &ev);
}

void rpg_defaults(struct rpg_opts *o)
{
    memset(o, 0, sizeof *o);
    o->descriptors = 1;
    o->motor = 1;
    o->depth_urbs = 8;
    o->video_urbs = 0;
    o->gap_us = 2000;
    o->big_gap_after = -1;
    o->stall_urb = -1;
    o->gone_urb = -1;
}

static const uint8_t cfg_cam[] = { 9, 2, 32, 0, 1, 1, 0, 0x80, 0xFA, 9, 4, 0, 0, 2, 0xFF, 0xFF, 0xFF, 0,
                                   7, 5, 0x81, 1, 0xC0, 0x0B, 1, 7, 5, 0x82, 1, 0xC0, 0x0B, 1 };
static const uint8_t cfg_mot[] = { 9, 2, 18, 0, 1, 1, 0, 0x80, 0xFA, 9, 4, 0, 0, 0, 0xFF, 0, 0, 0 };

int rpg_write(const char *path, const struct rpg_opts *o)
{
    struct gen g = { 0 };
    g.t_us = 1000000000ll; /* 1000 s */
    int r = cap_pcap_create(path, 0, &g.w);
    if (r < 0) return r;
    if (o->descriptors) {
        if (o->motor) descriptors(&g, RPG_MOTOR, 0x02b0, 0x0105, NULL, cfg_mot, sizeof cfg_mot);
        descriptors(&g, RPG_CAM, 0x02ae, 0x010B, RPG_SERIAL, cfg_cam, sizeof cfg_cam);
    }
    uint16_t tag = 0;
    const uint16_t p41[] = { 0x41, 0, 1, 30, 0 }, p04[] = { 0, 0, 0, 0, 0 }, p40[] = { 0x40, 0, 1, 30, 0 },
                   p00[] = { 0x00, 0, 1, 30, 0 }, rd[] = { RPG_REG_READ };
    gm(&g, 0x16, tag++, p41, 5, RPG_LEN_PAD);
    gm(&g, 0x04, tag++, p04, 5, RPG_LEN_FIXED);
    gm(&g, 0x16, tag++, p40, 5, RPG_LEN_REG);
    gm(&g, 0x16, tag++, p00, 5, RPG_LEN_SHIFT);
    gm(&g, 0x02, tag++, rd, 1, 4);
    const uint16_t w[][2] = { { 0x105, 0 }, { 0x06, 0 }, { 0x12, 3 }, { 0x13, 1 }, { 0x14, 0x1E }, { 0x06, 2 }, { 0x17, 0 } };
    for (int i = 0; i < 7; i++) gm(&g, 0x03, tag++, w[i], 2, 2);
    if (o->motor) {
        uint8_t st[10] = { 0, 0, 0x00, 0x10, 0x03, 0x33, 0xFF, 0xF0, 0xF6, 0 }; /* accel 16, 819, -16; tilt -5 half-deg */
        control(&g, RPG_MOTOR, 0xC0, 0x32, 0, 0, 10, NULL, st, 10, 0);
        control(&g, RPG_MOTOR, 0xC0, 0x10, 0, 0, 1, NULL, NULL, 0, -EPIPE);
    }
    if (o->noise) {
        noise(&g);
        for (int k = 0; k < 16 && k < o->depth_urbs; k++) iso_submit(&g, 0x82, k);
    }
    int64_t t0 = g.t_us + 10000;
    int n = o->depth_urbs > o->video_urbs ? o->depth_urbs : o->video_urbs;
    for (int k = 0; k < n && !g.err; k++) {
        int64_t t = t0 + k * o->gap_us + (o->big_gap_after >= 0 && k >= o->big_gap_after ? o->big_gap_us : 0);
        if (k < o->depth_urbs) {
            g.t_us = t;
            int32_t st = k == o->stall_urb ? -EPIPE : k == o->gone_urb ? -ESHUTDOWN : 0;
            iso(&g, 0x82, k, st);
            if (o->noise) { g.t_us += 15; iso_submit(&g, 0x82, k + 16); }
            if (k == o->gone_urb) {
                if (o->motor) { g.t_us += 10; control(&g, RPG_MOTOR, 0xC0, 0x32, 0, 0, 10, NULL, NULL, 0, -ESHUTDOWN); }
                break;
            }
        }
        if (k < o->video_urbs) { g.t_us = t + 500; iso(&g, 0x81, k, 0); }
    }
    r = cap_pcap_finish(g.w);
    return g.err ? g.err : r;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* cap_rx.h — the tests' own, independent view of a capture: reads it with cap_pcap, pairs S/C by
 * URB id, lists control transfers and every isochronous slot and data packet per endpoint, and
 * reassembles frames by the packet headers alone (not using any cap_synth code). */
#ifndef AVB_CAP_RX_H
#define AVB_CAP_RX_H
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "capture/cap_pcap.h"
#include "core/bytes.h"

struct rx_ctl {
    uint8_t devnum, setup[8];
    int in;
    uint8_t data[512];
    uint32_t len;
    int32_t status;
    uint64_t rec_s, rec_c;
};
struct rx_pkt {
    uint32_t len, slot;  /* slot: index of its microframe slot in the endpoint's sequence */
    uint64_t rec;
    uint32_t off;        /* into bytes */
};
struct rx_stream {
    struct rx_pkt *p;
    size_t np, capp;
    uint8_t *bytes;
    size_t nb, capb;
    uint32_t slots, zero, err_slots, proto_slots;
    uint32_t c_urbs, s_urbs, epipe_urbs, enoent_urbs, gone_urbs, ok_urbs;
    int64_t last_c_us;
    int32_t last_start_frame;
    int bad_c_spacing, bad_desc, bad_start_frame;
    uint32_t max_in_flight, in_flight;
};
struct rx {
    struct rx_ctl *ctl;
    size_t nctl, capctl;
    struct rx_stream s[2]; /* 0 depth 0x82, 1 video 0x81 */
    uint64_t records;
    int unpaired_c, time_backwards;
    size_t pending_n;
    uint64_t pending_id[64];
    uint64_t first_gone_rec; /* first record with status -ESHUTDOWN/-ENODEV, or UINT64_MAX */
    int32_t gone_status;
    uint64_t s_after_gone, ok_after_gone;
};

static int64_t rx_us(const struct usb_event *e) { return e->ts_sec * 1000000 + e->ts_usec; }

static void rx_free(struct rx *x)
{
    free(x->ctl);
    for (int i = 0; i < 2; i++) { free(x->s[i].p); free(x->s[i].bytes); }
    memset(x, 0, sizeof *x);
}

static void rx_add_pkt(struct rx_stream *s, const uint8_t *d, uint32_t len, uint64_t rec)
{
    if (s->np == s->capp) { s->capp = s->capp ? 2 * s->capp : 1024; s->p = realloc(s->p, s->capp * sizeof *s->p); }
    if (s->nb + len > s->capb) { while (s->nb + len > s->capb) s->capb = s->capb ? 2 * s->capb : (1u << 20); s->bytes = realloc(s->bytes, s->capb); }
    memcpy(s->bytes + s->nb, d, len);
    s->p[s->np++] = (struct rx_pkt){ len, s->slots, rec, (uint32_t)s->nb };
    s->nb += len;
}

/* Returns 0 or the reader's error. */
static int rx_load(const char *path, struct rx *x)
{
    memset(x, 0, sizeof *x);
    x->first_gone_rec = UINT64_MAX;
    struct cap_reader *r;
    int rc = cap_pcap_open(path, &r);
    if (rc) return rc;
    struct usb_event e;
    int64_t last = INT64_MIN;
    while ((rc = cap_pcap_next(r, &e)) == 1) {
        uint64_t rec = cap_pcap_record_index(r);
        x->records++;
        if (rx_us(&e) < last) x->time_backwards++;
        last = rx_us(&e);
        int gone = e.type == 'C' && (e.status == -108 || e.status == -19);
        if (gone && x->first_gone_rec == UINT64_MAX) { x->first_gone_rec = rec; x->gone_status = e.status; }
        if (x->first_gone_rec != UINT64_MAX && rec > x->first_gone_rec) {
            if (e.type == 'S') x->s_after_gone++;
            if (e.type == 'C' && e.status == 0 && e.xfer_type == USB_XFER_ISO) x->ok_after_gone++;
        }
        if (e.type == 'S') {
            if (x->pending_n < 64) x->pending_id[x->pending_n++] = e.urb_id;
        } else if (e.type == 'C') {
            size_t k = 0;
            while (k < x->pending_n && x->pending_id[k] != e.urb_id) k++;
            if (k == x->pending_n) x->unpaired_c++;
            else x->pending_id[k] = x->pending_id[--x->pending_n];
        }
        if (e.xfer_type == USB_XFER_CONTROL) {
            if (e.type == 'S') {
                if (x->nctl == x->capctl) { x->capctl = x->capctl ? 2 * x->capctl : 64; x->ctl = realloc(x->ctl, x->capctl * sizeof *x->ctl); }
                struct rx_ctl *c = &x->ctl[x->nctl++];
                memset(c, 0, sizeof *c);
                c->devnum = e.devnum;
                memcpy(c->setup, e.setup, 8);
                c->in = (e.setup[0] & 0x80) != 0;
                c->rec_s = rec;
                if (!c->in && e.data && e.data_len <= 512) { memcpy(c->data, e.data, e.data_len); c->len = e.data_len; }
            } else if (e.type == 'C' && x->nctl) {
                struct rx_ctl *c = &x->ctl[x->nctl - 1];
                c->status = e.status;
                c->rec_c = rec;
                if (c->in && e.data && e.data_len <= 512) { memcpy(c->data, e.data, e.data_len); c->len = e.data_len; }
            }
            continue;
        }
        if (e.xfer_type != USB_XFER_ISO || (e.endpoint != 0x81 && e.endpoint != 0x82)) continue;
        struct rx_stream *s = &x->s[e.endpoint == 0x82 ? 0 : 1];
        if (e.type == 'S') {
            s->s_urbs++;
            if (++s->in_flight > s->max_in_flight) s->max_in_flight = s->in_flight;
            continue;
        }
        s->in_flight--;
        s->c_urbs++;
        if (e.status == 0) {
            if (s->ok_urbs && rx_us(&e) - s->last_c_us != 2000) s->bad_c_spacing++;
            if (s->ok_urbs && e.start_frame != (s->last_start_frame + 16) % 8192) s->bad_start_frame++;
            s->ok_urbs++;
            s->last_c_us = rx_us(&e);
            s->last_start_frame = e.start_frame;
        }
        if (e.status == -32) s->epipe_urbs++;
        if (e.status == -2) s->enoent_urbs++;
        if (e.status == -108 || e.status == -19) s->gone_urbs++;
        if (e.n_iso != 16) s->bad_desc++;
        for (uint32_t i = 0; i < e.n_iso; i++, s->slots++) {
            const struct usb_iso_packet *d = &e.iso[i];
            if (d->offset != i * 1920) s->bad_desc++;
            if (d->status) s->err_slots++;
            if (d->status == -71) s->proto_slots++;
            if (d->length == 0) { if (!d->status) s->zero++; continue; }
            if (!e.data || d->offset + d->length > e.data_len) { s->bad_desc++; continue; }
            rx_add_pkt(s, e.data + d->offset, d->length, rec);
        }
    }
    cap_pcap_close(r);
    return rc < 0 ? rc : 0;
}

static const uint8_t *rx_pkt_bytes(const struct rx_stream *s, size_t i) { return s->bytes + s->p[i].off; }

/* Reassembles frames from start/end flags and sequence numbers; calls back each complete frame
 * whose packets were all present and in sequence. Returns the number of such frames. */
typedef void (*rx_frame_fn)(void *ctx, uint32_t ts, const uint8_t *frame, size_t len);
static int rx_reassemble(const struct rx_stream *s, int depth, uint8_t *buf, rx_frame_fn fn, void *ctx)
{
    const uint32_t payload = depth ? 1748 : 1908, ppf = depth ? 242 : 162;
    const size_t fbytes = depth ? 422400 : 307200;
    uint8_t hi = depth ? 0x70 : 0x80, want_seq = 0;
    int in_frame = 0, good = 0;
    uint32_t idx = 0;
    for (size_t i = 0; i < s->np; i++) {
        const uint8_t *p = rx_pkt_bytes(s, i);
        uint32_t len = s->p[i].len;
        if (len < 12 || p[0] != 'R' || p[1] != 'B') { in_frame = 0; continue; }
        uint8_t flag = p[3];
        if (flag == (hi | 1)) { in_frame = 1; idx = 0; want_seq = p[5]; }
        if (!in_frame) continue;
        if (p[5] != want_seq || (flag != (hi | 1) && flag != (hi | 2) && flag != (hi | 5)) ||
            (flag == (hi | 5)) != (idx == ppf - 1) || idx >= ppf) { in_frame = 0; continue; }
        uint32_t n = len - 12;
        uint32_t expect = idx == ppf - 1 ? (uint32_t)(fbytes - (ppf - 1) * payload) : payload;
        if (n != expect) { in_frame = 0; continue; }
        memcpy(buf + (size_t)idx * payload, p + 12, n);
        want_seq++;
        if (++idx == ppf) {
            uint32_t ts = avb_le32(p + 8);
            good++;
            if (fn) fn(ctx, ts, buf, fbytes);
            in_frame = 0;
        }
    }
    return good;
}
#endif

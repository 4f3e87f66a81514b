/* SPDX-License-Identifier: Apache-2.0 */
/* cap_synth_iso.c — the isochronous side of a synthetic capture: frame timing on the device clock,
 * packets with their RB headers, URB windows of 16 microframes, and the packet/URB faults.
 * Timing model (docs/capture-format.md 4): 125 µs microframes, one packet per microframe per
 * endpoint, 16 URBs x 16 packets in flight, device clock 7500 ticks per microframe. */
#include <errno.h>
#include <string.h>

#include "capture/cap_synth_int.h"
#include "core/bytes.h"
#include "core/log.h"

/* ------------------------------------------------------------------ frame timing */
static int64_t frame_m(const struct sgen *g, uint32_t f)
{
    uint64_t delta = g->s == CAP_STREAM_DEPTH ? (uint64_t)f * CAP_DEPTH_FRAME_TICKS
                                              : (uint64_t)f * CAP_VIDEO_FRAME_TICKS2 / 2;
    return g->m_start + (int64_t)((delta + CAP_TICKS_PER_UFRAME - 1) / CAP_TICKS_PER_UFRAME);
}
static uint32_t frame_tick(const struct sgen *g, uint32_t f)
{
    uint64_t delta = g->s == CAP_STREAM_DEPTH ? (uint64_t)f * CAP_DEPTH_FRAME_TICKS
                                              : (uint64_t)f * CAP_VIDEO_FRAME_TICKS2 / 2;
    return (uint32_t)(g->tick_start + delta);
}

void cap_iso_frames_on(struct synth *y, struct sgen *g, int64_t t)
{
    g->frames_on = 1;
    g->m_start = (t + FRAME_START_DELAY_US + CAP_UFRAME_US - 1) / CAP_UFRAME_US;
    g->tick_start = (uint64_t)y->cfg->dev_tick0 + (uint64_t)g->m_start * CAP_TICKS_PER_UFRAME;
    g->f = g->p = 0;
    g->f_m = frame_m(g, 0);
    for (unsigned i = 0; i < y->n_specs; i++) {
        const struct cap_fault_spec *sp = &y->specs[i];
        if (sp->kind == CAP_FAULT_UNPLUG && sp->stream == g->s && y->unplug_m < 0 && sp->frame < g->nframes) {
            y->unplug_m = frame_m(g, sp->frame) + sp->packet;
            y->unplug_t = y->unplug_m * CAP_UFRAME_US;
        }
    }
}

/* ------------------------------------------------------------------ packets */
static void advance(struct sgen *g, int64_t t)
{
    if (++g->p < g->ppf) return;
    g->rep->frames_done++;
    if (!g->frame_dirty) g->rep->frames_clean++;
    g->p = 0;
    g->f++;
    g->f_m = frame_m(g, g->f);
    if (g->f >= g->nframes && !g->done) {
        g->done = 1;
        g->done_t = t;
    }
}

static int data_due(const struct sgen *g, int64_t m)
{
    return g->frames_on && g->f < g->nframes && m >= g->f_m;
}

static int begin_packet(struct synth *y, struct sgen *g)
{
    if (g->p != 0) return 0;
    g->rep->frames_started++;
    g->frame_dirty = 0;
    int rc = y->frames(y->frames_ctx, (enum cap_stream)g->s, g->f, g->frame, g->fbytes);
    if (rc < 0) {
        LOG_E("capture", "synth: %s frame %u: the frame source failed (%d)",
              g->s == CAP_STREAM_DEPTH ? "depth" : "video", g->f, rc);
        if (!y->err) y->err = rc;
    }
    return rc;
}

/* Generates the packet of microframe m into slot; returns its length, sets *status. */
static uint32_t gen_packet(struct synth *y, struct sgen *g, int64_t m, uint8_t *slot, int32_t *status, int64_t t)
{
    *status = 0;
    if (!data_due(g, m)) {
        g->rep->zero_length++;
        return 0;
    }
    if (begin_packet(y, g) < 0) return 0;
    uint32_t f = g->f, p = g->p;
    uint32_t plen = p == g->ppf - 1 ? g->last_payload : g->payload;
    uint32_t total = CAP_PKT_HDR_BYTES + plen;
    int lost = 0, bad_magic = 0, bad_flag = 0, burst = 0;
    uint32_t jump = 0, trunc = 0; /* 0: none; else the jump / the delivered length (1: half) */
    for (unsigned i = 0; i < y->n_specs; i++) {
        const struct cap_fault_spec *sp = &y->specs[i];
        if (sp->stream != g->s || sp->frame != f) continue;
        switch (sp->kind) {
        case CAP_FAULT_BURST: if (p >= sp->packet && p - sp->packet < sp->len) burst = 1; break;
        case CAP_FAULT_BAD_MAGIC: if (p == sp->packet) bad_magic = 1; break;
        case CAP_FAULT_BAD_FLAG: if (p == sp->packet) bad_flag = 1; break;
        case CAP_FAULT_SEQ_JUMP: if (p == sp->packet) jump = sp->len ? sp->len : SEQ_JUMP; break;
        case CAP_FAULT_TRUNCATE: if (p == sp->packet) trunc = sp->len >= CAP_PKT_HDR_BYTES ? sp->len : 1; break;
        default: break;
        }
    }
    if (!burst && y->cfg->loss_rate > 0 && (double)(cap_syn_rnd(y) >> 11) * (1.0 / 9007199254740992.0) < y->cfg->loss_rate)
        lost = 1;
    if (jump) {
        g->seq = (uint8_t)(g->seq + jump);
        g->rep->seq_jumps++;
        cap_syn_fault(y, g, CAP_FAULT_SEQ_JUMP, f, p, g->seq, (int32_t)jump);
    }
    uint8_t seq = g->seq++;
    g->rep->data_packets++;
    g->rep->last_seq = seq;
    if (burst || lost || jump || bad_magic || bad_flag || trunc) g->frame_dirty = 1;
    if (burst || lost) {
        g->rep->lost++;
        cap_syn_fault(y, g, burst ? CAP_FAULT_BURST : CAP_FAULT_LOSS, f, p, seq, 0);
        *status = -EPROTO;
        advance(g, t);
        return 0;
    }
    uint32_t ts = frame_tick(g, f);
    slot[0] = 'R';
    slot[1] = bad_magic ? 'X' : 'B';
    slot[2] = 0;
    slot[3] = (uint8_t)(g->flag_hi | (bad_flag ? 3 : p == 0 ? 1 : p == g->ppf - 1 ? 5 : 2));
    slot[4] = 0;
    slot[5] = seq;
    avb_put_be16(slot + 6, (uint16_t)total); /* big-endian packet length, header included */
    avb_put_le32(slot + 8, ts);              /* little-endian device timestamp */
    memcpy(slot + CAP_PKT_HDR_BYTES, g->frame + (size_t)p * g->payload, plen);
    uint32_t len = total;
    if (bad_magic) { g->rep->bad_magic++; cap_syn_fault(y, g, CAP_FAULT_BAD_MAGIC, f, p, seq, 0); }
    if (bad_flag) { g->rep->bad_flag++; cap_syn_fault(y, g, CAP_FAULT_BAD_FLAG, f, p, seq, slot[3]); }
    if (trunc) {
        len = trunc > 1 && trunc < total ? trunc : (total / 2) & ~1u;
        g->rep->truncated++;
        cap_syn_fault(y, g, CAP_FAULT_TRUNCATE, f, p, seq, (int32_t)len);
    }
    g->rep->delivered++;
    advance(g, t);
    return len;
}

/* A packet the device sent while the endpoint was stalled: consumed, never delivered. */
static int stall_packet(struct synth *y, struct sgen *g, int64_t m, int64_t t)
{
    if (!data_due(g, m) || begin_packet(y, g) < 0) return 0;
    g->seq++;
    g->rep->data_packets++;
    g->rep->lost++;
    g->frame_dirty = 1;
    advance(g, t);
    return 1;
}

/* ------------------------------------------------------------------ URBs */
static int64_t completion_t(const struct synth *y, const struct sgen *g)
{
    const struct urb *u = &g->q[g->head];
    if (g->cancelling) return g->cancel_t + 5 * (int64_t)g->cancel_k;
    int64_t t = (u->m0 + CAP_ISO_PKTS_PER_URB) * CAP_UFRAME_US + 10;
    if (y->unplug_m >= 0 && u->m0 + (int64_t)CAP_ISO_PKTS_PER_URB > y->unplug_m) {
        int64_t tu = y->unplug_t + 20 + 3 * (int64_t)y->unplug_k;
        if (tu < t) t = tu;
    }
    return t;
}

int64_t cap_iso_next(const struct synth *y, const struct sgen *g)
{
    if (!g->count) return T_INF;
    if (g->unsent) return g->q[(g->head + g->count - g->unsent) % CAP_ISO_URBS].sub_t;
    return completion_t(y, g);
}

static void push_urb(struct sgen *g, uint64_t id, int64_t m0, int64_t sub_t)
{
    struct urb *u = &g->q[(g->head + g->count) % CAP_ISO_URBS];
    u->id = id;
    u->m0 = m0;
    u->sub_t = sub_t;
    g->count++;
    g->unsent++;
}

static void emit_submit(struct synth *y, struct sgen *g)
{
    struct urb *u = &g->q[(g->head + g->count - g->unsent) % CAP_ISO_URBS];
    struct usb_iso_packet iso[CAP_ISO_PKTS_PER_URB];
    for (unsigned i = 0; i < CAP_ISO_PKTS_PER_URB; i++)
        iso[i] = (struct usb_iso_packet){ 0, i * CAP_ISO_SLOT_BYTES, CAP_ISO_SLOT_BYTES };
    struct usb_event ev = { .urb_id = u->id, .type = 'S', .xfer_type = USB_XFER_ISO, .endpoint = g->ep,
                            .devnum = CAP_DEV_CAMERA, .status = STATUS_INPROGRESS,
                            .length = CAP_ISO_PKTS_PER_URB * CAP_ISO_SLOT_BYTES, .n_iso = CAP_ISO_PKTS_PER_URB,
                            .interval = 1, .xfer_flags = XFER_FLAGS_ISO_IN, .iso = iso };
    cap_syn_write(y, &ev, u->sub_t);
    g->unsent--;
}

static void emit_complete(struct synth *y, struct sgen *g)
{
    struct urb u = g->q[g->head];
    int64_t t = completion_t(y, g);
    struct usb_iso_packet iso[CAP_ISO_PKTS_PER_URB];
    int unplug = !g->cancelling && y->unplug_m >= 0 && u.m0 + (int64_t)CAP_ISO_PKTS_PER_URB > y->unplug_m;
    int32_t status = 0;
    g->cur_record = cap_pcap_written(y->w);
    g->cur_urb = u.id;
    if (!g->cancelling && !unplug && g->frames_on && !g->stall_fired) {
        for (unsigned i = 0; i < y->n_specs; i++)
            if (y->specs[i].kind == CAP_FAULT_STALL && y->specs[i].stream == g->s && g->f >= y->specs[i].frame &&
                y->specs[i].frame < g->nframes) {
                g->stall_fired = 1;
                g->stall_left = y->specs[i].len ? y->specs[i].len : STALL_DEFAULT_URBS;
            }
    }
    int stalled = !g->cancelling && !unplug && g->stall_left > 0;
    uint32_t sf = g->f, sp = g->p;
    uint8_t sseq = g->seq;
    unsigned n_lost = 0;
    uint32_t ext = 0, sum = 0;
    int errs = 0;
    memset(y->urbbuf, 0, CAP_ISO_PKTS_PER_URB * CAP_ISO_SLOT_BYTES);
    for (unsigned i = 0; i < CAP_ISO_PKTS_PER_URB; i++) {
        int64_t m = u.m0 + i;
        uint32_t len = 0;
        int32_t st = 0;
        if (g->cancelling) st = -ENOENT;
        else if (unplug && m >= y->unplug_m) st = y->cfg->unplug_status;
        else if (stalled) { n_lost += (unsigned)stall_packet(y, g, m, t); st = -EPIPE; }
        else len = gen_packet(y, g, m, y->urbbuf + i * CAP_ISO_SLOT_BYTES, &st, t);
        iso[i] = (struct usb_iso_packet){ st, i * CAP_ISO_SLOT_BYTES, len };
        if (st) errs++;
        sum += len;
        if (len) ext = i * CAP_ISO_SLOT_BYTES + len;
    }
    if (g->cancelling) status = -ENOENT;
    else if (unplug) status = y->cfg->unplug_status;
    else if (stalled) {
        status = -EPIPE;
        ext = sum = 0;
        g->stall_left--;
        g->rep->stalled_urbs++;
        cap_syn_fault(y, g, CAP_FAULT_STALL, sf, sp, sseq, (int32_t)n_lost);
    }
    if (unplug && !y->unplug_reported) {
        y->unplug_reported = 1;
        y->rep->unplugged = 1;
        y->rep->unplug_record = g->cur_record;
        cap_syn_fault(y, g, CAP_FAULT_UNPLUG, g->f, g->p, g->seq, status);
    }
    struct usb_event ev = { .urb_id = u.id, .type = 'C', .xfer_type = USB_XFER_ISO, .endpoint = g->ep,
                            .devnum = CAP_DEV_CAMERA, .status = status, .length = sum,
                            .data = ext ? y->urbbuf : NULL, .data_len = ext, .n_iso = CAP_ISO_PKTS_PER_URB,
                            .iso_error_count = errs, .interval = 1, .start_frame = (int32_t)(u.m0 % 8192),
                            .xfer_flags = XFER_FLAGS_ISO_IN, .iso = iso };
    cap_syn_write(y, &ev, t);
    g->rep->urbs++;
    g->head = (g->head + 1) % CAP_ISO_URBS;
    g->count--;
    if (g->cancelling) g->cancel_k++;
    else if (unplug) y->unplug_k++;
    else if (y->unplug_m < 0 || t + RESUBMIT_US <= y->unplug_t) { /* no resubmit once the device left */
        int64_t last_m0 = g->count ? g->q[(g->head + g->count - 1) % CAP_ISO_URBS].m0 : u.m0;
        push_urb(g, u.id, last_m0 + CAP_ISO_PKTS_PER_URB, t + RESUBMIT_US);
    }
}

void cap_iso_submit_all(struct sgen *g, int64_t t)
{
    int64_t m_first = (t + 100 + CAP_UFRAME_US - 1) / CAP_UFRAME_US;
    for (unsigned i = 0; i < CAP_ISO_URBS; i++)
        push_urb(g, URB_ID_ISO + (uint64_t)g->s * 0x40000u + i * 0x4000u,
                 m_first + (int64_t)(i * CAP_ISO_PKTS_PER_URB), t + 5 * (int64_t)i);
    g->submitted = 1;
}

void cap_iso_cancel_all(struct sgen *g, int64_t t)
{
    int64_t ct = t;
    for (unsigned i = 0; i < g->count; i++) {
        int64_t st = g->q[(g->head + i) % CAP_ISO_URBS].sub_t + 1;
        if (st > ct) ct = st;
    }
    g->cancelling = 1;
    g->cancel_t = ct;
}

void cap_iso_emit(struct synth *y, struct sgen *g)
{
    if (g->unsent) emit_submit(y, g);
    else emit_complete(y, g);
}

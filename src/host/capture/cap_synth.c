/* SPDX-License-Identifier: Apache-2.0 */
/* cap_synth.c — plays the control script (cap_synth_ctl.c) and the two isochronous streams
 * against one clock and writes every usbmon record in time order; injects the seeded faults.
 * The isochronous side (packets, URBs, faults on them) is cap_synth_iso.c. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "capture/cap_synth_int.h"
#include "core/bytes.h"
#include "core/log.h"

#define XFER_FLAGS_DIR_IN 0x200u
#define CTL_GAP_US 40              /* between control transfers */
#define STOP_DELAY_US 2000         /* after the last frame, before the stop writes */
#define URB_ID_CONTROL 0xffff88810a3c0000ull /* URB tags look like kernel addresses */
#define UNPLUG_DEFAULT_PACKET 121

static const char *const fault_names[CAP_FAULT_KINDS] = {
    "loss", "burst", "bad_magic", "bad_flag", "seq_jump", "truncate", "stall", "unplug", "replug" };

const char *cap_fault_name(int kind) { return kind >= 0 && kind < CAP_FAULT_KINDS ? fault_names[kind] : "?"; }
int cap_fault_parse(const char *name)
{
    for (int i = 0; i < CAP_FAULT_KINDS; i++)
        if (!strcmp(name, fault_names[i])) return i;
    return -EINVAL;
}
uint32_t cap_pkts_per_frame(enum cap_stream s) { return s == CAP_STREAM_DEPTH ? CAP_DEPTH_PKTS_PER_FRAME : CAP_BAYER_PKTS_PER_FRAME; }
uint32_t cap_pkt_payload(enum cap_stream s) { return (s == CAP_STREAM_DEPTH ? CAP_DEPTH_PKT_BYTES : CAP_VIDEO_PKT_BYTES) - CAP_PKT_HDR_BYTES; }
uint32_t cap_frame_bytes(enum cap_stream s) { return s == CAP_STREAM_DEPTH ? CAP_DEPTH_FRAME_BYTES : CAP_BAYER_FRAME_BYTES; }

void cap_synth_defaults(struct cap_synth_config *c)
{
    memset(c, 0, sizeof *c);
    c->model = CAP_MODEL_1414;
    c->n_kinects = 1;
    c->depth_frames = c->video_frames = 1;
    c->start_sec = 1700000000;    /* 2023-11-14, fixed so that output is reproducible */
    c->dev_tick0 = 0x10000000u;
    c->seed = 1;
    c->unplug_status = -ESHUTDOWN;
}

uint64_t cap_syn_rnd(struct synth *y)
{ /* xorshift64* */
    y->rng ^= y->rng >> 12;
    y->rng ^= y->rng << 25;
    y->rng ^= y->rng >> 27;
    return y->rng * 0x2545F4914F6CDD1Dull;
}

void cap_syn_fault(struct synth *y, struct sgen *g, int kind, uint32_t frame, uint32_t packet, uint8_t seq, int32_t detail)
{
    struct cap_fault_event e = { (uint8_t)kind, g->ep, frame, packet, seq, g->cur_record, g->cur_urb, detail };
    y->rep->faults++;
    if (y->on_fault) y->on_fault(y->fault_ctx, &e);
}

int cap_syn_write(struct synth *y, struct usb_event *ev, int64_t t)
{
    ev->busnum = CAP_BUS;
    t += y->cfg->t0_us;
    if (t > y->rep->t_end_us) y->rep->t_end_us = t;
    ev->ts_sec = y->cfg->start_sec + t / 1000000;
    ev->ts_usec = (int32_t)(t % 1000000);
    int rc = cap_pcap_write(y->w, ev);
    if (rc && !y->err) y->err = rc;
    return rc;
}

/* ------------------------------------------------------------------ control */
static int streams_done(const struct synth *y, int64_t *t)
{
    *t = 0;
    for (int s = 0; s < 2; s++) {
        const struct sgen *g = &y->g[s];
        if (!g->used) continue;
        if (!g->done) return 0;
        if (g->done_t > *t) *t = g->done_t;
    }
    return 1;
}

static int64_t ctl_next(const struct synth *y)
{
    if (y->pending_c) return y->pc_t;
    if (y->ctl_dead || y->ci >= y->ctl->n) return T_INF;
    const struct ctl_step *st = &y->ctl->steps[y->ci];
    int64_t t = y->ctl_t;
    if (st->kind == CTL_WAIT_DONE) {
        int64_t dt;
        if (!streams_done(y, &dt)) return T_INF;
        if (dt + STOP_DELAY_US > t) t = dt + STOP_DELAY_US;
    }
    if (y->unplug_m >= 0 && t > y->unplug_t) return T_INF; /* the device is gone */
    return t;
}

static void emit_ctl(struct synth *y)
{
    const struct ctl_step *st = &y->ctl->steps[y->ci];
    int in = (st->setup[0] & 0x80) != 0;
    uint64_t id = URB_ID_CONTROL + (y->xfers & 1) * 0x300u;
    if (y->pending_c) {
        int gone = y->unplug_m >= 0 && y->pc_t > y->unplug_t;
        struct usb_event ev = { .urb_id = id, .type = 'C', .xfer_type = USB_XFER_CONTROL,
                                .endpoint = in ? 0x80 : 0x00, .devnum = st->devnum,
                                .status = gone ? y->cfg->unplug_status : 0,
                                .length = gone ? 0 : st->len, .data = in && !gone ? st->data : NULL,
                                .data_len = in && !gone ? st->len : 0,
                                .xfer_flags = in ? XFER_FLAGS_DIR_IN : 0 };
        int64_t t = gone ? y->unplug_t + 30 : y->pc_t;
        cap_syn_write(y, &ev, t);
        y->pending_c = 0;
        y->xfers++;
        y->rep->control_pairs++;
        y->ctl_t = t + CTL_GAP_US;
        y->ci++;
        if (gone) y->ctl_dead = 1;
        return;
    }
    int64_t t = ctl_next(y);
    y->ctl_t = t;
    switch (st->kind) {
    case CTL_XFER: {
        uint16_t wlength = avb_le16(st->setup + 6);
        struct usb_event ev = { .urb_id = id, .type = 'S', .xfer_type = USB_XFER_CONTROL,
                                .endpoint = in ? 0x80 : 0x00, .devnum = st->devnum, .status = STATUS_INPROGRESS,
                                .length = wlength, .has_setup = 1, .data = in ? NULL : st->data,
                                .data_len = in ? 0 : st->len, .xfer_flags = in ? XFER_FLAGS_DIR_IN : 0 };
        memcpy(ev.setup, st->setup, 8);
        cap_syn_write(y, &ev, t);
        y->pending_c = 1;
        y->pc_t = t + (in ? 70 : 50);
        return;
    }
    case CTL_SUBMIT: /* the register writes follow the 16 submits */
        cap_iso_submit_all(&y->g[st->stream], t);
        y->ctl_t = t + 5 * CAP_ISO_URBS + CTL_GAP_US;
        break;
    case CTL_FRAMES_ON: cap_iso_frames_on(y, &y->g[st->stream], t); break;
    case CTL_CANCEL: /* libfreenect waits for every cancelled transfer before going on */
        cap_iso_cancel_all(&y->g[st->stream], t);
        y->ctl_t = y->g[st->stream].cancel_t + 5 * CAP_ISO_URBS + CTL_GAP_US;
        break;
    case CTL_WAIT_DONE: break;
    default: break;
    }
    y->ci++;
}

/* ------------------------------------------------------------------ setup and main loop */
static int check_config(const struct cap_synth_config *c, cap_frame_fn frames)
{
    const char *bad = NULL;
    if (!frames) bad = "frames (no frame source)";
    else if (c->model > CAP_MODEL_K4W) bad = "model";
    else if (c->n_kinects < 1 || c->n_kinects > 4) bad = "n_kinects (1..4)";
    else if (!(c->loss_rate >= 0 && c->loss_rate <= 1)) bad = "loss_rate (0..1)";
    else if (c->unplug_status != -ESHUTDOWN && c->unplug_status != -ENODEV) bad = "unplug_status (-ESHUTDOWN or -ENODEV)";
    else if (c->n_faults > CAP_SYNTH_MAX_FAULTS) bad = "n_faults";
    else if (c->serial && (strlen(c->serial) == 0 || strlen(c->serial) > 32)) bad = "serial (1..32 characters)";
    for (unsigned i = 0; !bad && i < c->n_faults; i++)
        if (c->faults[i].kind >= CAP_FAULT_KINDS || c->faults[i].kind == CAP_FAULT_LOSS || c->faults[i].kind == CAP_FAULT_REPLUG || c->faults[i].stream > 1)
            bad = "faults[] (kind or stream)";
    if (bad) {
        LOG_E("capture", "synth: bad config field %s", bad);
        return -EINVAL;
    }
    /* a fault at a frame the capture never reaches would silently not happen */
    static const char *const what[CAP_FAULT_KINDS] = { [CAP_FAULT_BURST] = "burst", [CAP_FAULT_STALL] = "stall",
                                                      [CAP_FAULT_UNPLUG] = "unplug" };
    uint64_t n_random[2] = { 0, 0 };
    for (unsigned i = 0; i < c->n_faults; i++) {
        const struct cap_fault_spec *f = &c->faults[i];
        uint32_t nf = f->stream == CAP_STREAM_DEPTH ? c->depth_frames : c->video_frames;
        const char *sname = f->stream == CAP_STREAM_DEPTH ? "depth" : "video";
        if (f->frame == CAP_SYNTH_RANDOM) { n_random[f->stream]++; continue; }
        if (f->frame >= nf) {
            LOG_E("capture", "synth: %s fault at %s frame %u, but the capture has %u %s frames (0..%u)",
                  what[f->kind] ? what[f->kind] : cap_fault_name(f->kind), sname, f->frame, nf, sname, nf ? nf - 1 : 0);
            return -EINVAL;
        }
    }
    for (int st = 0; st < 2; st++) { /* random faults sit on distinct packets, never a frame's first or last */
        uint32_t nf = st == CAP_STREAM_DEPTH ? c->depth_frames : c->video_frames;
        uint64_t room = (uint64_t)nf * (cap_pkts_per_frame((enum cap_stream)st) - 2);
        if (n_random[st] > room) {
            LOG_E("capture", "synth: %llu random faults on the %s stream, but its %u frames have only %llu packets for them",
                  (unsigned long long)n_random[st], st == CAP_STREAM_DEPTH ? "depth" : "video", nf,
                  (unsigned long long)room);
            return -EINVAL;
        }
    }
    return 0;
}

static void init_stream(struct synth *y, int s, uint32_t nframes, uint8_t *frame)
{
    struct sgen *g = &y->g[s];
    memset(g, 0, sizeof *g);
    g->s = s;
    g->used = nframes > 0;
    g->ep = s == CAP_STREAM_DEPTH ? CAP_EP_DEPTH : CAP_EP_VIDEO;
    g->flag_hi = s == CAP_STREAM_DEPTH ? 0x70 : 0x80; /* stream nibble (docs/reference/kinect-v1-protocol.md#iso-packet-header) */
    g->ppf = cap_pkts_per_frame((enum cap_stream)s);
    g->payload = cap_pkt_payload((enum cap_stream)s);
    g->fbytes = cap_frame_bytes((enum cap_stream)s);
    g->last_payload = g->fbytes - (g->ppf - 1) * g->payload;
    g->nframes = nframes;
    g->seq = y->cfg->seq0[s];
    g->frame = frame;
    g->done = !g->used;
    g->rep = &y->rep->s[s];
}

/* Copies the specs, placing random ones with the PRNG. */
static void resolve_specs(struct synth *y)
{
    const struct cap_synth_config *c = y->cfg;
    y->n_specs = c->n_faults;
    for (unsigned i = 0; i < c->n_faults; i++) {
        struct cap_fault_spec *sp = &y->specs[i];
        *sp = c->faults[i];
        uint32_t nf = sp->stream == CAP_STREAM_DEPTH ? c->depth_frames : c->video_frames;
        uint32_t ppf = cap_pkts_per_frame((enum cap_stream)sp->stream);
        if (sp->frame == CAP_SYNTH_RANDOM) { /* drawn again while the packet already has a fault */
            for (int taken = 1; taken;) {
                sp->frame = nf ? (uint32_t)(cap_syn_rnd(y) % nf) : 0;
                sp->packet = 1 + (uint32_t)(cap_syn_rnd(y) % (ppf - 2));
                taken = 0;
                for (unsigned k = 0; k < i && !taken; k++)
                    taken = y->specs[k].stream == sp->stream && y->specs[k].frame == sp->frame &&
                            y->specs[k].packet == sp->packet && c->faults[k].frame == CAP_SYNTH_RANDOM;
            }
        }
        if (sp->kind == CAP_FAULT_UNPLUG && sp->packet == 0) sp->packet = UNPLUG_DEFAULT_PACKET;
        if (sp->packet >= ppf) sp->packet = ppf - 1;
    }
}

int cap_synth_run(const struct cap_synth_config *cfg, cap_frame_fn frames, void *frames_ctx,
                  struct cap_writer *w, cap_fault_fn on_fault, void *fault_ctx,
                  struct cap_synth_report *rep)
{
    struct cap_synth_report dummy;
    if (!rep) rep = &dummy;
    memset(rep, 0, sizeof *rep);
    int rc = check_config(cfg, frames);
    if (rc) return rc;
    struct synth *y = calloc(1, sizeof *y);
    struct ctl_script *ctl = calloc(1, sizeof *ctl);
    size_t urb_bytes = CAP_ISO_PKTS_PER_URB * CAP_ISO_SLOT_BYTES;
    uint8_t *mem = calloc(1, CAP_DEPTH_FRAME_BYTES + CAP_BAYER_FRAME_BYTES + urb_bytes);
    if (!y || !ctl || !mem) {
        free(y); free(ctl); free(mem);
        return -ENOMEM;
    }
    *y = (struct synth){ .cfg = cfg, .w = w, .rep = rep, .ctl = ctl,
                         .frames = frames, .frames_ctx = frames_ctx, .on_fault = on_fault, .fault_ctx = fault_ctx,
                         .rng = cfg->seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull, /* never zero for xorshift */
                         .urbbuf = mem + CAP_DEPTH_FRAME_BYTES + CAP_BAYER_FRAME_BYTES, .unplug_m = -1 };
    if (!y->rng) y->rng = 1;
    init_stream(y, CAP_STREAM_DEPTH, cfg->depth_frames, mem);
    init_stream(y, CAP_STREAM_VIDEO, cfg->video_frames, mem + CAP_DEPTH_FRAME_BYTES);
    resolve_specs(y);
    uint64_t rec0 = cap_pcap_written(w);
    rc = cap_ctl_build(ctl, cfg);
    if (rc) LOG_E("capture", "synth: control script does not fit (%d)", rc);
    while (!rc && !y->err) {
        int64_t tc = ctl_next(y), t0 = cap_iso_next(y, &y->g[0]), t1 = cap_iso_next(y, &y->g[1]);
        if (tc == T_INF && t0 == T_INF && t1 == T_INF) break;
        if (tc <= t0 && tc <= t1) emit_ctl(y);
        else {
            struct sgen *g = t0 <= t1 ? &y->g[0] : &y->g[1];
            cap_iso_emit(y, g);
        }
    }
    rep->records = cap_pcap_written(w) - rec0;
    if (!rc) rc = y->err;
    free(mem);
    free(ctl);
    free(y);
    return rc;
}

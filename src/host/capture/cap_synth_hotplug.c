/* SPDX-License-Identifier: Apache-2.0 */
/* cap_synth_hotplug.c — captures in which the Kinect leaves and comes back (cap_synth.h,
 * cap_synth_hotplug_run): the run is cut into segments, each a whole cap_synth_run (enumeration,
 * camera open, streams) shifted in time; a segment that is followed by another ends with the
 * device leaving (an unplug), then the "left" and, gap_ms later, the "returned" hot-plug records of
 * every device of the Kinect are written (docs/capture-format.md, "Hot-plug events"). */
#include <errno.h>
#include <string.h>
#include "capture/cap_synth.h"
#include "core/log.h"

#define ENUM_AFTER_RETURN_US 10000 /* the kernel starts enumerating a few ms after the port change */
#define LEFT_AFTER_LAST_US 1000    /* the hub reports the departure after the last failed completion */

struct seg_ctx {
    cap_frame_fn frames;
    void *frames_ctx;
    cap_fault_fn on_fault;
    void *fault_ctx;
    uint32_t offset;               /* frame number of the segment's frame 0 in the whole capture */
};

static int seg_frames(void *ctx, enum cap_stream s, uint32_t index, uint8_t *dst, size_t len)
{
    struct seg_ctx *c = ctx;
    return c->frames(c->frames_ctx, s, index + c->offset, dst, len);
}

static void seg_fault(void *ctx, const struct cap_fault_event *e)
{
    struct seg_ctx *c = ctx;
    if (!c->on_fault) return;
    struct cap_fault_event x = *e;
    x.frame += c->offset;
    c->on_fault(c->fault_ctx, &x);
}

int cap_hotplug_check(const struct cap_synth_config *cfg, const struct cap_hotplug_plan *plan)
{
    if (!plan || !plan->n) return 0;
    uint32_t nf = cfg->depth_frames;
    if (plan->n > CAP_HOTPLUG_MAX) {
        LOG_E("capture", "synth: %u hot-plug cycles, at most %d", plan->n, CAP_HOTPLUG_MAX);
        return -EINVAL;
    }
    if (!nf) { LOG_E("capture", "synth: hot-plug cycles need the depth stream (the device leaves at a depth frame)"); return -EINVAL; }
    if (cfg->n_kinects != 1) { LOG_E("capture", "synth: hot-plug cycles with %u Kinects: only one is supported", cfg->n_kinects); return -EINVAL; }
    for (unsigned i = 0; i < cfg->n_faults; i++)
        if (cfg->faults[i].kind != CAP_FAULT_UNPLUG) {
            LOG_E("capture", "synth: a %s fault with hot-plug cycles: only the loss rate and a final unplug combine with them",
                  cap_fault_name(cfg->faults[i].kind));
            return -EINVAL;
        }
    uint32_t prev = 0;
    for (unsigned i = 0; i < plan->n; i++) {
        const struct cap_hotplug_cycle *c = &plan->c[i];
        if (c->frame + 1 >= nf) {
            LOG_E("capture", "synth: hot-plug cycle %u: frame %u, but the capture has %u depth frames and the device must "
                  "leave before the last one (0..%u)", i + 1, c->frame, nf, nf >= 2 ? nf - 2 : 0);
            return -EINVAL;
        }
        if (i && c->frame <= prev) {
            LOG_E("capture", "synth: hot-plug cycle %u: frame %u is not after the previous cycle's frame %u", i + 1, c->frame, prev);
            return -EINVAL;
        }
        if (c->packet >= CAP_DEPTH_PKTS_PER_FRAME) {
            LOG_E("capture", "synth: hot-plug cycle %u: packet %u, a depth frame has packets 0..%u", i + 1, c->packet,
                  CAP_DEPTH_PKTS_PER_FRAME - 1);
            return -EINVAL;
        }
        if (c->gap_ms < 1 || c->gap_ms > CAP_HOTPLUG_GAP_MAX_MS) {
            LOG_E("capture", "synth: hot-plug cycle %u: gap %u ms, want 1..%u ms", i + 1, c->gap_ms, CAP_HOTPLUG_GAP_MAX_MS);
            return -EINVAL;
        }
        prev = c->frame;
    }
    for (unsigned i = 0; i < cfg->n_faults; i++)
        if (cfg->faults[i].frame <= prev) {
            LOG_E("capture", "synth: the final unplug at frame %u is not after the last hot-plug cycle (frame %u)",
                  cfg->faults[i].frame, prev);
            return -EINVAL;
        }
    return 0;
}

static int write_marker(struct cap_writer *w, const struct cap_synth_config *cfg, uint8_t devnum, uint64_t id, int64_t t)
{
    struct usb_event ev;
    memset(&ev, 0, sizeof ev);
    ev.urb_id = id;
    ev.type = 'C';
    ev.xfer_type = USB_XFER_CONTROL;
    ev.endpoint = 0;
    ev.devnum = devnum;
    ev.busnum = CAP_BUS;
    ev.status = id == CAP_HOTPLUG_ID_LEFT ? -ENODEV : 0;
    ev.ts_sec = cfg->start_sec + t / 1000000;
    ev.ts_usec = (int32_t)(t % 1000000);
    return cap_pcap_write(w, &ev);
}

/* The devices of Kinect 0 (docs/capture-format.md 3: motor on a 1414 only, audio, camera). */
static int write_markers(struct cap_writer *w, const struct cap_synth_config *cfg, uint64_t id, int64_t t)
{
    int r = 0;
    if (cfg->model == CAP_MODEL_1414) r = write_marker(w, cfg, CAP_DEV_MOTOR, id, t);
    if (!r) r = write_marker(w, cfg, CAP_DEV_AUDIO, id, t);
    if (!r) r = write_marker(w, cfg, CAP_DEV_CAMERA, id, t);
    return r;
}

static void add_report(struct cap_synth_report *to, const struct cap_synth_report *r)
{
    for (int s = 0; s < 2; s++) {
        struct cap_stream_report *a = &to->s[s];
        const struct cap_stream_report *b = &r->s[s];
        a->frames_started += b->frames_started; a->frames_done += b->frames_done; a->frames_clean += b->frames_clean;
        a->data_packets += b->data_packets; a->delivered += b->delivered; a->zero_length += b->zero_length;
        a->urbs += b->urbs; a->lost += b->lost; a->bad_magic += b->bad_magic; a->bad_flag += b->bad_flag;
        a->seq_jumps += b->seq_jumps; a->truncated += b->truncated; a->stalled_urbs += b->stalled_urbs;
        a->last_seq = b->last_seq;
    }
    to->records += r->records;
    to->control_pairs += r->control_pairs;
    to->faults += r->faults;
    to->unplugged = r->unplugged;
    if (r->unplugged) to->unplug_record = r->unplug_record;
    to->t_end_us = r->t_end_us;
}

int cap_synth_hotplug_run(const struct cap_synth_config *cfg, const struct cap_hotplug_plan *plan, cap_frame_fn frames,
                          void *frames_ctx, struct cap_writer *w, cap_fault_fn on_fault, void *fault_ctx,
                          struct cap_synth_report *rep)
{
    if (!plan || !plan->n) return cap_synth_run(cfg, frames, frames_ctx, w, on_fault, fault_ctx, rep);
    int rc = cap_hotplug_check(cfg, plan);
    if (rc) return rc;
    static struct cap_synth_config seg; /* large (the fault table): not on the stack */
    struct cap_synth_report total, one;
    memset(&total, 0, sizeof total);
    struct seg_ctx sc = { frames, frames_ctx, on_fault, fault_ctx, 0 };
    int64_t t = cfg->t0_us;
    uint32_t first = 0;
    for (unsigned k = 0; k <= plan->n && !rc; k++) {
        uint32_t last = k < plan->n ? plan->c[k].frame : cfg->depth_frames - 1; /* inclusive */
        seg = *cfg;
        seg.t0_us = t;
        seg.seed = cfg->seed + k;
        seg.depth_frames = last - first + 1;
        seg.video_frames = cfg->video_frames ? seg.depth_frames : 0;
        seg.n_faults = 0;
        if (k < plan->n)
            seg.faults[seg.n_faults++] = (struct cap_fault_spec){ CAP_FAULT_UNPLUG, CAP_STREAM_DEPTH, last - first, plan->c[k].packet, 0 };
        else
            for (unsigned i = 0; i < cfg->n_faults; i++) {
                seg.faults[seg.n_faults] = cfg->faults[i];
                seg.faults[seg.n_faults++].frame -= first;
            }
        sc.offset = first;
        rc = cap_synth_run(&seg, seg_frames, &sc, w, seg_fault, &sc, &one);
        if (rc) break;
        add_report(&total, &one);
        if (k == plan->n) break;
        int64_t t_left = one.t_end_us + LEFT_AFTER_LAST_US;
        int64_t t_back = t_left + (int64_t)plan->c[k].gap_ms * 1000;
        rc = write_markers(w, cfg, CAP_HOTPLUG_ID_LEFT, t_left);
        uint64_t rec = cap_pcap_written(w);
        if (!rc) rc = write_markers(w, cfg, CAP_HOTPLUG_ID_RETURNED, t_back);
        total.records += cfg->model == CAP_MODEL_1414 ? 6 : 4;
        total.replugs++;
        total.faults++;
        if (on_fault) {
            struct cap_fault_event e = { CAP_FAULT_REPLUG, 0, last, plan->c[k].packet, 0, rec + (cfg->model == CAP_MODEL_1414 ? 2 : 1),
                                         CAP_HOTPLUG_ID_RETURNED, (int32_t)plan->c[k].gap_ms };
            on_fault(fault_ctx, &e);
        }
        t = t_back + ENUM_AFTER_RETURN_US;
        first = last + 1;
    }
    if (rep) *rep = total;
    return rc;
}

/* SPDX-License-Identifier: Apache-2.0 */
/* cap_synth.h — synthesises a usbmon pcap capture of a Kinect v1 from frames: enumeration
 * descriptors, the camera open commands (with a real 1414's calibration), the depth and Bayer stream
 * starts and the isochronous traffic exactly as the device packetises it, plus seeded faults.
 * What the file contains, record by record: docs/capture-format.md.
 *
 *   struct cap_synth_config c; cap_synth_defaults(&c); c.depth_frames = c.video_frames = 3;
 *   cap_pcap_create("s.pcap", 0, &w); cap_synth_run(&c, my_frames, ctx, w, NULL, NULL, &rep);
 *   cap_pcap_finish(w);
 *
 * Streaming: only one frame per stream and one URB buffer live in memory (about 760 kB allocated
 * per run); records go straight to the writer. Deterministic: same config and frames, same bytes.
 * Limits: one Kinect streams (others are only enumerated); 640x480 11-bit depth and Bayer only;
 * CAP_SYNTH_MAX_FAULTS explicit fault specs. Not for the real-time loop (tool and test code). */
#ifndef AVB_CAP_SYNTH_H
#define AVB_CAP_SYNTH_H
#include <stddef.h>
#include <stdint.h>
#include "capture/cap_pcap.h"

/* Frame and packet geometry (docs/reference/kinect-v1-protocol.md#frame-sizes-and-packet-counts).
 * The synthesiser keeps its own copy of every Kinect wire fact (these, the descriptors, opcodes and
 * registers in cap_synth_ctl.c, the packet header in cap_synth_iso.c) on purpose, independent of
 * drivers/kinect/kin_wire.h, so that its traffic is a test oracle a mistake in the driver's table
 * cannot also creep into. */
#define CAP_FRAME_W 640
#define CAP_FRAME_H 480
#define CAP_DEPTH_FRAME_BYTES 422400u /* 640*480*11/8 */
#define CAP_BAYER_FRAME_BYTES 307200u /* 640*480 */
#define CAP_PKT_HDR_BYTES 12u
#define CAP_DEPTH_PKT_BYTES 1760u     /* LF DEPTH_PKTSIZE */
#define CAP_VIDEO_PKT_BYTES 1920u     /* LF VIDEO_PKTSIZE */
#define CAP_DEPTH_PKTS_PER_FRAME 242u /* ceil(422400 / 1748) */
#define CAP_BAYER_PKTS_PER_FRAME 162u /* ceil(307200 / 1908) */
#define CAP_ISO_SLOT_BYTES 1920u      /* libusb buffer stride per packet (max iso packet size) */
#define CAP_ISO_PKTS_PER_URB 16u      /* LF Linux: 16 transfers x 16 packets */
#define CAP_ISO_URBS 16u
#define CAP_UFRAME_US 125             /* USB 2.0 microframe */
#define CAP_TICKS_PER_UFRAME 7500u    /* assumed 60 MHz device clock */
#define CAP_DEPTH_FRAME_TICKS 2002155u  /* measured depth frame delta (docs/reference/kinect-v1-protocol.md#timestamps) */
#define CAP_VIDEO_FRAME_TICKS2 4000575u /* twice the RGB delta: 2000287/2000288 alternate */
#define CAP_EP_VIDEO 0x81
#define CAP_EP_DEPTH 0x82
#define CAP_BUS 1
#define CAP_DEV_MOTOR 3               /* device addresses of Kinect 0; Kinect k adds 3k */
#define CAP_DEV_AUDIO 4
#define CAP_DEV_CAMERA 5
#define CAP_SYNTH_MAX_FAULTS 256
#define CAP_SYNTH_RANDOM 0xFFFFFFFFu  /* fault spec frame: a seeded random position */

enum cap_model { CAP_MODEL_1414, CAP_MODEL_1473, CAP_MODEL_K4W };
enum cap_stream { CAP_STREAM_DEPTH = 0, CAP_STREAM_VIDEO = 1 };
enum cap_fault_kind {
    CAP_FAULT_LOSS, CAP_FAULT_BURST, CAP_FAULT_BAD_MAGIC, CAP_FAULT_BAD_FLAG, CAP_FAULT_SEQ_JUMP,
    CAP_FAULT_TRUNCATE, CAP_FAULT_STALL, CAP_FAULT_UNPLUG, CAP_FAULT_REPLUG, CAP_FAULT_KINDS
};

/* One explicit fault. frame == CAP_SYNTH_RANDOM: a seeded random frame and packet (1..n-2).
 * len: burst = lost packets, stall = stalled URBs (0 means 8). Unplug: packet
 * index in the frame at which the device leaves (the stream field names the frame's stream).
 * seq_jump: len = the jump (0 means 3); truncate: len = delivered bytes (>= 12, else half). */
struct cap_fault_spec {
    uint8_t kind;   /* enum cap_fault_kind */
    uint8_t stream; /* enum cap_stream */
    uint32_t frame;
    uint32_t packet;
    uint32_t len;
};

struct cap_synth_config {
    enum cap_model model;
    const char *serial;       /* NULL: "A00366A08792039A" (made up, 1414-shaped) */
    unsigned n_kinects;       /* 1..4 enumerated; only Kinect 0 streams */
    uint32_t depth_frames;    /* 0: depth stream not started */
    uint32_t video_frames;    /* 0: video stream not started */
    int64_t start_sec;        /* wall clock of the first record */
    uint32_t dev_tick0;       /* device clock at microframe 0 (set near 2^32 to test the wrap) */
    uint8_t seq0[2];          /* first sequence number per stream */
    uint64_t seed;
    double loss_rate;         /* independent loss probability per data packet, both streams */
    int unplug_status;        /* -ESHUTDOWN (default) or -ENODEV */
    int64_t t0_us;            /* every record's time is start_sec + t0_us + its own offset (hot-plug segments) */
    unsigned n_faults;
    struct cap_fault_spec faults[CAP_SYNTH_MAX_FAULTS];
};

/* What one fault did (also written as a sidecar line by `avatarbox synth`). */
struct cap_fault_event {
    uint8_t kind;
    uint8_t endpoint;
    uint32_t frame, packet; /* position in the stream (packet index in its frame) */
    uint8_t seq;            /* sequence number the device used for it */
    uint64_t record;        /* 0-based pcap record index of the 'C' showing it */
    uint64_t urb_id;
    int32_t detail;         /* truncate: new length; seq_jump: the jump; stall: packets lost;
                               bad_flag: the flag byte; unplug: the status; replug: the gap in ms;
                               else 0 */
};
typedef void (*cap_fault_fn)(void *ctx, const struct cap_fault_event *e);

/* Fills dst (CAP_DEPTH_FRAME_BYTES packed 11-bit, or CAP_BAYER_FRAME_BYTES GRBG) with frame
 * `index` of the stream; returns 0 or -errno (the run stops with it). */
typedef int (*cap_frame_fn)(void *ctx, enum cap_stream s, uint32_t index, uint8_t *dst, size_t len);

struct cap_stream_report {
    uint32_t frames_started, frames_done, frames_clean; /* clean: every packet delivered intact */
    uint64_t data_packets;  /* packets the device sent, lost ones included */
    uint64_t delivered;     /* data packets with a nonzero length in the capture */
    uint64_t zero_length;   /* idle microframes */
    uint64_t urbs;          /* 'C' records on the endpoint */
    uint64_t lost, bad_magic, bad_flag, seq_jumps, truncated, stalled_urbs;
    uint8_t last_seq;       /* sequence number of the last data packet */
};
struct cap_synth_report {
    struct cap_stream_report s[2];
    uint64_t records, control_pairs, faults;
    int unplugged;
    uint64_t unplug_record;
    int64_t t_end_us;       /* time of the last record written, from start_sec (t0_us included) */
    unsigned replugs;       /* hot-plug cycles written (cap_synth_hotplug_run) */
};

/* Real calibration of a model 1414 (values, source: cap_synth_ctl.c). */
struct cap_kinect_calib {
    int32_t reg[29];        /* freenect_reg_info order: dx_center, ax, bx, ... dydydy_start */
    uint16_t pad[3];        /* start_lines, end_lines, cropping_lines */
    float zero_plane[4];    /* dcmos_emitter_dist cm, dcmos_rcmos_dist cm, ZPD mm, ZPPS mm */
    uint16_t const_shift;
};
extern const struct cap_kinect_calib cap_kinect_1414_calib;

void cap_synth_defaults(struct cap_synth_config *c);
/* Writes the whole capture into w. on_fault may be NULL. Returns 0 or -errno (-EINVAL: bad config,
 * logged with the field). */
int cap_synth_run(const struct cap_synth_config *cfg, cap_frame_fn frames, void *frames_ctx,
                  struct cap_writer *w, cap_fault_fn on_fault, void *fault_ctx,
                  struct cap_synth_report *rep);
/* Hot-plug cycles (cap_synth_hotplug.c). Cycle i: the device leaves at packet `packet` (0 = 121) of
 * depth frame `frame` (-ESHUTDOWN/-ENODEV completions as for an unplug), then the capture shows a
 * "left" hot-plug record for each device of the Kinect (docs/capture-format.md, "Hot-plug events"),
 * `gap_ms` later a "returned" record for each, and then what a real replug shows: the enumeration
 * descriptors again, the camera open commands, the stream starts and frames frame + 1, frame + 2...
 * (the device restarts its sequence numbers and clock). Frames strictly increase over the cycles and
 * the last one leaves at least one frame after it. Only cfg's loss rate and an unplug after the last
 * cycle (a final departure: the device does not come back) combine with cycles; one Kinect. */
#define CAP_HOTPLUG_MAX 1000
#define CAP_HOTPLUG_GAP_MAX_MS 600000u
struct cap_hotplug_cycle { uint32_t frame, packet, gap_ms; };
struct cap_hotplug_plan {
    unsigned n;
    struct cap_hotplug_cycle c[CAP_HOTPLUG_MAX];
};
/* Checks the plan against cfg: 0, or -EINVAL with a message naming the cycle and the field. */
int cap_hotplug_check(const struct cap_synth_config *cfg, const struct cap_hotplug_plan *plan);
/* cap_synth_run in plan->n + 1 segments with the hot-plug records between them (plan->n == 0: the
 * same as cap_synth_run). Fault events carry frame numbers of the whole capture; every cycle also
 * reports a CAP_FAULT_REPLUG event (record = the "returned" record, detail = gap_ms). */
int cap_synth_hotplug_run(const struct cap_synth_config *cfg, const struct cap_hotplug_plan *plan, cap_frame_fn frames,
                          void *frames_ctx, struct cap_writer *w, cap_fault_fn on_fault, void *fault_ctx,
                          struct cap_synth_report *rep);
const char *cap_fault_name(int kind);
int cap_fault_parse(const char *name); /* kind or -EINVAL */
/* Packet geometry per stream. */
uint32_t cap_pkts_per_frame(enum cap_stream s);
uint32_t cap_pkt_payload(enum cap_stream s); /* 1748 or 1908 */
uint32_t cap_frame_bytes(enum cap_stream s);
#endif

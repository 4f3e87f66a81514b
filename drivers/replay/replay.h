/* SPDX-License-Identifier: Apache-2.0 */
/* replay.h — internal contract of the USB replay shim build/libusb-replay.so (see docs/replay.md).
 *
 * The shim is a libusb-1.0 (1.0.26 ABI) that answers from a usbmon capture instead of a bus:
 *   LD_PRELOAD=build/libusb-replay.so AVATARBOX_REPLAY=capture.pcap program
 * Three parts share one state `rp` (one mutex, rp.lock, guards all of it):
 *   replay_index.c  reads the capture once at libusb_init (one pass over the record headers, the
 *                   arrays grown as it goes and trimmed to size at the end) into devices, control
 *                   exchanges, GM commands and iso packets;
 *   replay_answer.c answers control/bulk requests like the device (GM tag rewrite, 0x16 matching,
 *                   stream start registers, motor defaults, descriptors);
 *   replay_xfer.c   async transfers, the event loop, pacing and the stats file;
 *   replay_guard.c  the streams' read windows on the capture file;
 *   replay_usb.c    the remaining libusb API (context, listing, handles, descriptors);
 *   replay_hotplug.c devices that leave and come back (hot-plug records of the capture).
 * Nothing is allocated after init except what a client asks for (libusb_alloc_transfer, and the
 * config-descriptor/device-list calls return static storage).
 * Limits (static tables; a capture beyond them is refused with a message naming the file):
 * RP_MAX_DEVS devices incl. one synthesised root hub per bus, RP_MAX_IFACES interfaces x
 * RP_MAX_ALTS alternate settings x RP_MAX_EPS endpoints, RP_MAX_STREAMS iso IN endpoints per device,
 * string indexes < RP_MAX_STRINGS, RP_MAX_HANDLES open handles. */
#ifndef AVB_REPLAY_H
#define AVB_REPLAY_H
#include <libusb.h>
#include <pthread.h>
#include <stdint.h>
#include "capture/cap_pcap.h"
#include "core/arena.h"
#include "core/bytes.h"
#include "core/clock.h"
#include "kinect/kin_wire.h" /* the Kinect wire facts, shared with the driver */

#define RP_MAX_DEVS 32     /* 24 recorded (a usbmon0 capture holds every bus; more are ignored) + 8 synthesised */
#define RP_MAX_IFACES 4
#define RP_MAX_ALTS 2
#define RP_MAX_EPS 4
#define RP_MAX_STREAMS 4
#define RP_MAX_STRINGS 8
#define RP_MAX_STRLEN 128
#define RP_MAX_HANDLES 32
#define RP_MAX_CONFIG 512  /* bytes of a raw configuration descriptor (the Kinect's is < 100) */
#define RP_REPLY_MAX KIN_CMD_RPL_WLENGTH /* the GM reply read is wLength 0x200 */
#define RP_BULK_REPLY KIN_ALT_STATE_BYTES /* largest reply of the audio-device motor protocol: the state */

/* One recorded iso packet, in capture order for its endpoint. */
struct rp_pkt {
    uint64_t off;         /* file offset of its bytes in the capture (read through the stream's window) */
    int64_t ts_us;        /* usbmon timestamp of the completion that carried it */
    uint32_t len;         /* actual length */
    int16_t status;       /* per-packet status, -errno */
    int16_t urb_status;   /* the completion's status: 0, -EPIPE (stall), -ESHUTDOWN/-ENODEV (gone) */
    uint32_t record;      /* 0-based pcap record index of that completion (messages) */
};

/* A stream's view of the capture file: RP_WINDOW_BYTES of it read (pread) into a buffer of the
 * stream's own (carved from the index arena at init) and refilled as the stream advances, so a
 * replay's resident memory is the index and these buffers, whatever the capture's size. pread, not
 * a sliding mapping: mapping each page of a 345 MB capture once per stream cost ~1 ms of CPU per
 * frame pair in page-table work (measured against the whole-file mapping, whose pages were all
 * mapped by the index at init), copying it costs a fraction of that; and a file that shrinks
 * under the replay gives a short read, never SIGBUS. A packet is at most RP_WINDOW_BYTES. */
#define RP_WINDOW_BYTES (256u << 10)
struct rp_window { uint8_t *buf; uint64_t off; size_t len; };

/* The streams of a capture are interleaved in the file (a depth completion, a video one, ...), so
 * a window of each stream's own reads every byte of the file once per stream. The ring reads it
 * once for all of them: RP_RING_BYTES of the file, file offset f at buf[f % RP_RING_BYTES], the
 * bytes [lo, hi) valid, extended RP_RING_STEP at a time (pread) as the leading stream needs them,
 * as long as that keeps the next packet of every other active stream that it holds (replay_xfer.c
 * fills the streams of a device in turns, one transfer each, so they stay close). A stream that
 * cannot use it (far behind or ahead of the others, a packet larger than RP_WINDOW_BYTES) reads
 * through its own window as before. A packet that wraps the ring's end is copied into the
 * stream's window (two pieces). Only captures with two or more iso streams get a ring. Example:
 * depth and video side by side in the 254 MB loop-310 capture: about 1000 reads of 256 KiB for the
 * whole replay instead of about 2000 (each stream's window read the other's bytes too). Packets
 * due many at once (SPEED=0) are mostly read straight into the transfers instead (replay_xfer.c,
 * "reading ahead"); the ring serves the rest, e.g. a replay at the recorded pace. */
#define RP_RING_BYTES (1u << 20)
#define RP_RING_STEP (256u << 10)
struct rp_ring { uint8_t *buf; uint64_t lo, hi; };

struct rp_xfer;
struct rp_queue { struct rp_xfer *head, *tail; int n; };

struct rp_stream {
    uint8_t ep;
    struct rp_pkt *pkt;
    uint32_t n, pos;
    uint32_t ix_cap;           /* pkt entries mapped (a mapping of its own, replay_index.c) */
    int active, ended;
    int64_t cap_base_us;       /* capture time mapped to wall_base_ns */
    uint64_t wall_base_ns, last_due_ns;
    struct rp_queue q;         /* submitted transfers, filled in order */
    struct rp_window win;      /* the part of the capture its next packets are read from */
    uint64_t st_packets, st_bytes, st_frames, st_loops;
    int shrunk;                /* the capture shrank under this stream: it ended at the first lost packet */
    uint32_t pre_first, pre_pos, pre_n; /* this pass's packets read ahead into their slots (replay_xfer.c) */
    /* indexing: timestamp discontinuities (clock steps while recording) are bridged */
    int64_t ix_last_us, ix_off_us, ix_step_us;
    uint32_t ix_jumps;
};

/* A recorded control (or bulk/interrupt IN) exchange. */
struct rp_ctl {
    uint8_t setup[8];
    uint8_t ep;                /* 0 for control; bulk/interrupt endpoint otherwise */
    uint8_t xfer_type;         /* enum usb_xfer_type */
    uint8_t is_gm;             /* GM command or RB reply: answered through rp_gm instead */
    uint8_t used;
    const uint8_t *out; uint32_t out_len;
    const uint8_t *in;  uint32_t in_len;
    int32_t status;            /* completion status, -errno; 1 while the completion is missing */
};

/* A recorded camera command with its reply. */
struct rp_gm {
    uint16_t cmd, tag, plen, rlen;
    const uint8_t *payload, *reply;
    int32_t out_status, in_status;
    uint8_t has_reply, used;
};

enum rp_kind { RP_KIND_OTHER, RP_KIND_HUB, RP_KIND_CAMERA, RP_KIND_MOTOR, RP_KIND_AUDIO };

struct libusb_device {
    int idx, kind, synthetic;
    uint16_t bus;
    uint8_t addr, port;
    struct libusb_device *parent;
    struct libusb_device_descriptor desc;
    int have_desc;
    uint8_t raw_config[RP_MAX_CONFIG];
    uint16_t raw_config_len;
    struct libusb_config_descriptor cfg;
    struct libusb_interface ifs[RP_MAX_IFACES];
    struct libusb_interface_descriptor alts[RP_MAX_IFACES][RP_MAX_ALTS];
    struct libusb_endpoint_descriptor eps[RP_MAX_IFACES][RP_MAX_ALTS][RP_MAX_EPS];
    char str[RP_MAX_STRINGS][RP_MAX_STRLEN];
    /* capture index */
    struct rp_ctl *ctl; uint32_t n_ctl;
    struct rp_gm *gm; uint32_t n_gm;
    uint32_t ix_ctl_cap, ix_gm_cap; /* indexing: entries allocated */
    struct rp_stream streams[RP_MAX_STREAMS]; int n_streams;
    int gone_recorded;
    /* live state */
    int gone;
    int reply_state;           /* 0 none pending, 1 reply pending, -1 stall pending */
    uint16_t reply_len;
    uint8_t reply[RP_REPLY_MAX];
    int16_t tilt_half_deg;
    uint8_t led;
    uint8_t bulk_q[2][RP_BULK_REPLY];  /* 1473/K4W motor protocol: default replies queued by an OUT */
    uint16_t bulk_len[2];
    uint8_t bulk_n, bulk_head;
    uint32_t reply_tag;                /* tag of the last motor-protocol command */
    uint32_t claimed;
    int alt[RP_MAX_IFACES];
};

struct libusb_device_handle { struct libusb_device *dev; int used; uint32_t claimed; };
struct libusb_context { int magic; };

struct rp_stats {
    uint64_t gm_matched, gm_unmatched, ctl_matched, ctl_default, ctl_unmatched;
    uint64_t transfers, cancelled, stalls, no_device, timeouts, callbacks;
};

struct rp_state {
    pthread_mutex_t lock;
    pthread_cond_t cond;       /* CLOCK_MONOTONIC; broadcast on every state change */
    int refs, loaded, interrupt, cond_ready;
    int event_fd;              /* eventfd, readable while callbacks are pending (libusb_get_pollfds) */
    int event_armed;           /* event_fd written since it was last drained (one write, not one per transfer) */
    char path[1024];
    char stats_path[1024];
    uint32_t speed_q16;        /* 65536 = recorded pace, 0 = as fast as taken; 131072 = twice */
    int loop;
    struct cap_reader *cap;    /* while indexing (window mode) */
    int fd;                    /* the capture, for the streams' windows; -1 when not loaded */
    uint64_t size;             /* the capture's size when it was indexed */
    void *mem;
    struct avb_arena arena;
    struct rp_ring ring;       /* the streams' shared view of the capture (carved from arena) */
    struct libusb_device devs[RP_MAX_DEVS];
    int n_devs;
    struct libusb_device *list[RP_MAX_DEVS + 1];
    struct libusb_device_handle handles[RP_MAX_HANDLES];
    struct rp_queue done;      /* completed, callbacks pending (run by handle_events) */
    struct rp_queue waiting;   /* submitted, no data source (bulk IN, unknown endpoint) */
    struct rp_stats st;
    struct libusb_context ctx;
};

extern struct rp_state rp;

/* replay_guard.c */
/* The capture bytes [off, off + len) through window w (rp.fd), refilled when it does not hold
 * them; NULL when they are no longer in the file (it shrank under the replay: warned by the
 * caller) or a read fails (logged). rp_window_drop forgets what it holds. */
const uint8_t *rp_window_at(struct rp_window *w, uint64_t off, uint32_t len);
void rp_window_drop(struct rp_window *w);
/* Stream s's packet bytes [off, off + len) (len >= 1): through the shared ring (rp.ring) where it
 * can, else through s->win; NULL as rp_window_at. rp_ring_drop forgets what the ring holds. */
const uint8_t *rp_stream_bytes(struct rp_stream *s, uint64_t off, uint32_t len);
void rp_ring_drop(void);
/* Timestamp discontinuities bridged by the index: a jump forward of more than RP_TS_JUMP_US or
 * back by more than RP_TS_BACK_US between two completions of one endpoint (which completes every
 * 2 ms while it streams) is a clock step while recording. */
#define RP_TS_JUMP_US 10000000ll
#define RP_TS_BACK_US 1000ll

/* replay_index.c: loads rp.path (env already parsed). 0 or -errno, the reason logged with the file. */
int rp_index_load(void);
void rp_index_unload(void);
/* Builds the libusb config structs of d from d->raw_config. 0 or -EINVAL. */
int rp_parse_config(struct libusb_device *d);
/* replay_devs.c: descriptors/defaults, root hubs, synthesised motor, parents, the sorted list. */
int rp_finalize_devices(void);

/* replay_answer.c, called with rp.lock held. Returns bytes transferred or a LIBUSB_ERROR_*. */
int rp_answer_control(struct libusb_device *d, const uint8_t setup[8], uint8_t *data);
int rp_answer_bulk(struct libusb_device *d, uint8_t ep, uint8_t *data, int len, int *done);

/* replay_xfer.c, called with rp.lock held. */
void rp_stream_set(struct libusb_device *d, uint8_t ep, int on);
void rp_device_gone(struct libusb_device *d);
void rp_write_stats(void);
void rp_xfer_reset(void);
void rp_signal(void);      /* makes event_fd readable */
int rp_ms_errno_to_status(int err); /* -errno of a completion -> enum libusb_transfer_status */

/* replay_hotplug.c, called with rp.lock held (docs/replay.md, "Hot-plug"). */
#define RP_HP_MAX 4096     /* hot-plug records kept from a capture (more are warned and ignored) */
void rp_hp_reset(void);
/* Indexing: remembers e when it is a hot-plug record; returns its cap_hotplug_kind (0: not one). */
int rp_hp_index(const struct usb_event *e, int64_t ts_us, uint32_t record);
/* After rp_device_gone for the completion p: schedules the return of every device that left. */
void rp_hp_left(const struct rp_pkt *p, uint64_t now);
/* Brings back the devices whose return is due; lowers *wake (may be NULL) to the next one. */
void rp_hp_tick(uint64_t now, uint64_t *wake);
/* Handle generations: a handle opened before its device left stays dead after the return. */
void rp_hp_opened(const struct libusb_device_handle *h);
int rp_hp_stale(const struct libusb_device_handle *h);
int rp_hp_write_stats(char *b, int n, int cap);
/* AVATARBOX_REPLAY_REOPEN (docs/replay.md): 0 or -EINVAL (logged); the faults of the reopen after a
 * return: LIBUSB_ERROR_BUSY for a claim, NO_MEM / IO for an iso submit, or 0. */
int rp_hp_parse_env(void);
int rp_hp_claim_fault(const struct libusb_device *d);
int rp_hp_submit_fault(const struct libusb_device *d);
#endif

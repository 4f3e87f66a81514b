/* SPDX-License-Identifier: Apache-2.0 */
/* kinect.h — the Kinect v1 driver (prefix kin_): discovery, command channel, open sequence, streams,
 * frame pools, unpackers, depth->mm and registration, motor/LED/accelerometer. Protocol facts:
 * docs/reference/kinect-v1-protocol.md (the numbers themselves: kinect/kin_wire.h), summarised in
 * docs/kinect-driver.md.
 *
 * Threads: kin_open/kin_start/kin_stop/motor calls run on the control thread; kin_poll() runs USB
 * events (and so the packet state machine, kin_stream.h) on the event thread; kin_frame_get/release
 * run on one consumer thread; kin_stats() may be called from one other thread (triple buffer).
 * Memory: everything comes from the arena given to kin_open (iso buffers, frame slots, rings,
 * registration tables); nothing is allocated per packet or per frame. Frame payload is copied once
 * (iso packet -> frame slot).
 * Errors: 0 or -errno, logged once with the field that is wrong (module "kinect").
 * Limits: one depth and one video stream per device; colour/IR/UYVY share endpoint 0x81 (one at a
 * time); at most KIN_MAX_PKTS packets and KIN_MAX_ROWS rows per frame. */
#ifndef AVB_KINECT_H
#define AVB_KINECT_H
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"
#include "kinect/kin_wire.h" /* USB ids, opcodes, registers, packet header: the wire facts */
#include "usb/usb.h"

#define KIN_MAX_DEVICES 8
#define KIN_SERIAL_LEN 32
#define KIN_MAX_PKTS 1024
#define KIN_MAX_ROWS 1024

enum kin_model { KIN_MODEL_1414 = 1, KIN_MODEL_1473, KIN_MODEL_K4W };

/* One Kinect as listed: its camera plus the siblings found by kin_list. Indices point into the
 * usb_dev_info array given to kin_list_from (or -1). */
struct kin_desc {
    enum kin_model model;
    char serial[KIN_SERIAL_LEN]; /* camera serial; 1473/K4W: the audio device's (camera says 0000..) */
    struct usb_dev_info camera, motor, audio;
    int has_motor, has_audio;
    int audio_fw_running; /* audio device shows >= 2 interfaces */
};

/* Classifies a listing into Kinects (pure: no USB). Sibling rule (libfreenect's): same bus and same
 * parent; else the only one of its kind on that bus. Returns the number of cameras found. */
int kin_list_from(const struct usb_dev_info *devs, int n, struct kin_desc *out, int max);
const char *kin_model_name(enum kin_model m);
/* Lists devices, classifies them and reads serial strings. Returns the count or -errno. */
int kin_list(struct usb_ctx *usb, struct kin_desc *out, int max);

/* ---- modes ---- */
enum kin_mode_id {
    KIN_MODE_NONE = 0,
    KIN_DEPTH_11BIT,    /* 640x480@30, 11-bit packed, 242 packets */
    KIN_DEPTH_10BIT,    /* 640x480@30, 10-bit packed, 220 packets */
    KIN_VIDEO_BAYER,    /* 640x480@30, GRBG 8-bit, 162 packets */
    KIN_VIDEO_IR,       /* 640x488@30, 10-bit packed, 205 packets */
    KIN_VIDEO_UYVY,     /* 640x480@15, UYVY, 323 packets */
    KIN_VIDEO_BAYER_HI, /* 1280x1024@10 (fps register 15), 687 packets */
    KIN_VIDEO_IR_HI,    /* 1280x1024, 10-bit packed, 859 packets; needs the depth start/stop quirk */
    KIN_MODE_COUNT
};
enum kin_stream_id { KIN_STREAM_DEPTH = 0, KIN_STREAM_VIDEO = 1 };

struct kin_regval { uint16_t reg, val; };
struct kin_mode {
    enum kin_mode_id id;
    const char *name;
    uint8_t stream;       /* enum kin_stream_id */
    uint8_t ep;           /* 0x82 depth, 0x81 video */
    uint16_t width, height;
    uint16_t fps;
    uint32_t frame_bytes; /* packed, as on the wire */
    uint16_t pkt_data;    /* payload bytes per full packet: 1748 depth, 1908 video */
    uint16_t row_bytes;   /* packed bytes per image row (damage -> rows) */
    uint8_t quirk_depth_cycle; /* start+stop depth once before (IR 1280x1024) */
    const struct kin_regval *start;
    uint8_t n_start;
};
const struct kin_mode *kin_mode_get(enum kin_mode_id id);
const struct kin_mode *kin_mode_by_name(const char *name);

/* ---- per-frame damage accounting and statistics ---- */
enum kin_damage_policy { KIN_DAMAGE_DROP = 0, KIN_DAMAGE_MARK = 1 };

struct kin_frame_info {
    uint32_t timestamp;      /* of the end-of-frame packet (~60 MHz device clock) */
    uint32_t frame_seq;      /* frames started on this stream */
    uint16_t n_pkts;         /* packets in a full frame */
    uint16_t damaged_pkts;   /* lost, short or long packets (their spans are zero-filled) */
    uint16_t damaged_rows;
    uint8_t stream;
    uint8_t damaged;         /* 0 = every byte is from this frame's packets */
    uint64_t t_ready_ns;     /* monotonic time the end-of-frame packet was handled (frame ready) */
    uint32_t order;          /* completion count over both streams of the device (1, 2, ...; wraps):
                                which of two frames was ready first, whatever the consumer took when */
    uint64_t pkt_bitmap[KIN_MAX_PKTS / 64]; /* bit i = packet i damaged */
    uint64_t row_bitmap[KIN_MAX_ROWS / 64]; /* bit r = row r touches a damaged span */
};

struct kin_stream_stats {
    uint32_t pkts_ok, pkts_lost, pkts_bad_magic, pkts_bad_flag, pkts_short, pkts_long, pkts_truncated;
    uint32_t pkts_idle;     /* zero-length iso packets (idle microframes) */
    uint32_t pkts_hunting;  /* discarded while waiting for a start of frame */
    uint32_t pkts_usb_err;  /* per-packet USB status != 0 */
    uint32_t frames_complete, frames_damaged;
    uint32_t frames_dropped;  /* abandoned (resync, stop mid-frame) or damaged under KIN_DAMAGE_DROP */
    uint32_t frames_no_slot;  /* not stored because every slot was queued or held (consumer behind);
                                 not also in frames_dropped: each lost frame is counted once */
    uint32_t frames_stale;    /* delivered but overtaken by a newer one before the consumer took it */
    uint32_t resyncs;
};
static inline int kin_pkt_damaged(const struct kin_frame_info *f, unsigned i) { return (int)(f->pkt_bitmap[i >> 6] >> (i & 63)) & 1; }
static inline int kin_row_damaged(const struct kin_frame_info *f, unsigned r) { return (int)(f->row_bitmap[r >> 6] >> (r & 63)) & 1; }

/* ---- calibration (read at open: cmd 0x04 and 0x16 params 0x40/0x41/0x00) ---- */
struct kin_reg_params { /* param 0x40, 29 int32 in wire order (docs/reference/kinect-v1-protocol.md#calibration-data) */
    int32_t dx_center, ax, bx, cx, dx, dx_start, ay, by, cy, dy, dy_start;
    int32_t dx_beta_start, dy_beta_start, rollout_blank, rollout_size, dx_beta_inc, dy_beta_inc;
    int32_t dxdx_start, dxdy_start, dydx_start, dydy_start;
    int32_t dxdxdx_start, dydxdx_start, dxdxdy_start, dydxdy_start, back_comp1, dydydx_start, back_comp2;
    int32_t dydydy_start;
};
/* Zero-plane values as IEEE-754 single bits (cmd 0x04 reply offset 94), never converted to float
 * in the product: the tables are computed exactly in integers (kin_reg.c). */
struct kin_zero_plane {
    uint32_t emitter_dist_f32; /* cm, ~7.5 */
    uint32_t rcmos_dist_f32;   /* cm, device says ~2.3; registration uses 2.4 like libfreenect */
    uint32_t ref_dist_f32;     /* mm, ~120 */
    uint32_t ref_pixel_f32;    /* mm, ~0.104 */
};
struct kin_calib {
    struct kin_zero_plane zp;
    struct kin_reg_params reg;
    uint16_t pad_start_lines, pad_end_lines, pad_cropping_lines;
    uint16_t const_shift;
    uint16_t fixed_params_len; /* 322 (1414) or 334 */
};

/* A calibration from plain values (a recording's or synthesiser's metadata, tools, tests) instead
 * of the device's replies: zero plane as floats {emitter cm, rcmos cm, ZPD mm, ZPPS mm}, the 29
 * registration int32 in wire order, pad {start, end, cropping} lines, const_shift. */
void kin_calib_from_values(struct kin_calib *c, const float zero_plane[4], const int32_t reg[29],
                           const uint16_t pad[3], uint16_t const_shift);

/* ---- device ---- */
struct kin_settings {
    uint16_t iso_xfers, iso_pkts; /* 16 x 16 (libfreenect's Linux layout) */
    uint32_t iso_slot;            /* 0 = ask the endpoint, fall back to 1920 */
    uint8_t frame_slots;          /* frame buffers per stream (>= 3) */
    uint8_t damage_policy;        /* enum kin_damage_policy */
    uint8_t open_motor;           /* also open motor (1414) / audio (1473, K4W) */
    uint8_t depth_u16;            /* 1: 11-bit depth is delivered unpacked, 640x480 uint16 raw values
                                     (kin_depth_decode's raw output), each packet unpacked as it
                                     arrives (kin_stream.h); 0 (default): the wire bytes */
    unsigned cmd_timeout_ms;      /* per control transfer, 500 like the kernel driver */
    unsigned cmd_read_tries;      /* reads of a reply that come back 0 or 512 bytes */
    unsigned cmd_retry_us;        /* sleep between those reads */
    unsigned stop_timeout_ms;     /* waiting for cancelled transfers */
    unsigned claim_busy_ms;       /* retrying a camera interface another process holds (EBUSY) */
};
void kin_settings_default(struct kin_settings *s);

struct kin_dev;
struct kin_frame {
    const uint8_t *data;           /* packed frame as on the wire, or uint16 raw values (kin_frame_raw_u16) */
    uint32_t bytes;
    const struct kin_frame_info *info;
    const struct kin_mode *mode;
    int slot;
};
/* 1 when f holds 640x480 uint16 raw depth values (kin_settings.depth_u16), not the wire bytes
 * (no depth mode's wire frame has that size: 11-bit is 422400 bytes, 10-bit 384000). */
#define KIN_FRAME_U16_BYTES (640u * 480u * 2u)
static inline int kin_frame_raw_u16(const struct kin_frame *f)
{
    return f->mode->stream == KIN_STREAM_DEPTH && f->bytes == KIN_FRAME_U16_BYTES;
}

/* Opens the camera selected by serial (non-NULL, non-empty) or else by index in kin_list order,
 * claims it, runs the open-time command sequence and carves every buffer for the given modes. */
int kin_open(struct usb_ctx *usb, const char *serial, int index, const struct kin_settings *s,
             enum kin_mode_id depth_mode, enum kin_mode_id video_mode, struct avb_arena *arena,
             struct kin_dev **out);
void kin_close(struct kin_dev *dev);
/* Arena bytes kin_open takes for these settings and modes, alignment included (an upper bound:
 * with iso_slot = 0 the endpoint's packet size is taken as the USB 2.0 maximum, 3072). E.g. the
 * defaults (16 x 16 x 1920 iso, 4 slots) with 11-bit depth and Bayer: about 7.7 MB, of which 3.1 MB
 * are the 640x480 registration tables, 2.9 MB frame slots and 1.6 MB iso buffers. */
size_t kin_arena_bytes(const struct kin_settings *s, enum kin_mode_id depth_mode, enum kin_mode_id video_mode);
const struct kin_desc *kin_dev_desc(const struct kin_dev *dev);
const struct kin_calib *kin_calibration(const struct kin_dev *dev);
/* The mm / registration tables built at open for an 11-bit depth mode (kin_reg.h), or NULL. */
struct kin_reg;
const struct kin_reg *kin_registration(const struct kin_dev *dev);
/* Starts the streams chosen at open (iso transfers first, then the register writes). */
int kin_start_streams(struct kin_dev *dev);
int kin_stop_streams(struct kin_dev *dev);
/* Event thread: handles USB events for up to timeout_ms. -ENODEV once the device is gone; the
 * resubmission error (-ENOMEM: usbfs memory limit, -EIO...) once a stream has lost every transfer
 * (logged with the cause): the stream is dead, the device must be closed and opened again. */
int kin_poll(struct kin_dev *dev, int timeout_ms);
/* Consumer: the newest complete frame of a stream (older queued ones go back, counted stale; with
 * kin_set_backpressure the oldest, none stale), or -EAGAIN. The frame stays valid until kin_frame_release. */
int kin_frame_get(struct kin_dev *dev, int stream, struct kin_frame *out);
void kin_frame_release(struct kin_dev *dev, int stream, const struct kin_frame *f);
/* Consumer thread: blocks until a frame was delivered on either stream since the last call (then
 * kin_frame_get has it), other_fd (-1: none; e.g. avb_sig_fd()) is readable, the device leaves or
 * timeout_ms passes (-1: forever). Returns 0 (frames), 1 (other_fd), -ETIMEDOUT, -ENODEV, -EINTR.
 * No polling: the event thread's delivery writes an eventfd (kin_pool_deliver, kin_dev.c). A frame
 * delivered while the consumer runs makes the next call return at once, so no frame waits for a
 * timeout. */
int kin_frame_wait(struct kin_dev *dev, int other_fd, int timeout_ms);
/* Backpressure for a replay "as fast as taken" (AVATARBOX_REPLAY_SPEED=0; never a live Kinect,
 * which would lose what it sends while the event thread waits): on, a stream with no free frame
 * slot holds the event thread until the consumer releases one, and kin_frame_get hands out every
 * frame in order (oldest first, none stale), so the replay runs at the consumer's pace and every
 * frame is processed. Off (any thread; before stopping the event thread) frees a waiting event
 * thread at once. 0 or -errno. */
int kin_set_backpressure(struct kin_dev *dev, int on);
/* Latest published counters (any one thread). */
void kin_stats(struct kin_dev *dev, int stream, struct kin_stream_stats *out);
int kin_dev_gone(const struct kin_dev *dev);
/* Control thread, with no other thread in kin_poll: after the device left (kin_poll gave -ENODEV)
 * or a stream died (kin_poll's error), opens the same Kinect again (same serial) once it is listed
 * again and restarts the streams chosen at open, reusing every buffer of kin_open (no allocation in
 * the driver; libusb's own listing/open may allocate on real hardware). One attempt, no sleeping:
 * 0 = streaming again; -ENODEV = not back yet; -EBUSY = another process holds it (logged with how
 * to find it); -ENOMEM = the usbfs memory limit refused the transfers (logged naming
 * /sys/module/usbcore/parameters/usbfs_memory_mb); other -errno from the open sequence. After a
 * failure the device stays closed and kin_reconnect may be called again (the caller backs off). */
int kin_reconnect(struct kin_dev *dev);
/* 0, or the -errno that killed a stream (see kin_poll). */
int kin_dev_failed(const struct kin_dev *dev);
/* While a tap records: reads the enumeration descriptors of the open camera/motor/audio devices
 * (usb_record_descriptors) so the recording can be replayed. Needs the usb module (kin_record.c). */
int kin_record_enumeration(struct kin_dev *dev);

/* ---- registers (command channel, kin_cmd.c) ---- */
int kin_read_reg(struct kin_dev *dev, uint16_t reg, uint16_t *val);
int kin_write_reg(struct kin_dev *dev, uint16_t reg, uint16_t val);
int kin_read_cmos(struct kin_dev *dev, uint16_t reg, uint16_t *val);
int kin_write_cmos(struct kin_dev *dev, uint16_t reg, uint16_t val);

/* ---- motor, LED, accelerometer (kin_motor.c) ---- */
enum kin_led { KIN_LED_OFF = 0, KIN_LED_GREEN = 1, KIN_LED_RED = 2, KIN_LED_YELLOW = 3,
               KIN_LED_BLINK_GREEN = 4, KIN_LED_BLINK_RED_YELLOW = 6 };
struct kin_motor_state {
    int16_t accel[3];   /* raw counts, 819 per g */
    int8_t tilt_half_deg; /* half-degrees (1473/K4W: whole degrees doubled) */
    uint8_t status;     /* 0 stopped, 1 at limit, 4 moving */
};
int kin_set_led(struct kin_dev *dev, enum kin_led led);
int kin_set_tilt(struct kin_dev *dev, int degrees);
int kin_motor_state(struct kin_dev *dev, struct kin_motor_state *st);
/* Acceleration in mm/s^2 from raw counts (integer): counts * 9806650 / 819 / 1000. */
static inline int32_t kin_accel_mm_s2(int16_t counts) { return (int32_t)((int64_t)counts * 9806650 / (KIN_COUNTS_PER_G * 1000)); }
#endif

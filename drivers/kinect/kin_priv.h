/* SPDX-License-Identifier: Apache-2.0 */
/* kin_priv.h — the device struct shared by the kin_*.c files and the frame pool each stream of the
 * device owns (not for users of the driver; tests include it). */
#ifndef AVB_KIN_PRIV_H
#define AVB_KIN_PRIV_H
#include <stdalign.h>
#include <stdatomic.h>
#include "core/arena.h"
#include "core/ring.h"
#include "core/tbuf.h"
#include "kinect/kin_reg.h"
#include "kinect/kin_stream.h"
#include "kinect/kinect.h"

#define KIN_CMD_OBUF KIN_CMD_OUT_MAX     /* command buffer: header + payload limit */
#define KIN_CMD_IBUF KIN_CMD_RPL_WLENGTH /* reply buffer: wLength of every reply read */
#define KIN_CMD_HDR KIN_CMD_HDR_BYTES

/* ---- the frame pool of one stream (kin_dev.c): fixed slots handed producer -> consumer ----
 *
 * n slots of slot_bytes (arena, at open: kin_pool_arena_bytes says how much) plus one
 * kin_frame_info each. The event thread (producer) takes a free slot (acquire), fills it through
 * the state machine and pushes its index on the `full` ring (deliver). The consumer thread pops:
 * kin_pool_get keeps the newest full slot and pushes the older ones back on the `free` ring
 * (counted stale: the oldest frames are the ones dropped when the consumer is behind),
 * kin_pool_release pushes the slot it held. Both rings hold n entries, so pushes never fail. When
 * no slot is free the producer gets NULL and the state machine counts frames_no_slot.
 * kin_pool_reset only while neither thread uses the pool (kin_cam_start, before streaming).
 * Wake-up: when wake_fd >= 0 (the device's eventfd, shared by its two streams) every delivery adds
 * 1 to it, after the slot is on the full ring, so a consumer blocked in poll() on it wakes with the
 * frame already there (kin_frame_wait).
 * Backpressure (kin_pool_set_backpressure; a replay at "as fast as taken", never a live Kinect:
 * blocking the event thread there loses what the device sends meanwhile): on, kin_pool_acquire
 * with no free slot waits for the consumer's next release (an eventfd; at most KIN_POOL_WAIT_MS,
 * then NULL as without) and kin_pool_get hands out the oldest full frame, not the newest, so every
 * delivered frame reaches the consumer and none is stale. Off (any thread) wakes a waiting
 * producer at once. The first call on creates the eventfd: 0 or -errno.
 * Example: 4 slots, consumer behind by 3 frames: kin_pool_get returns the third, stale += 2. */
struct kin_pool {
    uint8_t *mem;
    uint32_t slot_bytes;
    uint32_t n;
    struct kin_frame_info *info;
    int32_t *full_store, *free_store;
    struct avb_ring full, free;
    _Atomic uint32_t stale;
    int wake_fd;              /* -1: nobody to wake */
    _Atomic int backpressure; /* kin_pool_set_backpressure */
    int free_fd;              /* eventfd: a slot was released (backpressure only), -1 none */
};

#define KIN_POOL_WAIT_MS 2000
/* Arena bytes kin_pool_init carves for n slots of slot_bytes. */
size_t kin_pool_arena_bytes(uint32_t n, uint32_t slot_bytes);
int kin_pool_init(struct kin_pool *p, uint32_t n, uint32_t slot_bytes, struct avb_arena *a);
void kin_pool_reset(struct kin_pool *p);
/* Producer side. */
uint8_t *kin_pool_acquire(struct kin_pool *p);
void kin_pool_deliver(struct kin_pool *p, uint8_t *buf, const struct kin_frame_info *info, uint32_t order);
/* Consumer side: slot index of the newest full frame, or -EAGAIN. */
int kin_pool_get(struct kin_pool *p);
void kin_pool_release(struct kin_pool *p, int slot);
int kin_pool_set_backpressure(struct kin_pool *p, int on);
/* Adds 1 to an eventfd (the wake-up of kin_pool_deliver; also used for "device gone"). */
void kin_pool_wake(int fd);
static inline uint8_t *kin_pool_slot(const struct kin_pool *p, int slot) { return p->mem + (size_t)slot * p->slot_bytes; }

struct kin_strm {
    const struct kin_mode *mode;
    struct usb_iso *iso;
    struct kin_sm sm;
    struct kin_pool pool;
    struct avb_tbuf stats_tb;
    struct kin_stream_stats stats_buf[3];
    _Atomic int running;
    _Atomic int stopping; /* our own cancellation in progress (not a disconnect) */
    uint32_t xfer_errors; /* event thread: transfer errors seen (log rate limit) */
    uint16_t xfers_lost;  /* event thread: transfers whose resubmission failed since the start */
    struct kin_dev *dev;
};

struct kin_dev {
    struct usb_ctx *usb;
    struct usb_dev *cam, *motor, *audio;
    struct kin_desc desc;
    struct kin_settings set;
    struct kin_calib cal;
    int cal_ok, reg_ok;
    struct kin_reg reg;
    uint16_t cam_tag;    /* command tag, 0 at open, +1 per accepted reply */
    uint32_t alt_tag;    /* audio-device motor command tag */
    int kernel_detached;
    _Atomic int gone;
    _Atomic int failed;  /* -errno once a stream lost every transfer (kin_poll returns it) */
    int wake_fd;         /* eventfd: frames delivered or device gone (kin_frame_wait) */
    uint32_t iso_slot;
    uint32_t deliver_order; /* event thread: frames completed on either stream (kin_frame_info.order) */
    struct kin_strm s[2];
    /* DMA-safe command buffers inside the device (like the kernel driver's struct sd) */
    alignas(64) uint8_t obuf[KIN_CMD_OBUF];
    alignas(64) uint8_t ibuf[KIN_CMD_IBUF];
    alignas(64) uint8_t rbuf[KIN_CMD_IBUF]; /* reply payload scratch */
    alignas(64) uint8_t mbuf[512];          /* motor bulk buffer */
};

/* Command channel: sends cmd with payload (even length), returns the reply payload length (copied
 * to reply, at most rmax bytes) or -errno: -EPROTO (header check; the log names the field),
 * -ETIMEDOUT (only 0/512-byte reads), -EMSGSIZE, or the USB error (-EPIPE stall, -ENODEV). */
int kin_cmd(struct kin_dev *dev, uint16_t cmd, const uint8_t *payload, uint16_t plen, uint8_t *reply, uint16_t rmax);
/* Open-time sequence: pad info, fixed params, registration params, const shift into dev->cal. */
int kin_cam_fetch_calib(struct kin_dev *dev);
int kin_cam_start(struct kin_dev *dev, struct kin_strm *s);
int kin_cam_stop(struct kin_dev *dev, struct kin_strm *s);
int kin_write_regs(struct kin_dev *dev, const struct kin_regval *rv, unsigned n);
/* Logs once why an isochronous submission failed; for -ENOMEM names the usbfs memory limit with
 * its current value and what the streams need. */
void kin_explain_iso_error(const struct kin_dev *dev, const struct kin_strm *s, int err, const char *when);
/* kin_dev.c: interface 0 of the camera, retrying EBUSY for up to busy_ms (0: once), the holder named
 * in the message; the motor (1414) or audio device (1473, K4W) when it can be opened. */
int kin_claim_camera(struct kin_dev *dev, unsigned busy_ms);
void kin_open_siblings(struct kin_dev *dev);
/* Publishes the stream's counters to kin_stats (the single writer of that triple buffer at the time). */
void kin_publish_stats(struct kin_strm *s);
#endif

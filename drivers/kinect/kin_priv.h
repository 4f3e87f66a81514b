/* SPDX-License-Identifier: Apache-2.0 */
/* kin_priv.h — the device struct shared by the kin_*.c files (not for users of the driver). */
#ifndef AVB_KIN_PRIV_H
#define AVB_KIN_PRIV_H
#include <stdalign.h>
#include <stdatomic.h>
#include "core/tbuf.h"
#include "kinect/kin_pool.h"
#include "kinect/kin_reg.h"
#include "kinect/kin_stream.h"
#include "kinect/kinect.h"

#define KIN_CMD_OBUF KIN_CMD_OUT_MAX     /* command buffer: header + payload limit */
#define KIN_CMD_IBUF KIN_CMD_RPL_WLENGTH /* reply buffer: wLength of every reply read */
#define KIN_CMD_HDR KIN_CMD_HDR_BYTES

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

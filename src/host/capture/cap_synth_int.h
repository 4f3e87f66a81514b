/* SPDX-License-Identifier: Apache-2.0 */
/* cap_synth_int.h — private to cap_synth*.c: the control script (enumeration, camera commands,
 * stream starts and stops) that cap_synth_ctl.c builds and cap_synth.c plays against the clock. */
#ifndef AVB_CAP_SYNTH_INT_H
#define AVB_CAP_SYNTH_INT_H
#include "capture/cap_synth.h"

enum ctl_kind {
    CTL_XFER,       /* one control transfer: S then C */
    CTL_SUBMIT,     /* submit the 16 iso URBs of `stream` */
    CTL_FRAMES_ON,  /* the device starts sending `stream` frames */
    CTL_WAIT_DONE,  /* wait until every started stream has sent its frames */
    CTL_CANCEL      /* cancel the URBs of `stream` (-ENOENT completions) */
};

struct ctl_step {
    uint8_t kind, stream, devnum;
    uint8_t setup[8];     /* CTL_XFER; direction from bit 7 of setup[0] */
    const uint8_t *data;  /* OUT: the data sent; IN: the reply */
    uint16_t len;
};

#define CTL_MAX_STEPS 192
#define CTL_POOL_BYTES 12288

struct ctl_script {
    struct ctl_step steps[CTL_MAX_STEPS];
    unsigned n;
    unsigned used;
    uint8_t pool[CTL_POOL_BYTES];
};

/* Builds the whole script for cfg; 0 or -ENOSPC (never with n_kinects <= 4). */
int cap_ctl_build(struct ctl_script *s, const struct cap_synth_config *cfg);

/* ------------------------------------------------------------------ the player (cap_synth*.c) */
#define T_INF INT64_MAX
#define STATUS_INPROGRESS (-115)   /* -EINPROGRESS: usbmon 'S' status */
#define XFER_FLAGS_ISO_IN 0x202u   /* URB_ISO_ASAP | URB_DIR_IN */
#define FRAME_START_DELAY_US 1000  /* device starts a stream ~1 ms after its start register */
#define RESUBMIT_US 15             /* libfreenect resubmits from its callback */
#define URB_ID_ISO 0xffff88810b000000ull /* URB tags look like kernel addresses */
#define STALL_DEFAULT_URBS 8
#define SEQ_JUMP 3

struct urb {
    uint64_t id;
    int64_t m0;     /* first microframe of its window */
    int64_t sub_t;  /* when its 'S' is (to be) written */
};

struct sgen {
    int s, used, submitted, frames_on, cancelling;
    uint8_t ep, flag_hi;
    uint32_t ppf, payload, last_payload, fbytes, nframes;
    uint32_t f, p;          /* frame and packet cursor */
    int64_t f_m;            /* microframe of frame f's first packet */
    int64_t m_start;        /* microframe of frame 0 */
    uint64_t tick_start;    /* device tick of frame 0 */
    int frame_dirty, done;
    int64_t done_t, cancel_t;
    uint8_t seq;
    uint8_t *frame;
    struct urb q[CAP_ISO_URBS];
    unsigned head, count, unsent;
    unsigned stall_left, cancel_k;
    int stall_fired;
    uint64_t cur_record, cur_urb;
    struct cap_stream_report *rep;
};

struct synth {
    const struct cap_synth_config *cfg;
    struct cap_writer *w;
    cap_frame_fn frames;
    void *frames_ctx;
    cap_fault_fn on_fault;
    void *fault_ctx;
    struct cap_synth_report *rep;
    struct ctl_script *ctl;
    struct cap_fault_spec specs[CAP_SYNTH_MAX_FAULTS];
    unsigned n_specs;
    uint64_t rng;
    struct sgen g[2];
    uint8_t *urbbuf;
    /* control */
    unsigned ci;
    int64_t ctl_t, pc_t;
    int pending_c, ctl_dead;
    uint64_t xfers;
    /* unplug */
    int64_t unplug_m, unplug_t;
    int unplug_reported;
    unsigned unplug_k;
    int err;
};

/* cap_synth.c */
uint64_t cap_syn_rnd(struct synth *y);
void cap_syn_fault(struct synth *y, struct sgen *g, int kind, uint32_t frame, uint32_t packet, uint8_t seq, int32_t detail);
int cap_syn_write(struct synth *y, struct usb_event *ev, int64_t t);
/* cap_synth_iso.c */
void cap_iso_frames_on(struct synth *y, struct sgen *g, int64_t t); /* the device starts sending frames */
void cap_iso_submit_all(struct sgen *g, int64_t t);                 /* 16 URBs submitted at t */
void cap_iso_cancel_all(struct sgen *g, int64_t t);                 /* every URB in flight cancelled */
int64_t cap_iso_next(const struct synth *y, const struct sgen *g);  /* time of the stream's next record */
void cap_iso_emit(struct synth *y, struct sgen *g);                 /* writes that record */
#endif

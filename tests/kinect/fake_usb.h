/* SPDX-License-Identifier: Apache-2.0 */
/* fake_usb.h — a scripted USB backend implementing drivers/usb/usb.h for the Kinect tests.
 *
 * It emulates a Kinect: a camera answering the 'GM' command channel from fake_cam (registers,
 * calibration blobs), a 1414 motor device, an audio device with bulk replies, and iso streams
 * fed from per-endpoint packet queues (delivered only inside usb_handle_events, copied into the
 * transfer buffers at i*slot like libusb does). Faults in fake_fault are consumed as they fire:
 * 0/512-byte reads before a reply, wrong tag/cmd/magic/length, short replies, stalls, device gone. */
#ifndef FAKE_USB_H
#define FAKE_USB_H
#include <stdint.h>
#include "usb/usb.h"

#define FAKE_MAX_LOG 4096

struct fake_cam {
    uint16_t regs[0x400];
    uint16_t cmos[0x400];
    uint16_t fixed_len;        /* 322 or 334 */
    uint16_t pad[3];
    uint32_t zp[4];            /* float bits at offset 94 */
    int32_t reg_params[29];
    uint16_t const_shift;
    uint16_t write_status;     /* reply word of 0x03 */
    uint8_t motor_state[10];
    int serial_from_audio;
};
struct fake_faults {
    int zero_reads, junk512_reads;                 /* before the next reply */
    int wrong_tag, wrong_cmd, bad_magic, bad_len;  /* next reply (count of replies affected) */
    int short_reply;                               /* next reply cut to this many bytes (0 = off) */
    int stall_out, stall_in;                       /* next OUT / IN control fails with -EPIPE */
    int gone;                                      /* everything -ENODEV from now on */
    int claim_busy;                                /* next N claims fail with -EBUSY */
    int iso_start_err;                             /* the next usb_iso_start fails with it (once) */
    int resubmit_fail, resubmit_err;               /* next N completed transfers fail to resubmit */
};
struct fake_ctrl {
    int dev_id;
    uint8_t req_type, req;
    uint16_t value, index, len;
    int ret;
    uint8_t data[128];
};
struct fake_cmd { uint16_t cmd, tag, plen; uint8_t payload[32]; };

extern struct fake_cam fake_cam;
extern struct fake_faults fake_fault;
extern struct fake_ctrl fake_log[FAKE_MAX_LOG];
extern int fake_log_n;
extern struct fake_cmd fake_cmds[FAKE_MAX_LOG]; /* commands the camera received, in order */
extern int fake_cmds_n;
extern char fake_ops[4096];                     /* "open:0 detach:0 claim:0 alt:0=1 ..." */
extern int fake_max_iso;                        /* usb_max_iso_packet answer, <= 0 = error */
extern int fake_iso_callbacks;                  /* transfer callbacks seen (incl. cancelled) */

/* Clears devices, logs, faults and queues; fills fake_cam with plausible 1414 values. */
void fake_reset(void);
/* Adds a device; returns its id. serial may be NULL. */
int fake_add(uint16_t pid, uint16_t bcd, uint8_t bus, uint8_t addr, uint32_t parent_id, uint8_t n_ifaces,
             const char *serial);
/* Queues one iso packet for endpoint ep (status = per-packet status). */
void fake_iso_queue(uint8_t ep, const uint8_t *pkt, uint32_t len, int status);
int fake_iso_queued(uint8_t ep);
/* The next transfer on ep completes with this status (e.g. -ENODEV) instead of data. */
void fake_iso_fail_next(uint8_t ep, int status);
int fake_iso_in_flight(uint8_t ep);
/* Audio device bulk: queue one IN reply. Sent OUT data is logged in fake_bulk_out. */
void fake_bulk_queue(const uint8_t *data, int len);
extern uint8_t fake_bulk_out[64][32];
extern int fake_bulk_out_len[64], fake_bulk_out_n;
/* Register writes (cmd 0x03) the camera received, in order: fills pairs, returns the count. */
int fake_reg_writes(uint16_t (*pairs)[2], int max);
#endif

/* SPDX-License-Identifier: Apache-2.0 */
/* out.h — the outputs of the box on their own thread: the display line (serial, docs/protocol.md),
 * GPIO status lines and UDP for PC avatar apps (VMC, iFacialMocap).
 *
 *   struct out_settings os = { &s.serial, &s.gpio, &s.udp, s.faces.max_faces, s.faces.enabled };
 *   struct out *o; out_open(&os, &arena, &o);       (init: checks, opens, carves; may allocate)
 *   out_start(o, rn);                                (after the arena is sealed: starts the thread)
 *   out_note_sensor(o, frames, dropped);             (processing thread, any time: atomics)
 *   out_note_lost(o, 1) ... out_note_lost(o, 0);     (processing thread: the Kinect left / is back)
 *   out_stop(o);                                     (joins the thread, closes, logs the totals)
 *
 * The output thread wakes every OUT_TICK_US, takes the runner's newest result with
 * rn_result_acquire (the one reader of the triple buffer: it never blocks the processing thread),
 * turns it into faces (out_faces_from_result) and then:
 *  - serial: one faces frame per processed video frame (also with zero faces) and one status frame
 *    per second. The port is non-blocking: a frame is written as far as the kernel takes it and
 *    finished on later ticks; a result that arrives while the line is still busy replaces the
 *    waiting one (latest state wins) and the one replaced is counted as dropped. A write error
 *    (USB-CDC unplugged) closes the port; it is reopened when the device node is back (checked
 *    every OUT_REOPEN_MS), starting with one 0x00 so the receiver resyncs.
 *  - GPIO: face present (high while at least one face is tracked), frame strobe (a pulse of
 *    gpio.strobe_us per processed frame: rising edges = frames), heartbeat (1 Hz square wave,
 *    5 Hz while a fault bit is set, still when the thread hangs).
 *  - UDP: VMC bundles and iFacialMocap text of the first face (vmc.h) per processed frame.
 * Sensor lost (out_note_lost, from the Kinect leaving until the reconnect): a status frame with
 * sensor = PROTO_SENSOR_LOST and PROTO_FAULT_SENSOR goes out at once and then every second (no
 * faces frames: no results come); the face-present line goes low and the heartbeat blinks at
 * 5 Hz (the fault bit); VMC and iFacialMocap get the no-face datagrams (tracking 0, every weight 0)
 * once a second, so the avatar relaxes instead of freezing. out_note_lost(o, 0) ends it: the next
 * status frame says streaming again.
 * The line budget is checked at out_open: a configuration whose frames cannot fit the baud rate at
 * serial.fps is refused with a message naming the settings to change.
 * Memory: struct out and its buffers come from the arena at out_open; the thread allocates nothing.
 * Threads: out_open/out_start/out_stop on the control thread, out_note_sensor on the processing
 * thread, everything else on the output thread. Errors: -errno, logged once where they happen. */
#ifndef AVB_OUT_H
#define AVB_OUT_H
#include <stdint.h>
#include "core/arena.h"
#include "out/out_cfg.h"
#include "out/proto_enc.h"
#include "runner/runner.h"

#define OUT_TICK_US 1000
#define OUT_REOPEN_MS 500
#define OUT_BUDGET_PCT 90       /* frames may use at most this much of the line */
#define OUT_STATUS_MS 1000

struct out_settings {
    const struct out_serial_settings *serial;
    const struct out_gpio_settings *gpio;
    const struct out_udp_settings *udp;
    int max_faces;               /* faces.max_faces: the most faces a frame carries */
    int faces_enabled;
};

/* One processed frame as the outputs see it. */
struct out_frame {
    uint64_t seq, t_ns;          /* the runner's frame number and time */
    int n;                       /* faces, 0..PROTO_MAX_FACES */
    struct proto_enc_face face[PROTO_MAX_FACES];
};
/* The ids of the previous frame (for PROTO_F_NEW). */
struct out_memo { uint32_t id[PROTO_MAX_FACES]; int n; };

/* Totals, for logs, tests and the status frame. */
struct out_counts {
    uint32_t results, missed;            /* results taken; results overtaken before the thread took them */
    uint32_t faces_sent, status_sent;    /* frames written completely */
    uint32_t link_dropped;               /* frames replaced while the line was busy */
    uint32_t link_down;                  /* frames while the port was closed */
    uint32_t reopens, write_errors;
    uint32_t udp_sent, udp_errors;
    uint32_t strobes, gpio_errors;
    uint32_t strobes_merged;   /* results that came while the strobe was still high: no new edge */
    uint32_t lost_status;                /* status frames sent saying sensor lost */
    uint64_t bytes;
};

/* The adapter from the runner's result to the outputs' faces: ids, flags and pose from
 * res->faces; AU and ARKit weights 0 with PROTO_F_NO_AU until the AU engine fills them here.
 * memo carries the previous frame's ids (zero it once). */
void out_faces_from_result(const struct rn_result *res, struct out_memo *memo, struct out_frame *f);

/* Bytes per second the serial frames need, and what the line carries at 8N1 (baud / 10). */
void out_serial_budget(const struct out_serial_settings *s, int max_faces, uint32_t *need_Bps, uint32_t *line_Bps);

struct out;
/* Arena bytes out_open takes (the output state: frame buffers, encoder, links). */
size_t out_arena_bytes(void);
int out_open(const struct out_settings *s, struct avb_arena *a, struct out **out);
/* NULL-safe: without an output configured nothing is started. */
/* The health gate (core/watchdog.h) the output thread feeds (AVB_WD_OUTPUTS) after every serial
 * frame written whole, UDP datagram sent and frame strobe; out_start then requires it, so the
 * service watchdog is pinged only while frames arrive and outputs flow. Before out_start. */
struct avb_wd;
void out_set_watchdog(struct out *o, struct avb_wd *wd);
int out_start(struct out *o, struct rn *rn);
void out_note_sensor(struct out *o, uint32_t frames, uint32_t dropped);
void out_note_lost(struct out *o, int lost);
void out_stop(struct out *o);
/* Totals so far (exact after out_stop). */
void out_get_counts(const struct out *o, struct out_counts *c);
#endif

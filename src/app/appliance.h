/* SPDX-License-Identifier: Apache-2.0 */
/* appliance.h — the capture/processing loop shared by `avatarbox run`, `dump` and `record`.
 *
 * Threads: the USB event thread runs kin_poll (libusb callbacks -> packet state machine -> frame
 * pools); the calling thread is the processing thread: it takes the newest frame of each stream
 * (older ones are dropped and counted by the driver) and hands it to the stage runner
 * (runner/runner.h), which runs every stage and publishes the result; the appliance keeps the
 * threads, timing, statistics and the caller's hooks. Memory: one arena (sized below) obtained once at
 * avb_app_open, sealed before streaming starts, so nothing is allocated while frames flow.
 * The loop ends on SIGINT/SIGTERM, after max_frames depth frames, when the device leaves, or when no
 * frame has arrived for idle_ms (replays end that way); app->end says which. With app->wd set, every
 * processed frame feeds the health gate (core/watchdog.h) and each pass of the loop ticks it.
 * Sensor lost (kinect.reconnect_timeout_s > 0, not in fifo mode): when the Kinect leaves mid-stream
 * (or a stream dies: every transfer refused, e.g. ENOMEM of the usbfs limit) the loop keeps running:
 * every output says "sensor lost" (out_note_lost), the statistics line says for how long, the
 * health gate is no longer fed (no WATCHDOG=1; WATCHDOG_USEC is extended to the reconnect timeout
 * + 10 s so systemd waits), and kin_reconnect is tried at once, then after 20, 40 ... ms (at most
 * every RECONNECT_MAX_MS = 400 ms), so a Kinect listed again streams within about half a second.
 * Every buffer of the first open is reused: nothing is allocated (the arena stays sealed). A Kinect
 * not back within reconnect_timeout_s ends the loop with AVB_END_GONE (exit status 3); the idle
 * timeout does not apply while the sensor is lost. */
#ifndef AVB_APPLIANCE_H
#define AVB_APPLIANCE_H
#include <stdint.h>
#include "app/settings.h"
#include "core/arena.h"
#include "core/watchdog.h"
#include "kinect/kinect.h"
#include "faces/faces.h"
#include "preprocess/preprocess.h"
#include "runner/runner.h"
#include "out/out.h"
#include "usb/usb.h"

/* The arena: what the driver says it takes for the [kinect] settings (kin_arena_bytes: iso buffers
 * = transfers x packets x slot, frame slots, rings, registration tables), plus what the stage
 * runner says it needs (rn_arena_bytes: preprocess, models, meshes), plus this slack. The figures
 * are logged at open ("arena: ... MiB mapped"). */
#define AVB_APP_ARENA_SLACK_BYTES (256u << 10)

struct avb_app;
struct avb_app_hooks {
    void *ctx;
    /* After preprocess; the frame (packed bytes, damage info) stays valid during the call. */
    void (*on_depth)(void *ctx, const struct kin_frame *f, const struct pre_depth *d);
    void (*on_video)(void *ctx, const struct kin_frame *f, const struct pre_video *v);
    /* After every stage ran on a video frame (faces.enabled): the published result (valid during
     * the call). Images and meshes: rn_images / rn_blend_mesh on the app's runner. */
    void (*on_result)(void *ctx, const struct rn_result *res);
};

struct avb_app_stats {
    uint32_t depth_frames, video_frames;     /* processed */
    struct kin_stream_stats kin[2];          /* driver counters (depth, video) */
    uint64_t lat_sum_ns[2], lat_max_ns[2];   /* frame ready (last packet handled) -> preprocessed */
    uint32_t lat_n[2];
    uint32_t faces_frames;                   /* video frames the face stages ran on */
    uint64_t faces_sum_ns, faces_max_ns;     /* their time */
    uint32_t faces_seen;                     /* distinct track ids seen */
    uint32_t blend_frames;                   /* frames the blendshape meshes were evaluated */
    uint64_t blend_sum_ns, blend_max_ns;
    uint32_t waits;                          /* times the processing thread blocked for a frame */
    uint32_t lost, reconnects, reconnect_attempts; /* the Kinect left / was reopened / attempts made */
    uint64_t lost_max_ns;                    /* longest departure: left -> first frame after the reconnect */
};

/* Why avb_app_run returned (cmd_run maps it to the exit status). */
enum avb_app_end { AVB_END_ERROR, AVB_END_SIGNAL, AVB_END_FRAMES, AVB_END_IDLE, AVB_END_GONE };

struct avb_app {
    const struct avb_settings *cfg;
    struct usb_ctx *usb;
    struct kin_dev *dev;
    struct avb_arena arena;
    void *arena_mem;
    size_t arena_bytes;
    struct rn *rn;                           /* the stage runner */
    struct avb_au_csv *csv;                  /* --au-csv: one row per frame and face, or NULL */
    struct out *out;                         /* the outputs (serial, GPIO, UDP) on their own thread */
    const struct rn_result *last;            /* the newest result (processing thread), or NULL */
    uint64_t t_start_ns;
    /* start-up (CLOCK_MONOTONIC ns): the command's start (AVATARBOX_T0_NS, kept across the re-exec
     * under the shim; 0 unknown), avb_app_open's start, USB up (a replay: capture indexed), Kinect
     * open, stages and models ready; logged with the first processed frame. */
    uint64_t t_cmd_ns, t_open_ns, t_usb_ns, t_kin_ns, t_stages_ns;
    struct avb_app_stats stats;
    int idle_ms;
    uint32_t max_frames;
    /* Set after avb_app_open for tools that must see every frame (dump, tests): USB events are
     * handled on the processing thread between frames, so the driver never gets ahead of the
     * consumer and no frame is dropped for lack of a slot. Not for the appliance (no overlap). */
    int fifo;
    int every_frame;                         /* the replay is paced by the loop (backpressure) */
    /* Set after avb_app_open: the health gate fed and ticked by the loop (NULL = none). */
    struct avb_wd *wd;
    enum avb_app_end end;                    /* set by avb_app_run */
    void (*on_hotplug)(void *tapctx, const struct kin_desc *d, int returned); /* from avb_app_io */
    void *hotplug_ctx;
};

/* Optional open-time wiring (recording): a tap that sees every USB event from the start, and a
 * function run once the USB context exists, before the Kinect is opened. */
struct avb_app_io {
    usb_tap_fn tap;
    void *tapctx;
    int (*pre_open)(void *tapctx, struct usb_ctx *usb, const struct avb_settings *s);
    const char *au_csv;
    unsigned pre_outputs;  /* preprocess images the caller reads besides the stages' (PRE_OUT_*) */
    /* Sensor lost / back (processing thread, from avb_app_run): returned = 0 when the Kinect d left,
     * 1 once it streams again (d: its devices now). The recorder writes hot-plug records with it. */
    void (*on_hotplug)(void *tapctx, const struct kin_desc *d, int returned);
};
/* Opens the Kinect chosen by the settings (usb_init, kin_open, preprocess buffers). io may be NULL;
 * io->au_csv names the CSV to write (NULL: none). 0 or -errno (logged). */
int avb_app_open(struct avb_app *app, const struct avb_settings *s, const struct avb_app_io *io);
/* Starts the streams and runs the loop until one of the end conditions; prints a statistics line
 * every stats_interval_ms when `print_stats`. Returns 0 or -errno (-ENODEV when the device left). */
int avb_app_run(struct avb_app *app, const struct avb_app_hooks *hooks, int print_stats);
void avb_app_close(struct avb_app *app);
/* One statistics line (frames, packets lost, frames dropped, latency), for logs and tests. */
int avb_app_format_stats(const struct avb_app_stats *st, const struct avb_app_stats *prev, double secs,
                         double interval, char *buf, int len);
/* `run --input`: the face stages on video, images or a webcam (run_input.c); realtime: a video file
 * plays at its own rate (`--realtime`) instead of as fast as it decodes. */
int avb_run_input(const struct avb_settings *s, const char *spec, const char *overlay, const char *au_csv, int realtime);
/* One line about the newest result: ids, pose angles in degrees, distance, the strongest AUs. */
int avb_app_format_faces(const struct rn_result *res, char *buf, int len);

/* `--au-csv FILE`: OpenFace 2.0 FeatureExtraction rows (src/au/au_csv.c) for every frame and face
 * of the runner's results, written by a writer thread (csv_sink.h) so the loop never waits on the
 * disk. Open at init (memory from the arena), one call per result on the processing thread,
 * close at the end (the file appears under its name then). */
struct avb_au_csv;
int avb_au_csv_open(const char *path, struct avb_arena *a, struct avb_au_csv **out);
void avb_au_csv_result(struct avb_au_csv *c, const struct rn_result *res);
int avb_au_csv_close(struct avb_au_csv *c);
#define AVB_AU_CSV_ARENA_BYTES ((size_t)(64 + 4) * 8300 + 16384)
#endif

/* SPDX-License-Identifier: Apache-2.0 */
#include "app/appliance.h"
#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include "app/csv_sink.h"
#include "app/replay_exec.h"
#include "core/clock.h"
#include "core/log.h"
#include "core/rt.h"
#include "core/sig.h"

#define M "run"
#define POLL_MS 50          /* event thread: one libusb wait at most this long, then re-check stop */

static enum kin_mode_id depth_mode_of(const struct avb_kinect_settings *k)
{
    return k->depth_format == AVB_DEPTH_10BIT ? KIN_DEPTH_10BIT : KIN_DEPTH_11BIT;
}
static enum kin_mode_id video_mode_of(const struct avb_kinect_settings *k)
{
    return k->video_format == AVB_VIDEO_IR ? KIN_VIDEO_IR : KIN_VIDEO_BAYER;
}

int avb_app_open(struct avb_app *app, const struct avb_settings *s, const struct avb_app_io *io)
{
    memset(app, 0, sizeof *app);
    app->t_open_ns = avb_now_ns();
    const char *t0 = getenv(AVB_T0_ENV);
    app->t_cmd_ns = t0 ? strtoull(t0, NULL, 10) : 0;
    app->cfg = s;
    app->max_frames = (uint32_t)s->run.max_frames;
    app->idle_ms = s->run.idle_timeout_ms;
    struct kin_settings ks;
    kin_settings_default(&ks);
    ks.iso_xfers = (uint16_t)s->kinect.transfers;
    ks.iso_pkts = (uint16_t)s->kinect.packets_per_transfer;
    ks.frame_slots = (uint8_t)s->kinect.frame_slots;
    ks.damage_policy = s->kinect.damaged_frames == AVB_DAMAGED_MARK ? KIN_DAMAGE_MARK : KIN_DAMAGE_DROP;
    ks.open_motor = s->kinect.led != AVB_LED_KEEP;
    size_t kin_bytes = kin_arena_bytes(&ks, depth_mode_of(&s->kinect), video_mode_of(&s->kinect));
    app->arena_bytes = kin_bytes + AVB_APP_ARENA_SLACK_BYTES;
    struct rn_config rc = { .faces = &s->faces, .au = &s->au, .blend = &s->blend, .w = PRE_W, .h = PRE_H, .kinect = 1,
                            .pre_outputs = io ? io->pre_outputs : 0 };
    size_t rn_bytes = 0;
    int r = rn_arena_bytes(&rc, &rn_bytes);
    if (r) { LOG_E(M, "the stage runner cannot be sized (faces.enabled = false runs without models)"); return r; }
    app->arena_bytes += rn_bytes + out_arena_bytes();
    if (io && io->au_csv) app->arena_bytes += AVB_AU_CSV_ARENA_BYTES;
    /* One mapping for the whole steady state, on huge pages where the kernel gives them, prefaulted
     * (no page faults later). */
    size_t want = app->arena_bytes;
    app->arena_mem = avb_arena_map(want, &app->arena_bytes);
    if (!app->arena_mem) return -ENOMEM;
    avb_arena_init(&app->arena, "appliance", app->arena_mem, app->arena_bytes);
    r = usb_init(&app->usb);
    if (r) { LOG_E(M, "USB init failed: %s", usb_strerror(r)); return r; }
    app->t_usb_ns = avb_now_ns();
    if (io && io->tap) usb_set_tap(app->usb, io->tap, io->tapctx);
    if (io && io->on_hotplug) { app->on_hotplug = io->on_hotplug; app->hotplug_ctx = io->tapctx; }
    if (io && io->pre_open && (r = io->pre_open(io->tapctx, app->usb, s)) != 0) return r;

    r = kin_open(app->usb, s->kinect.serial[0] ? s->kinect.serial : NULL, s->kinect.index, &ks,
                 depth_mode_of(&s->kinect), video_mode_of(&s->kinect), &app->arena, &app->dev);
    if (r) return r;
    app->t_kin_ns = avb_now_ns();
    const struct kin_desc *d = kin_dev_desc(app->dev);
    LOG_I(M, "%s, serial %s, bus %u address %u", kin_model_name(d->model), d->serial,
          d->camera.bus, d->camera.address);
    if (s->kinect.led != AVB_LED_KEEP) {
        int lr = kin_set_led(app->dev, (enum kin_led)s->kinect.led);
        if (lr) LOG_W(M, "LED not set: %s", strerror(-lr));
    }
    if (avb_replay_unpaced()) { /* a replay as fast as taken: at the loop's pace, every frame */
        if ((r = kin_set_backpressure(app->dev, 1)) != 0) return r;
        app->every_frame = 1;
        LOG_I(M, "replay as fast as the loop takes frames: every frame is processed");
    }
    rc.reg = kin_registration(app->dev);
    if ((r = rn_open(&rc, &app->arena, &app->rn)) != 0) return r;
    app->t_stages_ns = avb_now_ns();
    if (io && io->au_csv && (r = avb_au_csv_open(io->au_csv, &app->arena, &app->csv)) != 0) return r;
    struct out_settings os = { &s->serial, &s->gpio, &s->udp, s->faces.max_faces, s->faces.enabled };
    if ((r = out_open(&os, &app->arena, &app->out)) != 0) return r;
    LOG_I(M, "arena: %.1f MiB mapped (driver %.1f, stages %.1f), %.1f MiB used at init", app->arena_bytes / 1048576.0,
          kin_bytes / 1048576.0, rn_bytes / 1048576.0, app->arena.used / 1048576.0);
    return 0;
}

/* The event thread runs kin_poll until the device leaves or a stream dies: it stores why in
 * `result` and then waits (no USB calls) until the processing thread has reconnected and clears it
 * (event_wake), or the loop ends. So kin_reconnect never runs beside kin_poll. */
struct event_thread {
    struct avb_app *app;
    _Atomic int stop;
    _Atomic int result;
    pthread_mutex_t mu;
    pthread_cond_t cv;
};

static void *event_main(void *arg)
{
    struct event_thread *et = arg;
    while (!atomic_load_explicit(&et->stop, memory_order_acquire)) {
        if (atomic_load(&et->result)) {
            pthread_mutex_lock(&et->mu);
            while (atomic_load(&et->result) && !atomic_load(&et->stop)) pthread_cond_wait(&et->cv, &et->mu);
            pthread_mutex_unlock(&et->mu);
            continue;
        }
        int r = kin_poll(et->app->dev, POLL_MS);
        if (r == -ENODEV || (r && kin_dev_failed(et->app->dev))) {
            atomic_store(&et->result, r);
            continue;
        }
        if (r && r != -ETIMEDOUT) LOG_W(M, "USB events: %s", usb_strerror(r));
    }
    return NULL;
}

static void event_wake(struct event_thread *et, int stop)
{
    pthread_mutex_lock(&et->mu);
    if (stop) atomic_store_explicit(&et->stop, 1, memory_order_release);
    else atomic_store(&et->result, 0);
    pthread_cond_broadcast(&et->cv);
    pthread_mutex_unlock(&et->mu);
}

/* ---- sensor lost: the Kinect left mid-stream and the loop reconnects (kinect.reconnect_timeout_s) ---- */
#define RECONNECT_FIRST_MS 20  /* the first retry after the departure; then doubled */
#define RECONNECT_MAX_MS 400   /* the back-off limit: a Kinect listed again is opened within this */

struct lost {
    int on;
    uint64_t t_lost_ns, t_try_ns, t_back_ns;
    uint32_t backoff_ms, attempts;
    int last_err, first_frame_pending;
};

static void lost_enter(struct avb_app *app, struct lost *l, int why, uint64_t now)
{
    *l = (struct lost){ .on = 1, .t_lost_ns = now, .t_try_ns = now, .backoff_ms = RECONNECT_FIRST_MS };
    app->stats.lost++;
    LOG_W(M, "sensor lost: %s; the box runs on and reopens the Kinect when it is back (for up to %d s)",
          why == -ENODEV ? "the Kinect left" : usb_strerror(why), app->cfg->kinect.reconnect_timeout_s);
    out_note_lost(app->out, 1);
    if (app->on_hotplug) app->on_hotplug(app->hotplug_ctx, kin_dev_desc(app->dev), 0);
    if (app->wd) {
        avb_wd_feed(app->wd, AVB_WD_FRAMES, 0); /* unhealthy now, not a window later: no ping while away */
        avb_wd_status(app->wd, "sensor lost: reconnecting");
        avb_wd_grace(app->wd, (unsigned)app->cfg->kinect.reconnect_timeout_s + 10u);
    }
}

/* One reconnect attempt when it is due: 1 = streaming again, 0 = not yet (next attempt scheduled). */
static int lost_try(struct avb_app *app, struct lost *l, uint64_t now)
{
    if (now < l->t_try_ns) return 0;
    l->attempts++;
    app->stats.reconnect_attempts++;
    int r = kin_reconnect(app->dev);
    uint64_t t = avb_now_ns();
    if (r == 0) {
        l->on = 0;
        l->t_back_ns = t;
        l->first_frame_pending = 1;
        app->stats.reconnects++;
        LOG_I(M, "sensor back: the Kinect streams again %.3f s after it left (%u attempts)", (t - l->t_lost_ns) / 1e9,
              l->attempts);
        if (app->cfg->kinect.led != AVB_LED_KEEP) kin_set_led(app->dev, (enum kin_led)app->cfg->kinect.led);
        out_note_lost(app->out, 0);
        if (app->on_hotplug) app->on_hotplug(app->hotplug_ctx, kin_dev_desc(app->dev), 1);
        if (app->wd) { avb_wd_grace(app->wd, 0); avb_wd_status(app->wd, "sensor back: streaming"); }
        return 1;
    }
    if (r != l->last_err && r != -ENODEV)
        LOG_W(M, "sensor lost: reconnect attempt %u: %s; retrying", l->attempts, usb_strerror(r));
    l->last_err = r;
    l->t_try_ns = t + (uint64_t)l->backoff_ms * 1000000ull;
    l->backoff_ms = l->backoff_ms * 2 > RECONNECT_MAX_MS ? RECONNECT_MAX_MS : l->backoff_ms * 2;
    return 0;
}

static void note_latency(struct avb_app_stats *st, int s, uint64_t t0)
{
    uint64_t lat = avb_now_ns() - t0;
    st->lat_sum_ns[s] += lat;
    st->lat_n[s]++;
    if (lat > st->lat_max_ns[s]) st->lat_max_ns[s] = lat;
}

int avb_app_format_stats(const struct avb_app_stats *st, const struct avb_app_stats *prev, double secs,
                         double interval, char *buf, int len)
{
    static const struct avb_app_stats zero;
    if (!prev) prev = &zero;
    if (interval <= 0) interval = secs > 0 ? secs : 1;
    const struct kin_stream_stats *d = &st->kin[0], *v = &st->kin[1];
    uint32_t lost = d->pkts_lost + v->pkts_lost;
    uint32_t bad = d->pkts_bad_magic + d->pkts_bad_flag + v->pkts_bad_magic + v->pkts_bad_flag;
    uint32_t len_bad = d->pkts_short + d->pkts_long + v->pkts_short + v->pkts_long;
    uint32_t cut = d->pkts_truncated + v->pkts_truncated;
    uint32_t damaged_dropped = d->frames_dropped + v->frames_dropped;
    uint32_t behind = d->frames_no_slot + v->frames_no_slot + d->frames_stale + v->frames_stale;
    uint32_t dn = st->lat_n[0] - prev->lat_n[0], vn = st->lat_n[1] - prev->lat_n[1];
    double dlat = dn ? (double)(st->lat_sum_ns[0] - prev->lat_sum_ns[0]) / dn / 1e3 : 0;
    double vlat = vn ? (double)(st->lat_sum_ns[1] - prev->lat_sum_ns[1]) / vn / 1e3 : 0;
    /* two calls of at most 10 conversions: glibc's printf keeps that many specs on its stack (more
     * grow a heap buffer under some builds, e.g. through ASan's interceptor: an allocation in the loop) */
    int n = snprintf(buf, (size_t)len,
                     "t=%.1fs depth %u (%.1f/s) video %u (%.1f/s) | packets lost %u bad %u short/long %u "
                     "truncated %u | ", secs, st->depth_frames, (st->depth_frames - prev->depth_frames) / interval,
                     st->video_frames, (st->video_frames - prev->video_frames) / interval, lost, bad, len_bad, cut);
    if (n < 0 || n >= len) return n;
    int m = snprintf(buf + n, (size_t)(len - n),
                     "frames damaged %u dropped %u, skipped behind %u | latency us (ready -> decoded): depth %.0f "
                     "(max %.0f) video %.0f (max %.0f)", d->frames_damaged + v->frames_damaged, damaged_dropped,
                     behind, dlat, st->lat_max_ns[0] / 1e3, vlat, st->lat_max_ns[1] / 1e3);
    return m < 0 ? m : n + m;
}

/* Where the start-up went, at the first processed video frame (once; no per-frame cost). */
static void log_startup(const struct avb_app *app)
{
    uint64_t now = avb_now_ns(), t0 = app->t_cmd_ns && app->t_cmd_ns <= app->t_open_ns ? app->t_cmd_ns : app->t_open_ns;
    LOG_I(M, "start-up: first frame processed %.1f ms after the command started (to the loop's open %.1f, USB and "
          "capture index %.1f, Kinect open %.1f, stages and models %.1f, first frame %.1f)", (now - t0) / 1e6,
          (app->t_open_ns - t0) / 1e6, (app->t_usb_ns - app->t_open_ns) / 1e6, (app->t_kin_ns - app->t_usb_ns) / 1e6,
          (app->t_stages_ns - app->t_kin_ns) / 1e6, (now - app->t_stages_ns) / 1e6);
}

/* Processing thread, nothing to do: block until a frame is delivered (the driver's eventfd), a stop
 * is requested (the signal eventfd), the device leaves, or the next deadline (statistics line, idle
 * timeout) comes. No periodic wake-ups. */
static void wait_for_frame(struct avb_app *app, uint64_t now, uint64_t t_last_frame, uint64_t t_next_stats)
{
    uint64_t deadline = UINT64_MAX;
    if (app->idle_ms > 0) deadline = t_last_frame + (uint64_t)app->idle_ms * 1000000ull + 1000000ull;
    if (t_next_stats && t_next_stats < deadline) deadline = t_next_stats;
    int ms = -1;
    if (deadline != UINT64_MAX) {
        uint64_t left = deadline > now ? deadline - now : 0;
        ms = (int)((left + 999999ull) / 1000000ull); /* round up: never wake before the deadline */
    }
    app->stats.waits++;
    kin_frame_wait(app->dev, avb_sig_fd(), ms);
}

/* The stage runner's result of one video frame: statistics, then the caller's hook. */
static void note_result(struct avb_app *app, const struct rn_result *res, const struct avb_app_hooks *hooks)
{
    struct avb_app_stats *st = &app->stats;
    app->last = res;
    if (!app->cfg->faces.enabled) return;
    for (int i = 0; i < res->faces.n; i++)
        if (res->faces.face[i].id > st->faces_seen) st->faces_seen = res->faces.face[i].id; /* ids count up from 1 */
    st->faces_frames++;
    st->faces_sum_ns += res->faces_ns;
    if (res->faces_ns > st->faces_max_ns) st->faces_max_ns = res->faces_ns;
    if (res->meshes) {
        st->blend_frames++;
        st->blend_sum_ns += res->blend_ns;
        if (res->blend_ns > st->blend_max_ns) st->blend_max_ns = res->blend_ns;
    }
    if (app->csv) avb_au_csv_result(app->csv, res);
    if (hooks && hooks->on_result) hooks->on_result(hooks->ctx, res);
}

struct avb_au_csv {
    struct csv_sink *sink;
    char *row;                /* AU_CSV_ROW_MAX, processing thread */
    uint64_t t0_ns;           /* the first result: timestamps count from it */
};

int avb_au_csv_open(const char *path, struct avb_arena *a, struct avb_au_csv **out)
{
    *out = NULL;
    struct avb_au_csv *c = AVB_ARENA_NEW(a, struct avb_au_csv, 1, "au csv");
    char *header = AVB_ARENA_NEW(a, char, AU_CSV_ROW_MAX, "au csv header");
    if (!c || !header) return -ENOMEM;
    memset(c, 0, sizeof *c);
    if (!(c->row = AVB_ARENA_NEW(a, char, AU_CSV_ROW_MAX, "au csv row"))) return -ENOMEM;
    int r = au_csv_header(header, AU_CSV_ROW_MAX);
    if (r < 0) return r;
    if ((r = csv_sink_open(path, header, a, 64, &c->sink)) != 0) return r;
    *out = c;
    return 0;
}

void avb_au_csv_result(struct avb_au_csv *c, const struct rn_result *res)
{
    if (!c->t0_ns) c->t0_ns = res->t_media_ns;
    for (int i = 0; i < res->au.n && i < res->faces.n; i++) {
        const struct faces_face *f = &res->faces.face[i];
        const struct au_face_out *a = &res->au.face[i];
        /* OpenFace's confidence is the tracker's; ours: the frame's sample weight (distance and
         * frontality) when the face was measured, 0 when its weights are held */
        struct au_csv_in in = { (uint32_t)res->frame, f->id, res->t_media_ns - c->t0_ns, a->valid ? a->sample_w_q15 : 0,
                                a->valid && f->pose_ok, &f->pose, f->pts, a };
        int n = au_csv_row(&in, c->row, AU_CSV_ROW_MAX);
        if (n > 0) csv_sink_push(c->sink, c->row, (size_t)n);
    }
}

int avb_au_csv_close(struct avb_au_csv *c) { return c ? csv_sink_close(c->sink) : 0; }

/* The strongest AU channels of face i (above 0.1), e.g. " AU12_L .62 AU26 .40". */
static int format_aus(const struct rn_result *res, int i, char *buf, int len)
{
    if (!res->au_on || i >= res->au.n || len <= 0) return 0;
    const struct au_face_out *a = &res->au.face[i];
    int n = 0, used[3] = { -1, -1, -1 };
    for (int k = 0; k < 3; k++) {
        int best = -1;
        for (int c = 0; c < AU_N_CH; c++)
            if (c != used[0] && c != used[1] && a->w_q15[c] > 3277 && (best < 0 || a->w_q15[c] > a->w_q15[best])) best = c;
        if (best < 0) break;
        used[k] = best;
        n += snprintf(buf + n, (size_t)(len - n), " %s %.2f", au_channels[best].name, a->w_q15[best] / 32768.0);
        if (n >= len) return len;
    }
    return n;
}

int avb_app_format_faces(const struct rn_result *res, char *buf, int len)
{
    const struct faces_out *fo = &res->faces;
    int n = snprintf(buf, (size_t)len, "faces %d", fo->n);
    for (int i = 0; i < fo->n && n < len; i++) {
        const struct faces_face *f = &fo->face[i];
        if (!f->pose_ok) { n += snprintf(buf + n, (size_t)(len - n), " [id %u no pose]", f->id); continue; }
        n += snprintf(buf + n, (size_t)(len - n), " [id %u%s yaw %.0f pitch %.0f roll %.0f deg, %.0f mm, %s", f->id,
                      f->state == TRK_COASTING ? " coasting" : "", q16_to_double(f->pose.yaw_q16) * 57.29578,
                      q16_to_double(f->pose.pitch_q16) * 57.29578, q16_to_double(f->pose.roll_q16) * 57.29578,
                      f->pose.t_mm_q4[2] / 16.0, f->pose.method == POSE_KABSCH ? "3D" : "PnP");
        if (n < len) n += format_aus(res, i, buf + n, len - n);
        if (n < len) n += snprintf(buf + n, (size_t)(len - n), "]");
    }
    return n;
}

/* One frame through the runner (depth: kept for the next video frame; video: a result), its
 * statistics and hooks, then back to the device. */
static void process_frame(struct avb_app *app, struct kin_frame *f, const struct avb_app_hooks *hooks, int print_stats)
{
    struct avb_app_stats *st = &app->stats;
    enum kin_stream_id s = (enum kin_stream_id)f->mode->stream;
    if (s == KIN_STREAM_DEPTH) {
        if (rn_depth_frame(app->rn, f, avb_now_ns()) == 0) {
            st->depth_frames++;
            note_latency(st, 0, f->info->t_ready_ns);
            if (hooks && hooks->on_depth) hooks->on_depth(hooks->ctx, f, &rn_images(app->rn)->depth);
        }
    } else {
        const struct rn_result *res = NULL;
        if (rn_video_frame(app->rn, f, avb_now_ns(), &res) == 0) {
            if (!st->video_frames++ && print_stats) log_startup(app);
            note_latency(st, 1, f->info->t_ready_ns);
            if (hooks && hooks->on_video) hooks->on_video(hooks->ctx, f, &rn_images(app->rn)->video);
            if (res) note_result(app, res, hooks);
        }
    }
    kin_frame_release(app->dev, s, f);
}

/* A frame taken from each stream's pool and not yet processed (in-order mode only). */
struct held_frames {
    int have[2];
    struct kin_frame f[2];
};

/* Every frame in the order the device completed it (kin_frame_info.order), for a loop that sees
 * every frame (a replay paced by the loop): which depth frame a video frame meets
 * then depends on the capture alone, not on how far the event thread ran ahead, so a replay gives
 * the same rows on any machine at any load. One frame of each stream is held at most; a frame of
 * the other stream that became ready earlier is already on its ring when this one is taken (one
 * event thread pushes both rings in completion order, and the pop acquires), so the second look
 * finds it. Returns 1 when a frame was processed. */
static int take_in_order(struct avb_app *app, struct held_frames *h, const struct avb_app_hooks *hooks, int print_stats)
{
    for (int look = 0; look < 2; look++)
        for (int s = 0; s < 2; s++)
            if (!h->have[s] && kin_frame_get(app->dev, (enum kin_stream_id)s, &h->f[s]) == 0) h->have[s] = 1;
    int s;
    if (h->have[0] && h->have[1]) s = (int32_t)(h->f[1].info->order - h->f[0].info->order) < 0; /* wraps */
    else if (h->have[0] || h->have[1]) s = h->have[1];
    else return 0;
    h->have[s] = 0;
    process_frame(app, &h->f[s], hooks, print_stats);
    return 1;
}

static void release_held(struct avb_app *app, struct held_frames *h)
{
    for (int s = 0; s < 2; s++)
        if (h->have[s]) { kin_frame_release(app->dev, (enum kin_stream_id)s, &h->f[s]); h->have[s] = 0; }
}

int avb_app_run(struct avb_app *app, const struct avb_app_hooks *hooks, int print_stats)
{
    struct avb_app_stats *st = &app->stats;
    if (app->cfg->run.realtime) avb_rt_enter(AVB_RT_DEFAULT_PRIO);
    app->end = AVB_END_ERROR;
    int r = kin_start_streams(app->dev);
    if (r) return r;
    avb_arena_seal(&app->arena); /* from here on nothing may be carved */
    out_set_watchdog(app->out, app->wd);   /* pings need frames and outputs (NULL: no gate) */
    if ((r = out_start(app->out, app->rn)) != 0) { kin_stop_streams(app->dev); return r; }
    struct event_thread et = { .app = app };
    pthread_mutex_init(&et.mu, NULL);
    pthread_cond_init(&et.cv, NULL);
    struct lost lost = { 0 };
    pthread_t th;
    if (!app->fifo && (r = pthread_create(&th, NULL, event_main, &et)) != 0) {
        kin_stop_streams(app->dev);
        return -r;
    }
    uint64_t t_start = avb_now_ns(), t_last_frame = t_start, t_next_stats = t_start, t_first_frame = 0;
    app->t_start_ns = t_start;
    uint64_t interval = (uint64_t)app->cfg->run.stats_interval_ms * 1000000ull;
    if (interval) t_next_stats += interval;
    struct avb_app_stats prev = *st;
    int result = 0;
    uint32_t wd_frames = 0;
    app->end = AVB_END_SIGNAL;
    /* not with fifo: there kin_poll runs on this thread, and a frame held while the poll fills the
     * pool would leave the stream's callback waiting for a slot only this thread can free */
    const int in_order = app->every_frame && !app->fifo;
    struct held_frames held;
    memset(&held, 0, sizeof held);
    while (!avb_sig_stop_requested()) {
        int got = 0;
        struct kin_frame f;
        if (app->fifo) {
            int pr = kin_poll(app->dev, 10);
            if (pr == -ENODEV || (pr && kin_dev_failed(app->dev))) atomic_store(&et.result, pr);
        }
        if (in_order) got = take_in_order(app, &held, hooks, print_stats);
        else {
            if (kin_frame_get(app->dev, KIN_STREAM_DEPTH, &f) == 0) { process_frame(app, &f, hooks, print_stats); got = 1; }
            if (kin_frame_get(app->dev, KIN_STREAM_VIDEO, &f) == 0) { process_frame(app, &f, hooks, print_stats); got = 1; }
        }
        uint64_t now = avb_now_ns();
        if (got) { t_last_frame = now; if (!t_first_frame) t_first_frame = now; }
        if (got && lost.first_frame_pending) {
            lost.first_frame_pending = 0;
            uint64_t ms = (now - lost.t_back_ns) / 1000000ull;
            if (now - lost.t_lost_ns > st->lost_max_ns) st->lost_max_ns = now - lost.t_lost_ns;
            LOG_I(M, "sensor back: first frame %llu ms after the reconnect, %.3f s after the Kinect left",
                  (unsigned long long)ms, (now - lost.t_lost_ns) / 1e9);
        }
        if (app->wd) {
            if (st->depth_frames + st->video_frames != wd_frames) {
                wd_frames = st->depth_frames + st->video_frames;
                avb_wd_feed(app->wd, AVB_WD_FRAMES, now);
            }
            avb_wd_tick(app->wd, now);
        }
        if (interval && now >= t_next_stats) {
            kin_stats(app->dev, 0, &st->kin[0]);
            kin_stats(app->dev, 1, &st->kin[1]);
            out_note_sensor(app->out, st->video_frames, st->kin[0].frames_dropped + st->kin[1].frames_dropped +
                            st->kin[0].frames_no_slot + st->kin[1].frames_no_slot + st->kin[0].frames_stale + st->kin[1].frames_stale);
            if (print_stats) {
                char line[320];
                int kl = avb_app_format_stats(st, &prev, (now - t_start) / 1e9, interval / 1e9, line, sizeof line);
                if (lost.on && kl > 0 && kl < (int)sizeof line)
                    snprintf(line + kl, sizeof line - (size_t)kl, " | sensor lost for %.1f s, %u reconnect attempts",
                             (now - lost.t_lost_ns) / 1e9, lost.attempts);
                LOG_I(M, "%s", line);
                if (app->wd) avb_wd_status(app->wd, line);
                if (app->last && st->faces_frames != prev.faces_frames) {
                    uint32_t fn = st->faces_frames - prev.faces_frames;
                    int k = avb_app_format_faces(app->last, line, sizeof line);
                    if (k < (int)sizeof line)
                        k += snprintf(line + k, sizeof line - (size_t)k, " | face stages %.1f ms/frame (max %.1f)",
                                      fn ? (double)(st->faces_sum_ns - prev.faces_sum_ns) / fn / 1e6 : 0.0, st->faces_max_ns / 1e6);
                    uint32_t bn = st->blend_frames - prev.blend_frames;
                    if (bn && k < (int)sizeof line)
                        snprintf(line + k, sizeof line - (size_t)k, " | blend %.3f ms/frame",
                                 (double)(st->blend_sum_ns - prev.blend_sum_ns) / bn / 1e6);
                    LOG_I(M, "%s", line);
                }
            }
            prev = *st;
            t_next_stats += interval;
        }
        if (app->max_frames && st->depth_frames >= app->max_frames) { app->end = AVB_END_FRAMES; break; }
        int why = atomic_load(&et.result);
        if (why && !lost.on && app->cfg->kinect.reconnect_timeout_s > 0 && !app->fifo) {
            release_held(app, &held); /* the reconnect starts the pools afresh */
            lost_enter(app, &lost, why, now);
        }
        if (lost.on) {
            if (lost_try(app, &lost, now)) { event_wake(&et, 0); t_last_frame = avb_now_ns(); continue; }
            uint64_t limit = (uint64_t)app->cfg->kinect.reconnect_timeout_s * 1000000000ull;
            if (now - lost.t_lost_ns >= limit) {
                /* gone for good, or there but never streaming again (busy, usbfs ENOMEM...): a failure */
                result = !lost.last_err || lost.last_err == -ENODEV ? -ENODEV : lost.last_err;
                app->end = result == -ENODEV ? AVB_END_GONE : AVB_END_ERROR;
                LOG_E(M, "sensor lost: the Kinect did not come back within %d s (kinect.reconnect_timeout_s; %u attempts, "
                      "the last: %s)", app->cfg->kinect.reconnect_timeout_s, lost.attempts, usb_strerror(lost.last_err));
                break;
            }
            uint64_t until = lost.t_try_ns < lost.t_lost_ns + limit ? lost.t_try_ns : lost.t_lost_ns + limit;
            if (interval && t_next_stats < until) until = t_next_stats;
            struct pollfd pf = { avb_sig_fd(), POLLIN, 0 };
            int ms = until > now ? (int)((until - now + 999999ull) / 1000000ull) : 0;
            if (ms > 0) poll(&pf, 1, ms); /* a stop request wakes it at once */
            continue;
        }
        if (why == -ENODEV) {
            result = -ENODEV;
            app->end = AVB_END_GONE;
            LOG_W(M, "the Kinect left");
            break;
        }
        if (why) {
            result = why;
            LOG_E(M, "the Kinect's streams stopped: %s", usb_strerror(result));
            break;
        }
        if (app->idle_ms > 0 && now - t_last_frame > (uint64_t)app->idle_ms * 1000000ull) {
            app->end = AVB_END_IDLE;
            LOG_I(M, "no frame for %d ms: end of input", app->idle_ms);
            break;
        }
        if (!got && !app->fifo && kin_dev_gone(app->dev)) {
            /* the event thread is still stopping the streams of the departed device (a few ms):
             * kin_frame_wait would return at once, so nap until it reports */
            struct pollfd pf = { avb_sig_fd(), POLLIN, 0 };
            poll(&pf, 1, 1);
            continue;
        }
        if (!got && !app->fifo) wait_for_frame(app, now, t_last_frame, interval ? t_next_stats : 0);
    }
    release_held(app, &held);
    kin_set_backpressure(app->dev, 0); /* an event thread waiting for a slot goes on at once */
    event_wake(&et, 1);
    if (!app->fifo) pthread_join(th, NULL);
    pthread_cond_destroy(&et.cv);
    pthread_mutex_destroy(&et.mu);
    out_stop(app->out);
    if (!kin_dev_gone(app->dev)) kin_stop_streams(app->dev);
    kin_stats(app->dev, 0, &st->kin[0]);
    kin_stats(app->dev, 1, &st->kin[1]);
    if (print_stats) {
        char line[320];
        /* the rates over the streaming time, not the run: from the first frame to the last plus
         * one frame interval of the busier stream (N frames span N - 1 intervals), so neither the
         * start-up nor the replay's idle wait before the end dilutes them */
        uint32_t nmax = st->depth_frames > st->video_frames ? st->depth_frames : st->video_frames;
        double stream_s = t_first_frame && nmax > 1 ? (t_last_frame - t_first_frame) / 1e9 * nmax / (nmax - 1) : 0;
        avb_app_format_stats(st, NULL, (avb_now_ns() - t_start) / 1e9, stream_s, line, sizeof line);
        LOG_I(M, "total: %s | rates over %.1f s of streaming", line, stream_s);
        double secs = (avb_now_ns() - t_start) / 1e9;
        LOG_I(M, "processing thread blocked %u times for a frame (%.1f/s)", st->waits, secs > 0 ? st->waits / secs : 0.0);
        double busy = (t_last_frame - t_start) / 1e9; /* to the last frame: the idle wait at the end left out */
        LOG_I(M, "throughput: %u depth and %u video frames in %.2f s to the last frame (%.1f video frames/s)",
              st->depth_frames, st->video_frames, busy, busy > 0 ? st->video_frames / busy : 0.0);
    }
    return result;
}

void avb_app_close(struct avb_app *app)
{
    out_stop(app->out);
    if (app->csv) avb_au_csv_close(app->csv);
    app->csv = NULL;
    if (app->dev) kin_close(app->dev);
    if (app->usb) usb_exit(app->usb);
    avb_arena_unmap(app->arena_mem, app->arena_bytes);
    app->dev = NULL;
    app->usb = NULL;
    app->arena_mem = NULL;
}

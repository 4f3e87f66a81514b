#include "app/appliance.h"
#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include "core/clock.h"
#include "core/log.h"
#include "core/rt.h"
#include "core/sig.h"

#define M "run"
#define POLL_MS 50          /* event thread: one libusb wait at most this long, then re-check stop */
#define IDLE_SLEEP_NS 500000 /* processing thread: nap when no stream has a new frame */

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
    app->cfg = s;
    app->max_frames = (uint32_t)s->run.max_frames;
    app->idle_ms = s->run.idle_timeout_ms;
    app->arena_bytes = AVB_APP_ARENA_BASE_BYTES;
    struct rn_config rc = { .faces = &s->faces, .blend = &s->blend, .w = PRE_W, .h = PRE_H, .kinect = 1 };
    size_t rn_bytes = 0;
    int r = rn_arena_bytes(&rc, &rn_bytes);
    if (r) { LOG_E(M, "the stage runner cannot be sized (faces.enabled = false runs without models)"); return r; }
    app->arena_bytes += rn_bytes;
    /* One mapping for the whole steady state; MAP_POPULATE prefaults it (no page faults later). */
    app->arena_mem = mmap(NULL, app->arena_bytes, PROT_READ | PROT_WRITE,
                          MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
    if (app->arena_mem == MAP_FAILED) {
        app->arena_mem = NULL;
        LOG_E(M, "cannot map the %zu MiB arena: %s", app->arena_bytes >> 20, strerror(errno));
        return -ENOMEM;
    }
    avb_arena_init(&app->arena, "appliance", app->arena_mem, app->arena_bytes);
    r = usb_init(&app->usb);
    if (r) { LOG_E(M, "USB init failed: %s", usb_strerror(r)); return r; }
    if (io && io->tap) usb_set_tap(app->usb, io->tap, io->tapctx);
    if (io && io->pre_open && (r = io->pre_open(io->tapctx, app->usb, s)) != 0) return r;

    struct kin_settings ks;
    kin_settings_default(&ks);
    ks.iso_xfers = (uint16_t)s->kinect.transfers;
    ks.iso_pkts = (uint16_t)s->kinect.packets_per_transfer;
    ks.frame_slots = (uint8_t)s->kinect.frame_slots;
    ks.damage_policy = s->kinect.damaged_frames == AVB_DAMAGED_MARK ? KIN_DAMAGE_MARK : KIN_DAMAGE_DROP;
    ks.open_motor = s->kinect.led != AVB_LED_KEEP;
    r = kin_open(app->usb, s->kinect.serial[0] ? s->kinect.serial : NULL, s->kinect.index, &ks,
                 depth_mode_of(&s->kinect), video_mode_of(&s->kinect), &app->arena, &app->dev);
    if (r) return r;
    const struct kin_desc *d = kin_dev_desc(app->dev);
    LOG_I(M, "%s, serial %s, bus %u address %u", kin_model_name(d->model), d->serial,
          d->camera.bus, d->camera.address);
    if (s->kinect.led != AVB_LED_KEEP) {
        int lr = kin_set_led(app->dev, (enum kin_led)s->kinect.led);
        if (lr) LOG_W(M, "LED not set: %s", strerror(-lr));
    }
    rc.reg = kin_registration(app->dev);
    if ((r = rn_open(&rc, &app->arena, &app->rn)) != 0) return r;
    LOG_D(M, "arena: %zu of %zu bytes used at init", app->arena.used, app->arena_bytes);
    return 0;
}

struct event_thread {
    struct avb_app *app;
    _Atomic int stop;
    _Atomic int result;
};

static void *event_main(void *arg)
{
    struct event_thread *et = arg;
    while (!atomic_load_explicit(&et->stop, memory_order_acquire)) {
        int r = kin_poll(et->app->dev, POLL_MS);
        if (r == -ENODEV) {
            atomic_store(&et->result, r);
            break;
        }
        if (r && r != -ETIMEDOUT) LOG_W(M, "USB events: %s", usb_strerror(r));
    }
    return NULL;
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
    if (hooks && hooks->on_result) hooks->on_result(hooks->ctx, res);
}

int avb_app_format_faces(const struct faces_out *fo, char *buf, int len)
{
    int n = snprintf(buf, (size_t)len, "faces %d", fo->n);
    for (int i = 0; i < fo->n && n < len; i++) {
        const struct faces_face *f = &fo->face[i];
        if (!f->pose_ok) { n += snprintf(buf + n, (size_t)(len - n), " [id %u no pose]", f->id); continue; }
        n += snprintf(buf + n, (size_t)(len - n), " [id %u%s yaw %.0f pitch %.0f roll %.0f deg, %.0f mm, %s]", f->id,
                      f->state == TRK_COASTING ? " coasting" : "", q16_to_double(f->pose.yaw_q16) * 57.29578,
                      q16_to_double(f->pose.pitch_q16) * 57.29578, q16_to_double(f->pose.roll_q16) * 57.29578,
                      f->pose.t_mm_q4[2] / 16.0, f->pose.method == POSE_KABSCH ? "3D" : "PnP");
    }
    return n;
}

int avb_app_run(struct avb_app *app, const struct avb_app_hooks *hooks, int print_stats)
{
    struct avb_app_stats *st = &app->stats;
    if (app->cfg->run.realtime) avb_rt_enter(AVB_RT_DEFAULT_PRIO);
    int r = kin_start_streams(app->dev);
    if (r) return r;
    avb_arena_seal(&app->arena); /* from here on nothing may be carved */
    struct event_thread et = { .app = app };
    pthread_t th;
    if (!app->fifo && (r = pthread_create(&th, NULL, event_main, &et)) != 0) {
        kin_stop_streams(app->dev);
        return -r;
    }
    uint64_t t_start = avb_now_ns(), t_last_frame = t_start, t_next_stats = t_start;
    app->t_start_ns = t_start;
    uint64_t interval = (uint64_t)app->cfg->run.stats_interval_ms * 1000000ull;
    if (interval) t_next_stats += interval;
    struct avb_app_stats prev = *st;
    int result = 0;
    while (!avb_sig_stop_requested()) {
        int got = 0;
        struct kin_frame f;
        if (app->fifo) {
            int pr = kin_poll(app->dev, 10);
            if (pr == -ENODEV) atomic_store(&et.result, pr);
        }
        if (kin_frame_get(app->dev, KIN_STREAM_DEPTH, &f) == 0) {
            if (rn_depth_frame(app->rn, &f, avb_now_ns()) == 0) {
                st->depth_frames++;
                note_latency(st, 0, f.info->t_ready_ns);
                if (hooks && hooks->on_depth) hooks->on_depth(hooks->ctx, &f, &rn_images(app->rn)->depth);
            }
            kin_frame_release(app->dev, KIN_STREAM_DEPTH, &f);
            got = 1;
        }
        if (kin_frame_get(app->dev, KIN_STREAM_VIDEO, &f) == 0) {
            const struct rn_result *res = NULL;
            uint64_t t0 = avb_now_ns();
            if (rn_video_frame(app->rn, &f, t0, &res) == 0) {
                st->video_frames++;
                note_latency(st, 1, f.info->t_ready_ns);
                if (hooks && hooks->on_video) hooks->on_video(hooks->ctx, &f, &rn_images(app->rn)->video);
                if (res) note_result(app, res, hooks);
            }
            kin_frame_release(app->dev, KIN_STREAM_VIDEO, &f);
            got = 1;
        }
        uint64_t now = avb_now_ns();
        if (got) t_last_frame = now;
        if (interval && now >= t_next_stats) {
            kin_stats(app->dev, 0, &st->kin[0]);
            kin_stats(app->dev, 1, &st->kin[1]);
            if (print_stats) {
                char line[320];
                avb_app_format_stats(st, &prev, (now - t_start) / 1e9, interval / 1e9, line, sizeof line);
                LOG_I(M, "%s", line);
                if (app->last && st->faces_frames != prev.faces_frames) {
                    uint32_t fn = st->faces_frames - prev.faces_frames;
                    int k = avb_app_format_faces(&app->last->faces, line, sizeof line);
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
        if (app->max_frames && st->depth_frames >= app->max_frames) break;
        if (atomic_load(&et.result) == -ENODEV) { result = -ENODEV; LOG_W(M, "the Kinect left"); break; }
        if (app->idle_ms > 0 && now - t_last_frame > (uint64_t)app->idle_ms * 1000000ull) {
            LOG_I(M, "no frame for %d ms: end of input", app->idle_ms);
            break;
        }
        if (!got && !app->fifo) {
            struct timespec ts = { 0, IDLE_SLEEP_NS };
            nanosleep(&ts, NULL);
        }
    }
    atomic_store_explicit(&et.stop, 1, memory_order_release);
    if (!app->fifo) pthread_join(th, NULL);
    if (!kin_dev_gone(app->dev)) kin_stop_streams(app->dev);
    kin_stats(app->dev, 0, &st->kin[0]);
    kin_stats(app->dev, 1, &st->kin[1]);
    if (print_stats) {
        char line[320];
        avb_app_format_stats(st, NULL, (avb_now_ns() - t_start) / 1e9, 0, line, sizeof line);
        LOG_I(M, "total: %s", line);
    }
    return result;
}

void avb_app_close(struct avb_app *app)
{
    if (app->dev) kin_close(app->dev);
    if (app->usb) usb_exit(app->usb);
    if (app->arena_mem) munmap(app->arena_mem, app->arena_bytes);
    app->dev = NULL;
    app->usb = NULL;
    app->arena_mem = NULL;
}

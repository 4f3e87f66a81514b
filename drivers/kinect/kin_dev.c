/* SPDX-License-Identifier: Apache-2.0 */
/* kin_dev.c — the device (kinect.h): settings and arena sizing, each stream's frame pool, the
 * callbacks that bind a stream's packet state machine to the USB backend and to its pool, open and
 * close, start/stop and the event loop hook, and the consumer API.
 *
 * A frame's way through this file: the USB backend's completion callback (event thread) calls
 * on_packet for every iso packet, which runs kin_sm_packet (kin_stream.c, pure); the machine takes
 * a slot with sink_acquire and hands the finished frame to sink_deliver, which puts it on the
 * pool's full ring and writes the device's eventfd. The consumer (processing thread) sleeps in
 * kin_frame_wait on that eventfd, takes the newest frame with kin_frame_get and gives the slot back
 * with kin_frame_release. Memory: everything is carved from the caller's arena at kin_open
 * (kin_arena_bytes says how much); nothing is allocated after it. The pool's contract is in
 * kin_priv.h. */
#include <errno.h>
#include <poll.h>
#include <stdint.h>
#include <string.h>
#include <sys/eventfd.h>
#include <time.h>
#include <unistd.h>

#include "core/clock.h"
#include "core/log.h"
#include "kinect/kin_decode.h"
#include "kinect/kin_priv.h"

#define KIN_CLAIM_RETRY_MS 250

void kin_settings_default(struct kin_settings *s)
{
    memset(s, 0, sizeof *s);
    s->iso_xfers = 16;  /* libfreenect Linux: 16 transfers x 16 packets (src/usb_libusb10.h) */
    s->iso_pkts = 16;
    s->iso_slot = 0;    /* ask the endpoint like libfreenect, KIN_ISO_SLOT_BYTES when it cannot say */
    s->frame_slots = 4;
    s->damage_policy = KIN_DAMAGE_MARK;
    s->open_motor = 1;
    s->cmd_timeout_ms = 500;  /* the kernel driver's; libfreenect waits forever */
    s->cmd_read_tries = 1000;
    s->cmd_retry_us = 100;    /* 1000 x 100 us = 0.1 s for a reply to show up */
    s->stop_timeout_ms = 2000;
    s->claim_busy_ms = 3000;  /* a killed predecessor releases the interface within a second or two */
}

/* ---- the frame pool of a stream (contract in kin_priv.h) ---- */
static uint32_t pow2_at_least(uint32_t n) { uint32_t c = 2; while (c < n) c <<= 1; return c; }

size_t kin_pool_arena_bytes(uint32_t n, uint32_t slot_bytes)
{
    size_t b = (size_t)n * slot_bytes + 64;                          /* frame slots */
    b += (size_t)n * sizeof(struct kin_frame_info) + 64;             /* their info */
    return b + 2 * ((size_t)pow2_at_least(n) * sizeof(int32_t) + 64); /* full and free rings */
}

int kin_pool_init(struct kin_pool *p, uint32_t n, uint32_t slot_bytes, struct avb_arena *a)
{
    memset(p, 0, sizeof *p);
    p->wake_fd = -1;
    p->free_fd = -1;
    if (n < 2 || n > 64 || !slot_bytes) {
        LOG_E("kinect", "frame pool: %u slots of %u bytes (2..64 slots needed)", n, slot_bytes);
        return -EINVAL;
    }
    uint32_t cap = pow2_at_least(n);
    p->mem = avb_arena_alloc(a, (size_t)n * slot_bytes, 64, "kinect frame slots");
    p->info = AVB_ARENA_NEW(a, struct kin_frame_info, n, "kinect frame info");
    p->full_store = AVB_ARENA_NEW(a, int32_t, cap, "kinect full ring");
    p->free_store = AVB_ARENA_NEW(a, int32_t, cap, "kinect free ring");
    if (!p->mem || !p->info || !p->full_store || !p->free_store) return -ENOMEM;
    p->n = n;
    p->slot_bytes = slot_bytes;
    kin_pool_reset(p);
    return 0;
}

void kin_pool_reset(struct kin_pool *p)
{
    uint32_t cap = pow2_at_least(p->n);
    avb_ring_init(&p->full, p->full_store, sizeof(int32_t), cap);
    avb_ring_init(&p->free, p->free_store, sizeof(int32_t), cap);
    for (int32_t i = 0; i < (int32_t)p->n; i++) avb_ring_push(&p->free, &i);
    atomic_store(&p->stale, 0);
}

/* Backpressure: no free slot, wait for a release (the eventfd is written after the push, so a
 * release between the failed pop and the poll leaves it readable: no wake-up is lost). */
static int wait_free(struct kin_pool *p, int32_t *s)
{
    uint64_t t_end = avb_now_ns() + (uint64_t)KIN_POOL_WAIT_MS * 1000000ull;
    while (atomic_load_explicit(&p->backpressure, memory_order_acquire)) {
        uint64_t now = avb_now_ns();
        if (now >= t_end) return -ETIMEDOUT;
        struct pollfd pf = { p->free_fd, POLLIN, 0 };
        if (poll(&pf, 1, (int)((t_end - now) / 1000000ull) + 1) > 0) {
            uint64_t n;
            ssize_t rd = read(p->free_fd, &n, sizeof n);
            (void)rd;
        }
        if (avb_ring_pop(&p->free, s) == 0) return 0;
    }
    return -EAGAIN;
}

uint8_t *kin_pool_acquire(struct kin_pool *p)
{
    int32_t s;
    if (avb_ring_pop(&p->free, &s) && (p->free_fd < 0 || wait_free(p, &s))) return NULL;
    return kin_pool_slot(p, s);
}

int kin_pool_set_backpressure(struct kin_pool *p, int on)
{
    if (on && p->free_fd < 0) {
        p->free_fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
        if (p->free_fd < 0) { int e = errno; LOG_E("kinect", "frame pool: eventfd: %s", strerror(e)); return -e; }
    }
    atomic_store_explicit(&p->backpressure, on ? 1 : 0, memory_order_release);
    if (!on && p->free_fd >= 0) kin_pool_wake(p->free_fd);
    return 0;
}

void kin_pool_deliver(struct kin_pool *p, uint8_t *buf, const struct kin_frame_info *info, uint32_t order)
{
    int32_t s = (int32_t)((size_t)(buf - p->mem) / p->slot_bytes);
    p->info[s] = *info;
    p->info[s].t_ready_ns = avb_now_ns(); /* latency figures: frame ready -> consumer done */
    p->info[s].order = order;
    if (avb_ring_push(&p->full, &s)) /* cannot happen: the ring holds every slot */
        LOG_E("kinect", "frame pool: full ring overflow (slot %d)", (int)s);
    if (p->wake_fd >= 0) kin_pool_wake(p->wake_fd);
}

void kin_pool_wake(int fd)
{
    const uint64_t one = 1;
    ssize_t w = write(fd, &one, sizeof one); /* EAGAIN only if the counter is near 2^64: still readable */
    (void)w;
}

int kin_pool_get(struct kin_pool *p)
{
    int32_t s, newest = -1;
    if (atomic_load_explicit(&p->backpressure, memory_order_relaxed)) /* every frame, in order */
        return avb_ring_pop(&p->full, &s) == 0 ? s : -EAGAIN;
    while (avb_ring_pop(&p->full, &s) == 0) {
        if (newest >= 0) {
            avb_ring_push(&p->free, &newest);
            atomic_fetch_add_explicit(&p->stale, 1, memory_order_relaxed);
        }
        newest = s;
    }
    return newest >= 0 ? newest : -EAGAIN;
}

void kin_pool_release(struct kin_pool *p, int slot)
{
    int32_t s = slot;
    if (slot < 0 || (uint32_t)slot >= p->n) { LOG_E("kinect", "frame pool: release of bad slot %d", slot); return; }
    avb_ring_push(&p->free, &s);
    if (p->free_fd >= 0 && atomic_load_explicit(&p->backpressure, memory_order_relaxed)) kin_pool_wake(p->free_fd);
}

/* ---- callbacks from the USB backend and the stream's state machine (event thread) ---- */
static uint8_t *sink_acquire(void *ctx) { return kin_pool_acquire(&((struct kin_strm *)ctx)->pool); }
static void sink_deliver(void *ctx, uint8_t *buf, const struct kin_frame_info *info)
{
    struct kin_strm *s = ctx;
    kin_pool_deliver(&s->pool, buf, info, ++s->dev->deliver_order);
}
static void on_packet(void *ctx, const uint8_t *data, uint32_t len, int status)
{
    kin_sm_packet(&((struct kin_strm *)ctx)->sm, data, len, status);
}
void kin_publish_stats(struct kin_strm *s)
{
    struct kin_stream_stats *w = avb_tbuf_write_buf(&s->stats_tb);
    *w = s->sm.st;
    avb_tbuf_publish(&s->stats_tb);
}
static void on_xfer(void *ctx, int status, int resubmit_err)
{
    struct kin_strm *s = ctx;
    if (status == -ENODEV || resubmit_err == -ENODEV || (status == -ECONNRESET && s->running && !atomic_load(&s->stopping))) {
        /* unasked-for cancellation is a disconnect too (libfreenect, OS X) */
        if (!atomic_exchange(&s->dev->gone, 1)) {
            LOG_E("kinect", "device gone (%s stream: %s)", s->mode->name, usb_strerror(status ? status : resubmit_err));
            if (s->dev->wake_fd >= 0) kin_pool_wake(s->dev->wake_fd); /* a waiting consumer sees it now */
        }
    } else if (resubmit_err && !atomic_load(&s->stopping)) {
        /* the transfer is out of the rotation for good; once all are, the stream is dead */
        s->xfers_lost++;
        if (s->xfers_lost == 1 || s->xfers_lost == s->dev->set.iso_xfers)
            kin_explain_iso_error(s->dev, s, resubmit_err, "resubmit");
        if (s->xfers_lost >= s->dev->set.iso_xfers) {
            int expected = 0;
            atomic_compare_exchange_strong(&s->dev->failed, &expected, resubmit_err);
            if (s->dev->wake_fd >= 0) kin_pool_wake(s->dev->wake_fd); /* the loop ends at once */
        }
    } else if (status && status != -ECONNRESET) {
        if (s->xfer_errors++ % 1000 == 0) /* rate-limited: the first, then every 1000th */
            LOG_W("kinect", "%s: iso transfer status %s (resubmitted; %u so far)", s->mode->name, usb_strerror(status),
                  s->xfer_errors);
    }
    kin_publish_stats(s);
}

/* ---- streams and the arena they need (control thread, at open) ---- */
/* Whether the stream of mode m is delivered unpacked (kin_settings.depth_u16: 11-bit depth only). */
static int unpacked(const struct kin_settings *set, const struct kin_mode *m)
{
    return set->depth_u16 && m->stream == KIN_STREAM_DEPTH && m->row_bytes == KIN_DEPTH11_ROW_BYTES;
}

/* Bytes of one frame slot of the stream of mode m: the wire frame, or 640 x 480 uint16 unpacked. */
static uint32_t frame_slot_bytes(const struct kin_settings *set, const struct kin_mode *m)
{
    return unpacked(set, m) ? KIN_SM_U16_BYTES : m->frame_bytes;
}

/* Sets up the stream of mode id, which must be a mode of stream `want`. */
static int setup_stream(struct kin_dev *dev, enum kin_mode_id id, enum kin_stream_id want, struct avb_arena *a)
{
    const struct kin_mode *m = kin_mode_get(id);
    if (!m || m->stream != want) {
        LOG_E("kinect", "mode %d is not a %s mode", (int)id, want == KIN_STREAM_DEPTH ? "depth" : "video");
        return -EINVAL;
    }
    struct kin_strm *s = &dev->s[m->stream];
    s->mode = m;
    s->dev = dev;
    const int u16 = unpacked(&dev->set, m);
    int r = kin_pool_init(&s->pool, dev->set.frame_slots, frame_slot_bytes(&dev->set, m), a);
    if (r) return r;
    s->pool.wake_fd = dev->wake_fd;
    struct kin_sm_sink sink = { sink_acquire, sink_deliver, s };
    r = kin_sm_init(&s->sm, m, dev->set.damage_policy, &sink);
    if (!r && u16) r = kin_sm_set_unpack11(&s->sm, kin_depth_unpack_groups);
    if (r) return r;
    if (avb_tbuf_init(&s->stats_tb, &s->stats_buf[0], &s->stats_buf[1], &s->stats_buf[2])) return -EINVAL;
    uint32_t slot = dev->set.iso_slot;
    if (!slot) {
        int mx = usb_max_iso_packet(dev->cam, m->ep);
        slot = mx > 0 ? (uint32_t)mx : KIN_ISO_SLOT_BYTES; /* 2 x 960-byte transactions per microframe */
    }
    dev->iso_slot = slot;
    struct usb_iso_cfg cfg = { m->ep, dev->set.iso_xfers, dev->set.iso_pkts, slot, on_packet, on_xfer, s };
    r = usb_iso_init(dev->cam, &cfg, a, &s->iso);
    if (r) return r;
    LOG_I("kinect", "%s on ep 0x%02x: %u transfers x %u packets x %u bytes", m->name, m->ep, cfg.n_xfers, cfg.n_pkts, slot);
    return 0;
}

#define USB2_MAX_ISO_PACKET 3072u /* 3 x 1024-byte high-bandwidth transactions per microframe */

static size_t stream_arena_bytes(const struct kin_settings *set, enum kin_mode_id id)
{
    const struct kin_mode *m = kin_mode_get(id);
    if (!m) return 0;
    size_t n = kin_pool_arena_bytes(set->frame_slots, frame_slot_bytes(set, m));
    struct usb_iso_cfg cfg = { m->ep, set->iso_xfers, set->iso_pkts,
                               set->iso_slot ? set->iso_slot : USB2_MAX_ISO_PACKET, NULL, NULL, NULL };
    return n + usb_iso_arena_bytes(&cfg);
}

size_t kin_arena_bytes(const struct kin_settings *s, enum kin_mode_id depth_mode, enum kin_mode_id video_mode)
{
    struct kin_settings d;
    if (!s) { kin_settings_default(&d); s = &d; }
    size_t n = sizeof(struct kin_dev) + 64;
    if (depth_mode != KIN_MODE_NONE) {
        n += (size_t)KIN_DEPTH_W * KIN_DEPTH_H * (2 * sizeof(int32_t) + sizeof(int16_t)) + 3 * 64; /* registration */
        n += stream_arena_bytes(s, depth_mode);
    }
    if (video_mode != KIN_MODE_NONE) n += stream_arena_bytes(s, video_mode);
    return n;
}

/* ---- open / close (control thread) ---- */
void kin_open_siblings(struct kin_dev *dev)
{
    struct kin_desc *d = &dev->desc;
    if (d->model == KIN_MODEL_1414 && d->has_motor) {
        if (usb_open(dev->usb, &d->motor, &dev->motor) == 0 && usb_claim(dev->motor, 0) != 0) {
            LOG_W("kinect", "motor device: cannot claim interface 0; motor/LED disabled");
            usb_close(dev->motor);
            dev->motor = NULL;
        }
    } else if (d->model != KIN_MODEL_1414 && d->has_audio && d->audio_fw_running) {
        if (usb_open(dev->usb, &d->audio, &dev->audio) == 0 && usb_claim(dev->audio, 0) != 0) {
            LOG_W("kinect", "audio device: cannot claim interface 0; motor/LED disabled");
            usb_close(dev->audio);
            dev->audio = NULL;
        }
    } else if (d->model != KIN_MODEL_1414) {
        LOG_W("kinect", "%s: audio firmware not running; motor, LED and accelerometer unavailable", kin_model_name(d->model));
    }
}

/* Interface 0 of the camera. EBUSY means another process holds it: typically the previous instance,
 * still exiting after a kill (its usbfs file is closed last), or libfreenect. It is retried for up to
 * claim_busy_ms before giving up with a message that says how to find the holder. */
int kin_claim_camera(struct kin_dev *dev, unsigned busy_ms)
{
    const struct usb_dev_info *in = &dev->desc.camera;
    uint32_t waited_ms = 0;
    for (;;) {
        int r = usb_claim(dev->cam, KIN_CAM_IFACE);
        if (r != -EBUSY || waited_ms >= busy_ms) {
            if (r == -EBUSY && !busy_ms)
                LOG_E("kinect", "camera %03u/%03u: interface 0 busy: another process holds the Kinect (a previous "
                      "avatarbox not yet gone after an unclean exit, or a libfreenect program); find it with: fuser -v "
                      "/dev/bus/usb/%03u/%03u", in->bus, in->address, in->bus, in->address);
            else if (r == -EBUSY)
                LOG_E("kinect", "camera %03u/%03u: interface 0 still busy after %u ms: another process holds the Kinect "
                      "(a previous avatarbox not yet gone after an unclean exit, or a libfreenect program); "
                      "find it with: fuser -v /dev/bus/usb/%03u/%03u", in->bus, in->address, waited_ms, in->bus,
                      in->address);
            else if (r)
                LOG_E("kinect", "camera: claim interface 0: %s", usb_strerror(r));
            else if (waited_ms)
                LOG_I("kinect", "camera: interface 0 was busy, claimed after %u ms", waited_ms);
            return r;
        }
        if (!waited_ms) LOG_W("kinect", "camera %03u/%03u: interface 0 busy; retrying for up to %u ms", in->bus,
                              in->address, dev->set.claim_busy_ms);
        struct timespec ts = { 0, KIN_CLAIM_RETRY_MS * 1000000L };
        nanosleep(&ts, NULL);
        waited_ms += KIN_CLAIM_RETRY_MS;
    }
}

int kin_open(struct usb_ctx *usb, const char *serial, int index, const struct kin_settings *set,
             enum kin_mode_id depth_mode, enum kin_mode_id video_mode, struct avb_arena *a, struct kin_dev **out)
{
    static struct kin_desc list[KIN_MAX_DEVICES]; /* control thread only */
    int n = kin_list(usb, list, KIN_MAX_DEVICES);
    if (n < 0) return n;
    if (n > KIN_MAX_DEVICES) n = KIN_MAX_DEVICES;
    int pick = -1;
    if (serial && *serial) {
        for (int i = 0; i < n; i++) if (!strcmp(list[i].serial, serial)) pick = i;
        if (pick < 0) { LOG_E("kinect", "no Kinect with serial '%s' (%d found)", serial, n); return -ENOENT; }
    } else {
        if (index < 0 || index >= n) { LOG_E("kinect", "no Kinect #%d (%d found)", index, n); return -ENOENT; }
        pick = index;
    }
    struct kin_dev *dev = AVB_ARENA_NEW(a, struct kin_dev, 1, "kinect device");
    if (!dev) return -ENOMEM;
    dev->usb = usb;
    dev->desc = list[pick];
    if (set) dev->set = *set; else kin_settings_default(&dev->set);
    atomic_init(&dev->gone, 0);
    dev->wake_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (dev->wake_fd < 0) { int e = -errno; LOG_E("kinect", "eventfd: %s", strerror(-e)); return e; }
    int r = usb_open(usb, &dev->desc.camera, &dev->cam);
    if (r) { LOG_E("kinect", "camera open: %s", usb_strerror(r)); close(dev->wake_fd); dev->wake_fd = -1; return r; }
    r = usb_detach_kernel(dev->cam, KIN_CAM_IFACE); /* gspca_kinect */
    if (r < 0) goto fail;
    dev->kernel_detached = r == 1;
    r = kin_claim_camera(dev, dev->set.claim_busy_ms);
    if (r) goto fail;
    if (dev->desc.model == KIN_MODEL_K4W) {
        r = usb_set_alt(dev->cam, KIN_CAM_IFACE, KIN_K4W_ALT); /* K4W streams on alternate setting 1 */
        if (r) { LOG_E("kinect", "K4W camera: alt setting 1: %s", usb_strerror(r)); goto fail; }
    }
    if (dev->set.open_motor) kin_open_siblings(dev);
    r = kin_cam_fetch_calib(dev);
    if (r) goto fail;
    dev->cal_ok = 1;
    if (depth_mode != KIN_MODE_NONE && (r = setup_stream(dev, depth_mode, KIN_STREAM_DEPTH, a))) goto fail;
    if (video_mode != KIN_MODE_NONE && (r = setup_stream(dev, video_mode, KIN_STREAM_VIDEO, a))) goto fail;
    if (depth_mode == KIN_DEPTH_11BIT) {
        dev->reg_ok = kin_reg_init(&dev->reg, &dev->cal, a) == 0;
        if (!dev->reg_ok) LOG_W("kinect", "calibration unusable: no mm / registered depth");
    }
    LOG_I("kinect", "opened %s serial '%s'", kin_model_name(dev->desc.model), dev->desc.serial);
    *out = dev;
    return 0;
fail:
    kin_close(dev);
    return r;
}

void kin_close(struct kin_dev *dev)
{
    if (!dev) return;
    if (dev->cam) kin_stop_streams(dev);
    if (dev->wake_fd >= 0) close(dev->wake_fd);
    dev->wake_fd = -1;
    for (int i = 0; i < 2; i++) {
        if (dev->s[i].iso) usb_iso_free(dev->s[i].iso);
        dev->s[i].iso = NULL;
        if (dev->s[i].mode && dev->s[i].pool.free_fd >= 0) close(dev->s[i].pool.free_fd); /* a mode: the pool was initialised */
        dev->s[i].pool.free_fd = -1;
    }
    if (dev->motor) { usb_release(dev->motor, 0); usb_close(dev->motor); dev->motor = NULL; }
    if (dev->audio) { usb_release(dev->audio, 0); usb_close(dev->audio); dev->audio = NULL; }
    if (dev->cam) {
        if (!atomic_load(&dev->gone)) {
            usb_release(dev->cam, KIN_CAM_IFACE);
            if (dev->kernel_detached) usb_attach_kernel(dev->cam, KIN_CAM_IFACE);
        }
        usb_close(dev->cam);
        dev->cam = NULL;
    }
}

const struct kin_desc *kin_dev_desc(const struct kin_dev *dev) { return &dev->desc; }
const struct kin_calib *kin_calibration(const struct kin_dev *dev) { return dev->cal_ok ? &dev->cal : NULL; }
const struct kin_reg *kin_registration(const struct kin_dev *dev) { return dev->reg_ok ? &dev->reg : NULL; }
int kin_dev_gone(const struct kin_dev *dev) { return atomic_load(&((struct kin_dev *)dev)->gone); }
int kin_dev_failed(const struct kin_dev *dev) { return atomic_load(&((struct kin_dev *)dev)->failed); }

/* ---- start / stop (control thread) and the event loop hook (event thread) ---- */
int kin_start_streams(struct kin_dev *dev)
{
    if (atomic_load(&dev->gone)) return -ENODEV;
    for (int i = 0; i < 2; i++) {
        struct kin_strm *s = &dev->s[i];
        if (!s->mode || atomic_load(&s->running)) continue;
        int r = kin_cam_start(dev, s);
        if (r) { kin_stop_streams(dev); return r; }
    }
    return 0;
}

int kin_stop_streams(struct kin_dev *dev)
{
    int ret = 0;
    for (int i = 1; i >= 0; i--) {
        struct kin_strm *s = &dev->s[i];
        if (!s->mode) continue;
        int r = kin_cam_stop(dev, s);
        if (r && !ret) ret = r;
    }
    return ret;
}

int kin_poll(struct kin_dev *dev, int timeout_ms)
{
    if (atomic_load(&dev->gone)) {
        for (int i = 0; i < 2; i++) kin_cam_stop(dev, &dev->s[i]);
        return -ENODEV;
    }
    int f = atomic_load(&dev->failed);
    if (f) return f;
    int r = usb_handle_events(dev->usb, timeout_ms);
    if (r == -EINTR) r = 0;
    return r;
}

/* ---- the consumer API (processing thread) ---- */
int kin_frame_get(struct kin_dev *dev, int stream, struct kin_frame *f)
{
    if (stream < 0 || stream > 1 || !dev->s[stream].mode) return -EINVAL;
    struct kin_strm *s = &dev->s[stream];
    int slot = kin_pool_get(&s->pool);
    if (slot < 0) return slot;
    f->slot = slot;
    f->data = kin_pool_slot(&s->pool, slot);
    f->bytes = s->pool.slot_bytes;
    f->info = &s->pool.info[slot];
    f->mode = s->mode;
    return 0;
}

int kin_frame_wait(struct kin_dev *dev, int other_fd, int timeout_ms)
{
    if (atomic_load(&dev->gone)) return -ENODEV;
    struct pollfd pf[2] = { { dev->wake_fd, POLLIN, 0 }, { other_fd, POLLIN, 0 } };
    int r = poll(pf, other_fd >= 0 ? 2 : 1, timeout_ms);
    if (r < 0) return errno == EINTR ? -EINTR : -errno;
    if (pf[0].revents & POLLIN) {
        uint64_t n;
        ssize_t rd = read(dev->wake_fd, &n, sizeof n); /* reset: the frames are on the rings already */
        (void)rd;
    }
    if (atomic_load(&dev->gone)) return -ENODEV;
    if (r == 0) return -ETIMEDOUT;
    return (pf[0].revents & POLLIN) ? 0 : 1;
}

void kin_frame_release(struct kin_dev *dev, int stream, const struct kin_frame *f)
{
    if (stream < 0 || stream > 1 || !dev->s[stream].mode) return;
    kin_pool_release(&dev->s[stream].pool, f->slot);
}

int kin_set_backpressure(struct kin_dev *dev, int on)
{
    for (int i = 0; i < 2; i++) {
        if (!dev->s[i].mode) continue;
        int r = kin_pool_set_backpressure(&dev->s[i].pool, on);
        if (r) return r;
    }
    return 0;
}

void kin_stats(struct kin_dev *dev, int stream, struct kin_stream_stats *out)
{
    memset(out, 0, sizeof *out);
    if (stream < 0 || stream > 1 || !dev->s[stream].mode) return;
    struct kin_strm *s = &dev->s[stream];
    const struct kin_stream_stats *p = avb_tbuf_acquire(&s->stats_tb);
    if (!p) p = avb_tbuf_read_buf(&s->stats_tb);
    *out = *p;
    out->frames_stale = atomic_load_explicit(&s->pool.stale, memory_order_relaxed);
}

/* SPDX-License-Identifier: Apache-2.0 */
/* usb_libusb.c — the product backend of usb.h over libusb-1.0 (the only file including libusb.h). */
#include "usb/usb.h"

#include <errno.h>
#include <libusb-1.0/libusb.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/clock.h"
#include "core/log.h"

struct usb_ctx {
    libusb_context *lu;
    libusb_device **list; /* held from usb_list until the next usb_list / usb_exit */
    ssize_t n_list;
    _Atomic(usb_tap_fn) tap;
    void *tapctx;
    _Atomic uint64_t urb_seq;
    pthread_mutex_t ev_lock; /* one event handler at a time: callbacks never run concurrently */
};

struct usb_dev {
    struct usb_ctx *ctx;
    libusb_device_handle *h;
    struct usb_dev_info info;
    _Atomic int used;
};

/* Handles come from a fixed table, so that closing and opening a device again (a reconnect after
 * the Kinect came back) allocates nothing on our side. */
static struct usb_dev dev_table[USB_MAX_OPEN];

static struct usb_dev *dev_take(void)
{
    for (int i = 0; i < USB_MAX_OPEN; i++) {
        int expected = 0;
        if (atomic_compare_exchange_strong(&dev_table[i].used, &expected, 1)) return &dev_table[i];
    }
    return NULL;
}

struct usb_iso {
    struct usb_dev *dev;
    struct usb_iso_cfg cfg;
    struct libusb_transfer *xf[USB_ISO_MAX_XFERS];
    uint64_t urb_id[USB_ISO_MAX_XFERS];
    uint8_t *bufs;
    struct usb_iso_packet *desc; /* n_xfers * n_pkts, for the tap */
    _Atomic int in_flight;
    _Atomic int stopping;
};

int usb_libusb_errno(int code);
int usb_libusb_status_errno(int status);

/* libusb_error -> -errno (numeric values of libusb.h, kept testable without it). */
int usb_libusb_errno(int code)
{
    switch (code) {
    case LIBUSB_SUCCESS: return 0;
    case LIBUSB_ERROR_IO: return -EIO;
    case LIBUSB_ERROR_INVALID_PARAM: return -EINVAL;
    case LIBUSB_ERROR_ACCESS: return -EACCES;
    case LIBUSB_ERROR_NO_DEVICE: return -ENODEV;
    case LIBUSB_ERROR_NOT_FOUND: return -ENOENT;
    case LIBUSB_ERROR_BUSY: return -EBUSY;
    case LIBUSB_ERROR_TIMEOUT: return -ETIMEDOUT;
    case LIBUSB_ERROR_OVERFLOW: return -EOVERFLOW;
    case LIBUSB_ERROR_PIPE: return -EPIPE;
    case LIBUSB_ERROR_INTERRUPTED: return -EINTR;
    case LIBUSB_ERROR_NO_MEM: return -ENOMEM;
    case LIBUSB_ERROR_NOT_SUPPORTED: return -EOPNOTSUPP;
    default: return code > 0 ? code : -EIO;
    }
}

/* libusb_transfer_status -> 0 / -errno (the usbmon-style codes). */
int usb_libusb_status_errno(int status)
{
    switch (status) {
    case LIBUSB_TRANSFER_COMPLETED: return 0;
    case LIBUSB_TRANSFER_TIMED_OUT: return -ETIMEDOUT;
    case LIBUSB_TRANSFER_CANCELLED: return -ECONNRESET;
    case LIBUSB_TRANSFER_STALL: return -EPIPE;
    case LIBUSB_TRANSFER_NO_DEVICE: return -ENODEV;
    case LIBUSB_TRANSFER_OVERFLOW: return -EOVERFLOW;
    default: return -EIO;
    }
}

static void tap_stamp(struct usb_event *ev)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    ev->ts_sec = ts.tv_sec;
    ev->ts_usec = (int32_t)(ts.tv_nsec / 1000);
}

static void tap_emit(struct usb_ctx *ctx, struct usb_event *ev)
{
    usb_tap_fn fn = atomic_load_explicit(&ctx->tap, memory_order_acquire);
    if (!fn) return;
    tap_stamp(ev);
    fn(ctx->tapctx, ev);
}

int usb_init(struct usb_ctx **out)
{
    struct usb_ctx *c = calloc(1, sizeof *c);
    if (!c) return -ENOMEM;
    int r = libusb_init(&c->lu);
    if (r < 0) {
        LOG_E("usb", "libusb_init: %s", libusb_error_name(r));
        free(c);
        return usb_libusb_errno(r);
    }
    atomic_init(&c->tap, NULL);
    atomic_init(&c->urb_seq, 1);
    pthread_mutex_init(&c->ev_lock, NULL);
    *out = c;
    return 0;
}

void usb_exit(struct usb_ctx *ctx)
{
    if (!ctx) return;
    if (ctx->list) libusb_free_device_list(ctx->list, 1);
    libusb_exit(ctx->lu);
    pthread_mutex_destroy(&ctx->ev_lock);
    free(ctx);
}

void usb_set_tap(struct usb_ctx *ctx, usb_tap_fn fn, void *tapctx)
{
    ctx->tapctx = tapctx;
    atomic_store_explicit(&ctx->tap, fn, memory_order_release);
}

int usb_handle_events(struct usb_ctx *ctx, int timeout_ms)
{
    struct timeval tv = { timeout_ms / 1000, (timeout_ms % 1000) * 1000 };
    /* libusb already lets one thread handle events at a time; holding our own lock as well makes
     * that a guarantee of the seam (a libusb stand-in may run callbacks from two threads at once) */
    pthread_mutex_lock(&ctx->ev_lock);
    int r = libusb_handle_events_timeout_completed(ctx->lu, &tv, NULL);
    pthread_mutex_unlock(&ctx->ev_lock);
    return r < 0 ? usb_libusb_errno(r) : 0;
}

int usb_list(struct usb_ctx *ctx, struct usb_dev_info *out, int max)
{
    if (ctx->list) libusb_free_device_list(ctx->list, 1);
    ctx->list = NULL;
    ssize_t n = libusb_get_device_list(ctx->lu, &ctx->list);
    if (n < 0) {
        LOG_E("usb", "libusb_get_device_list: %s", libusb_error_name((int)n));
        ctx->list = NULL;
        return usb_libusb_errno((int)n);
    }
    ctx->n_list = n;
    int k = 0;
    for (ssize_t i = 0; i < n; i++) {
        libusb_device *d = ctx->list[i];
        struct libusb_device_descriptor dd;
        if (libusb_get_device_descriptor(d, &dd) < 0) continue;
        if (k < max) {
            struct usb_dev_info *in = &out[k];
            memset(in, 0, sizeof *in);
            in->vid = dd.idVendor;
            in->pid = dd.idProduct;
            in->bcd_device = dd.bcdDevice;
            in->i_serial = dd.iSerialNumber;
            in->bus = libusb_get_bus_number(d);
            in->address = libusb_get_device_address(d);
            in->port = libusb_get_port_number(d);
            libusb_device *p = libusb_get_parent(d);
            if (p) in->parent_id = ((uint32_t)libusb_get_bus_number(p) << 8 | libusb_get_device_address(p)) + 1;
            struct libusb_config_descriptor *cd;
            if (libusb_get_active_config_descriptor(d, &cd) == 0) {
                in->num_interfaces = cd->bNumInterfaces;
                libusb_free_config_descriptor(cd);
            }
            in->handle = (int)i;
        }
        k++;
    }
    return k;
}

int usb_open(struct usb_ctx *ctx, const struct usb_dev_info *info, struct usb_dev **out)
{
    if (!ctx->list || info->handle < 0 || info->handle >= ctx->n_list) return -ENOENT;
    struct usb_dev *d = dev_take();
    if (!d) { LOG_E("usb", "open %03u/%03u: more than %d devices open", info->bus, info->address, USB_MAX_OPEN); return -EMFILE; }
    int r = libusb_open(ctx->list[info->handle], &d->h);
    if (r < 0) {
        LOG_E("usb", "open %03u/%03u %04x:%04x: %s", info->bus, info->address, info->vid, info->pid,
              libusb_error_name(r));
        atomic_store(&d->used, 0);
        return usb_libusb_errno(r);
    }
    d->ctx = ctx;
    d->info = *info;
    *out = d;
    return 0;
}

void usb_close(struct usb_dev *dev)
{
    if (!dev) return;
    libusb_close(dev->h);
    dev->h = NULL;
    atomic_store(&dev->used, 0);
}

const struct usb_dev_info *usb_dev_info(const struct usb_dev *dev) { return &dev->info; }

int usb_get_string(struct usb_dev *dev, uint8_t index, char *buf, size_t len)
{
    if (!index) return -ENOENT;
    int r = libusb_get_string_descriptor_ascii(dev->h, index, (unsigned char *)buf, (int)len);
    if (r < 0) return usb_libusb_errno(r);
    if ((size_t)r >= len) r = (int)len - 1;
    buf[r] = 0;
    return r;
}

int usb_claim(struct usb_dev *dev, int iface) { return usb_libusb_errno(libusb_claim_interface(dev->h, iface)); }
int usb_release(struct usb_dev *dev, int iface) { return usb_libusb_errno(libusb_release_interface(dev->h, iface)); }
int usb_set_alt(struct usb_dev *dev, int iface, int alt)
{
    return usb_libusb_errno(libusb_set_interface_alt_setting(dev->h, iface, alt));
}
int usb_detach_kernel(struct usb_dev *dev, int iface)
{
    int r = libusb_kernel_driver_active(dev->h, iface);
    if (r == 0) return 0;
    if (r < 0) return r == LIBUSB_ERROR_NOT_SUPPORTED ? 0 : usb_libusb_errno(r);
    r = libusb_detach_kernel_driver(dev->h, iface);
    return r < 0 ? usb_libusb_errno(r) : 1;
}
int usb_attach_kernel(struct usb_dev *dev, int iface) { return usb_libusb_errno(libusb_attach_kernel_driver(dev->h, iface)); }
int usb_reset(struct usb_dev *dev) { return usb_libusb_errno(libusb_reset_device(dev->h)); }
int usb_max_iso_packet(struct usb_dev *dev, uint8_t ep)
{
    int r = libusb_get_max_iso_packet_size(libusb_get_device(dev->h), ep);
    return r < 0 ? usb_libusb_errno(r) : r;
}

static void tap_base(struct usb_event *ev, const struct usb_dev *dev, uint64_t id, char type, uint8_t xt, uint8_t ep)
{
    memset(ev, 0, sizeof *ev);
    ev->urb_id = id;
    ev->type = type;
    ev->xfer_type = xt;
    ev->endpoint = ep;
    ev->devnum = dev->info.address;
    ev->busnum = dev->info.bus;
}

int usb_control(struct usb_dev *dev, uint8_t req_type, uint8_t req, uint16_t value, uint16_t index,
                uint8_t *data, uint16_t len, unsigned timeout_ms)
{
    struct usb_ctx *c = dev->ctx;
    int tapping = atomic_load_explicit(&c->tap, memory_order_relaxed) != NULL;
    uint64_t id = 0;
    uint8_t ep = req_type & 0x80;
    struct usb_event ev;
    if (tapping) {
        id = atomic_fetch_add(&c->urb_seq, 1);
        tap_base(&ev, dev, id, 'S', USB_XFER_CONTROL, ep);
        ev.status = -EINPROGRESS;
        ev.length = len;
        ev.has_setup = 1;
        uint8_t s[8] = { req_type, req, (uint8_t)value, (uint8_t)(value >> 8), (uint8_t)index,
                         (uint8_t)(index >> 8), (uint8_t)len, (uint8_t)(len >> 8) };
        memcpy(ev.setup, s, 8);
        if (!ep && len) { ev.data = data; ev.data_len = len; }
        tap_emit(c, &ev);
    }
    int r = libusb_control_transfer(dev->h, req_type, req, value, index, data, len, timeout_ms);
    int ret = r < 0 ? usb_libusb_errno(r) : r;
    if (tapping) {
        tap_base(&ev, dev, id, 'C', USB_XFER_CONTROL, ep);
        ev.status = ret < 0 ? ret : 0;
        ev.length = ret < 0 ? 0 : (uint32_t)ret;
        if (ep && ret > 0) { ev.data = data; ev.data_len = (uint32_t)ret; }
        tap_emit(c, &ev);
    }
    return ret;
}

int usb_bulk(struct usb_dev *dev, uint8_t ep, uint8_t *data, int len, int *done, unsigned timeout_ms)
{
    struct usb_ctx *c = dev->ctx;
    int tapping = atomic_load_explicit(&c->tap, memory_order_relaxed) != NULL;
    uint64_t id = 0;
    struct usb_event ev;
    if (tapping) {
        id = atomic_fetch_add(&c->urb_seq, 1);
        tap_base(&ev, dev, id, 'S', USB_XFER_BULK, ep);
        ev.status = -EINPROGRESS;
        ev.length = (uint32_t)len;
        if (!(ep & 0x80)) { ev.data = data; ev.data_len = (uint32_t)len; }
        tap_emit(c, &ev);
    }
    int got = 0;
    int r = libusb_bulk_transfer(dev->h, ep, data, len, &got, timeout_ms);
    int ret = usb_libusb_errno(r);
    if (done) *done = got;
    if (tapping) {
        tap_base(&ev, dev, id, 'C', USB_XFER_BULK, ep);
        ev.status = ret;
        ev.length = (uint32_t)got;
        if ((ep & 0x80) && got > 0) { ev.data = data; ev.data_len = (uint32_t)got; }
        tap_emit(c, &ev);
    }
    return ret;
}

/* ---- isochronous streams ---- */

static void tap_iso(struct usb_iso *iso, int k, char type, int status)
{
    struct usb_ctx *c = iso->dev->ctx;
    if (!atomic_load_explicit(&c->tap, memory_order_relaxed)) return;
    struct libusb_transfer *t = iso->xf[k];
    struct usb_iso_packet *d = iso->desc + (size_t)k * iso->cfg.n_pkts;
    struct usb_event ev;
    if (type == 'S') iso->urb_id[k] = atomic_fetch_add(&c->urb_seq, 1);
    tap_base(&ev, iso->dev, iso->urb_id[k], type, USB_XFER_ISO, iso->cfg.ep);
    uint32_t sum = 0, extent = 0;
    for (int i = 0; i < iso->cfg.n_pkts; i++) {
        d[i].offset = (uint32_t)i * iso->cfg.slot;
        if (type != 'C') {
            d[i].status = -EXDEV; /* what usbmon shows for not-yet-done descriptors */
            d[i].length = iso->cfg.slot;
        } else {
            d[i].status = usb_libusb_status_errno(t->iso_packet_desc[i].status);
            d[i].length = t->iso_packet_desc[i].actual_length;
            sum += d[i].length;
            if (d[i].length) extent = d[i].offset + d[i].length;
        }
    }
    ev.status = type == 'S' ? -EINPROGRESS : status; /* 'E': the submission error */
    ev.length = type == 'C' ? sum : (uint32_t)t->length;
    if (type == 'C' && extent) { ev.data = t->buffer; ev.data_len = extent; }
    ev.n_iso = iso->cfg.n_pkts;
    ev.iso = d;
    ev.interval = 1;
    tap_emit(c, &ev);
}

static void LIBUSB_CALL iso_cb(struct libusb_transfer *t)
{
    struct usb_iso *iso = t->user_data;
    int k = 0;
    while (k < iso->cfg.n_xfers && iso->xf[k] != t) k++;
    int status = usb_libusb_status_errno(t->status);
    tap_iso(iso, k, 'C', status);
    if (status == 0 && !atomic_load(&iso->stopping)) {
        for (int i = 0; i < t->num_iso_packets; i++)
            iso->cfg.on_packet(iso->cfg.cb_ctx, t->buffer + (size_t)i * iso->cfg.slot,
                               t->iso_packet_desc[i].actual_length,
                               usb_libusb_status_errno(t->iso_packet_desc[i].status));
    }
    int resub = 0;
    if (!atomic_load(&iso->stopping) && status != -ENODEV && status != -ECONNRESET) {
        tap_iso(iso, k, 'S', 0);
        int r = libusb_submit_transfer(t);
        resub = usb_libusb_errno(r);
        if (resub) tap_iso(iso, k, 'E', resub);
    }
    int done = atomic_load(&iso->stopping) || status == -ENODEV || status == -ECONNRESET || resub;
    /* the driver's callback runs before the count drops, so nothing of this transfer runs after
     * usb_iso_stop has returned */
    if (iso->cfg.on_xfer) iso->cfg.on_xfer(iso->cfg.cb_ctx, status, resub);
    if (done) atomic_fetch_sub(&iso->in_flight, 1);
}

size_t usb_iso_arena_bytes(const struct usb_iso_cfg *cfg)
{
    return (size_t)cfg->n_xfers * cfg->n_pkts * cfg->slot + 64 +
           (size_t)cfg->n_xfers * cfg->n_pkts * sizeof(struct usb_iso_packet) + 64 + sizeof(struct usb_iso) + 64;
}

int usb_iso_init(struct usb_dev *dev, const struct usb_iso_cfg *cfg, struct avb_arena *arena, struct usb_iso **out)
{
    if (!cfg->n_xfers || cfg->n_xfers > USB_ISO_MAX_XFERS || !cfg->n_pkts || cfg->n_pkts > USB_ISO_MAX_PKTS ||
        !cfg->slot || !cfg->on_packet) {
        LOG_E("usb", "iso ep 0x%02x: bad layout %u x %u x %u", cfg->ep, cfg->n_xfers, cfg->n_pkts, cfg->slot);
        return -EINVAL;
    }
    struct usb_iso *iso = avb_arena_alloc(arena, sizeof *iso, 64, "usb iso");
    uint8_t *bufs = avb_arena_alloc(arena, (size_t)cfg->n_xfers * cfg->n_pkts * cfg->slot, 64, "usb iso buffers");
    struct usb_iso_packet *desc = AVB_ARENA_NEW(arena, struct usb_iso_packet, cfg->n_xfers * cfg->n_pkts, "usb iso desc");
    if (!iso || !bufs || !desc) return -ENOMEM;
    iso->dev = dev;
    iso->cfg = *cfg;
    iso->bufs = bufs;
    iso->desc = desc;
    atomic_init(&iso->in_flight, 0);
    atomic_init(&iso->stopping, 0);
    for (int k = 0; k < cfg->n_xfers; k++) {
        struct libusb_transfer *t = libusb_alloc_transfer(cfg->n_pkts);
        if (!t) { usb_iso_free(iso); return -ENOMEM; }
        libusb_fill_iso_transfer(t, dev->h, cfg->ep, bufs + (size_t)k * cfg->n_pkts * cfg->slot,
                                 (int)(cfg->n_pkts * cfg->slot), cfg->n_pkts, iso_cb, iso, 0);
        libusb_set_iso_packet_lengths(t, cfg->slot);
        iso->xf[k] = t;
    }
    *out = iso;
    return 0;
}

int usb_iso_start(struct usb_iso *iso)
{
    if (atomic_load(&iso->in_flight)) return -EBUSY;
    atomic_store(&iso->stopping, 0);
    for (int k = 0; k < iso->cfg.n_xfers; k++) {
        for (int i = 0; i < iso->cfg.n_pkts; i++) iso->xf[k]->iso_packet_desc[i].length = iso->cfg.slot;
        tap_iso(iso, k, 'S', 0);
        int r = libusb_submit_transfer(iso->xf[k]);
        if (r < 0) {
            tap_iso(iso, k, 'E', usb_libusb_errno(r));
            LOG_E("usb", "iso ep 0x%02x: submit transfer %d: %s", iso->cfg.ep, k, libusb_error_name(r));
            usb_iso_stop(iso, 1000);
            return usb_libusb_errno(r);
        }
        atomic_fetch_add(&iso->in_flight, 1);
    }
    return 0;
}

int usb_iso_stop(struct usb_iso *iso, int timeout_ms)
{
    atomic_store(&iso->stopping, 1);
    for (int k = 0; k < iso->cfg.n_xfers; k++)
        if (iso->xf[k]) libusb_cancel_transfer(iso->xf[k]); /* NOT_FOUND for idle ones: fine */
    uint64_t deadline = avb_now_ns() + (uint64_t)timeout_ms * 1000000ull;
    while (atomic_load(&iso->in_flight) > 0) {
        if (avb_now_ns() > deadline) {
            LOG_E("usb", "iso ep 0x%02x: %d transfers never called back after cancel", iso->cfg.ep,
                  atomic_load(&iso->in_flight));
            return -ETIMEDOUT;
        }
        usb_handle_events(iso->dev->ctx, 50);
    }
    return 0;
}

int usb_iso_rebind(struct usb_iso *iso, struct usb_dev *dev)
{
    if (atomic_load(&iso->in_flight)) return -EBUSY;
    iso->dev = dev;
    for (int k = 0; k < iso->cfg.n_xfers; k++)
        if (iso->xf[k]) iso->xf[k]->dev_handle = dev->h;
    return 0;
}

int usb_iso_in_flight(const struct usb_iso *iso) { return atomic_load(&((struct usb_iso *)iso)->in_flight); }

void usb_iso_free(struct usb_iso *iso)
{
    if (!iso) return;
    if (atomic_load(&iso->in_flight)) usb_iso_stop(iso, 2000);
    if (atomic_load(&iso->in_flight)) return; /* still owned by libusb: leak rather than crash */
    for (int k = 0; k < iso->cfg.n_xfers; k++) {
        if (iso->xf[k]) libusb_free_transfer(iso->xf[k]);
        iso->xf[k] = NULL;
    }
}

const char *usb_strerror(int err)
{
    switch (-err) {
    case 0: return "ok";
    case ENODEV: return "ENODEV (device gone)";
    case EPIPE: return "EPIPE (stall)";
    case ETIMEDOUT: return "ETIMEDOUT";
    case ECONNRESET: return "ECONNRESET (cancelled)";
    case EBUSY: return "EBUSY";
    case EACCES: return "EACCES (permission)";
    case ENOENT: return "ENOENT";
    case EOVERFLOW: return "EOVERFLOW";
    case EIO: return "EIO";
    case EINVAL: return "EINVAL";
    case EPROTO: return "EPROTO (protocol)";
    case ENOMEM: return "ENOMEM";
    case EOPNOTSUPP: return "EOPNOTSUPP";
    case EINTR: return "EINTR";
    default: return "error";
    }
}

int usb_backend_version(char *buf, size_t len)
{
    const struct libusb_version *v = libusb_get_version();
    return snprintf(buf, len, "libusb %u.%u.%u.%u%s", v->major, v->minor, v->micro, v->nano, v->rc ? v->rc : "");
}

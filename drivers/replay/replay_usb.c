/* SPDX-License-Identifier: Apache-2.0 */
/* replay_usb.c — the libusb API around the replay model: context and environment, device listing,
 * descriptors, handles, interfaces, synchronous transfers and the polling/locking calls. Every
 * exported libusb-1.0.26 function exists here so that nothing falls through to the real libusb with
 * one of our objects. Calls on a device that left return LIBUSB_ERROR_NO_DEVICE. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>
#include "replay/replay.h"
#include "core/log.h"

struct rp_state rp = { .lock = PTHREAD_MUTEX_INITIALIZER, .event_fd = -1 };

__attribute__((constructor)) static void rp_ctor(void)
{
    pthread_condattr_t a;
    pthread_condattr_init(&a);
    pthread_condattr_setclock(&a, CLOCK_MONOTONIC);
    pthread_cond_init(&rp.cond, &a);
    pthread_condattr_destroy(&a);
    rp.cond_ready = 1;
}

__attribute__((destructor)) static void rp_dtor(void)
{
    if (rp.loaded) rp_write_stats();
}

static int parse_env(void)
{
    const char *p = getenv("AVATARBOX_REPLAY");
    if (!p || !*p) {
        LOG_E("replay", "AVATARBOX_REPLAY is not set: it must name the capture (.pcap) to replay");
        return -EINVAL;
    }
    if (strlen(p) >= sizeof rp.path) { LOG_E("replay", "AVATARBOX_REPLAY: path too long: %s", p); return -ENAMETOOLONG; }
    snprintf(rp.path, sizeof rp.path, "%s", p);
    const char *s = getenv("AVATARBOX_REPLAY_SPEED");
    rp.speed_q16 = 65536;
    if (s && *s) {
        char *end;
        double v = strtod(s, &end);
        if (*end || v < 0 || v > 10000) {
            LOG_E("replay", "AVATARBOX_REPLAY_SPEED=%s: want a factor 0..10000 (0 = as fast as taken)", s);
            return -EINVAL;
        }
        rp.speed_q16 = (uint32_t)(v * 65536.0 + 0.5);
        if (v > 0 && rp.speed_q16 == 0) rp.speed_q16 = 1;
    }
    const char *l = getenv("AVATARBOX_REPLAY_LOOP");
    rp.loop = l && (!strcmp(l, "1") || !strcasecmp(l, "yes") || !strcasecmp(l, "true") || !strcasecmp(l, "on"));
    const char *st = getenv("AVATARBOX_REPLAY_STATS");
    snprintf(rp.stats_path, sizeof rp.stats_path, "%s", st ? st : "");
    return rp_hp_parse_env();
}

static int errno_to_libusb(int e)
{
    switch (e) {
    case -ENOENT: return LIBUSB_ERROR_NOT_FOUND;
    case -ENOMEM: return LIBUSB_ERROR_NO_MEM;
    case -EACCES: return LIBUSB_ERROR_ACCESS;
    case -EINVAL: return LIBUSB_ERROR_IO;
    default: return LIBUSB_ERROR_OTHER;
    }
}

int libusb_init(libusb_context **ctx)
{
    pthread_mutex_lock(&rp.lock);
    int r = 0;
    if (rp.refs == 0) {
        memset(&rp.st, 0, sizeof rp.st);
        memset(rp.handles, 0, sizeof rp.handles);
        rp_xfer_reset();
        if ((r = parse_env()) == 0) r = rp_index_load();
        if (r < 0) { pthread_mutex_unlock(&rp.lock); return errno_to_libusb(r); }
        rp.event_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
        rp.event_armed = 0;
        rp.loaded = 1;
        rp.ctx.magic = 0x52504C59; /* "RPLY" */
    }
    rp.refs++;
    if (ctx) *ctx = &rp.ctx;
    pthread_mutex_unlock(&rp.lock);
    return 0;
}

void libusb_exit(libusb_context *ctx)
{
    (void)ctx;
    pthread_mutex_lock(&rp.lock);
    if (rp.refs > 0 && --rp.refs == 0) {
        rp_write_stats();
        rp_index_unload();
        rp_xfer_reset();
        if (rp.event_fd >= 0) close(rp.event_fd);
        rp.event_fd = -1;
        rp.loaded = 0;
    }
    pthread_mutex_unlock(&rp.lock);
}

void libusb_set_debug(libusb_context *ctx, int level) { (void)ctx; (void)level; }
void libusb_set_log_cb(libusb_context *ctx, libusb_log_cb cb, int mode) { (void)ctx; (void)cb; (void)mode; }
int libusb_set_option(libusb_context *ctx, enum libusb_option option, ...) { (void)ctx; (void)option; return 0; }
int libusb_setlocale(const char *locale) { (void)locale; return 0; }

const struct libusb_version *libusb_get_version(void)
{
    static const struct libusb_version v = { 1, 0, 26, 11724, "-replay", "avatarbox replay" };
    return &v;
}

int libusb_has_capability(uint32_t cap) { return cap == LIBUSB_CAP_HAS_CAPABILITY; }

static const struct { int code; const char *name, *text; } errs[] = {
    { LIBUSB_SUCCESS, "LIBUSB_SUCCESS", "Success" },
    { LIBUSB_ERROR_IO, "LIBUSB_ERROR_IO", "Input/Output Error" },
    { LIBUSB_ERROR_INVALID_PARAM, "LIBUSB_ERROR_INVALID_PARAM", "Invalid parameter" },
    { LIBUSB_ERROR_ACCESS, "LIBUSB_ERROR_ACCESS", "Access denied (insufficient permissions)" },
    { LIBUSB_ERROR_NO_DEVICE, "LIBUSB_ERROR_NO_DEVICE", "No such device (it may have been disconnected)" },
    { LIBUSB_ERROR_NOT_FOUND, "LIBUSB_ERROR_NOT_FOUND", "Entity not found" },
    { LIBUSB_ERROR_BUSY, "LIBUSB_ERROR_BUSY", "Resource busy" },
    { LIBUSB_ERROR_TIMEOUT, "LIBUSB_ERROR_TIMEOUT", "Operation timed out" },
    { LIBUSB_ERROR_OVERFLOW, "LIBUSB_ERROR_OVERFLOW", "Overflow" },
    { LIBUSB_ERROR_PIPE, "LIBUSB_ERROR_PIPE", "Pipe error" },
    { LIBUSB_ERROR_INTERRUPTED, "LIBUSB_ERROR_INTERRUPTED", "System call interrupted (perhaps due to signal)" },
    { LIBUSB_ERROR_NO_MEM, "LIBUSB_ERROR_NO_MEM", "Insufficient memory" },
    { LIBUSB_ERROR_NOT_SUPPORTED, "LIBUSB_ERROR_NOT_SUPPORTED", "Operation not supported or unimplemented on this platform" },
    { LIBUSB_ERROR_OTHER, "LIBUSB_ERROR_OTHER", "Other error" },
};
static const char *const xfer_names[] = { "LIBUSB_TRANSFER_COMPLETED", "LIBUSB_TRANSFER_ERROR",
    "LIBUSB_TRANSFER_TIMED_OUT", "LIBUSB_TRANSFER_CANCELLED", "LIBUSB_TRANSFER_STALL",
    "LIBUSB_TRANSFER_NO_DEVICE", "LIBUSB_TRANSFER_OVERFLOW" };

const char *libusb_error_name(int code)
{
    for (size_t i = 0; i < AVB_COUNTOF(errs); i++) if (errs[i].code == code) return errs[i].name;
    if (code >= 0 && code <= LIBUSB_TRANSFER_OVERFLOW) return xfer_names[code];
    return "**UNKNOWN**";
}

const char *libusb_strerror(int code)
{
    for (size_t i = 0; i < AVB_COUNTOF(errs); i++) if (errs[i].code == code) return errs[i].text;
    return "Unknown error";
}

/* ---- listing and descriptors ---- */

ssize_t libusb_get_device_list(libusb_context *ctx, libusb_device ***list)
{
    (void)ctx;
    pthread_mutex_lock(&rp.lock);
    if (!rp.loaded) { pthread_mutex_unlock(&rp.lock); return LIBUSB_ERROR_INVALID_PARAM; }
    static libusb_device *out[RP_MAX_DEVS + 1];
    int n = 0;
    rp_hp_tick(avb_now_ns(), NULL); /* a device due back is listed again */
    for (int i = 0; rp.list[i]; i++) if (!rp.list[i]->gone) out[n++] = rp.list[i]; /* a device that left is unlisted */
    out[n] = NULL;
    *list = out;
    pthread_mutex_unlock(&rp.lock);
    return n;
}

void libusb_free_device_list(libusb_device **list, int unref) { (void)list; (void)unref; }
libusb_device *libusb_ref_device(libusb_device *dev) { return dev; }
void libusb_unref_device(libusb_device *dev) { (void)dev; }

int libusb_get_device_descriptor(libusb_device *dev, struct libusb_device_descriptor *desc)
{
    *desc = dev->desc;
    return 0;
}

int libusb_get_active_config_descriptor(libusb_device *dev, struct libusb_config_descriptor **config)
{
    *config = &dev->cfg;
    return 0;
}

int libusb_get_config_descriptor(libusb_device *dev, uint8_t index, struct libusb_config_descriptor **config)
{
    if (index != 0) return LIBUSB_ERROR_NOT_FOUND;
    *config = &dev->cfg;
    return 0;
}

int libusb_get_config_descriptor_by_value(libusb_device *dev, uint8_t value, struct libusb_config_descriptor **config)
{
    if (value != dev->cfg.bConfigurationValue) return LIBUSB_ERROR_NOT_FOUND;
    *config = &dev->cfg;
    return 0;
}

void libusb_free_config_descriptor(struct libusb_config_descriptor *config) { (void)config; }

int libusb_get_ss_endpoint_companion_descriptor(libusb_context *ctx, const struct libusb_endpoint_descriptor *ep,
                                                struct libusb_ss_endpoint_companion_descriptor **out)
{ (void)ctx; (void)ep; *out = NULL; return LIBUSB_ERROR_NOT_FOUND; }
void libusb_free_ss_endpoint_companion_descriptor(struct libusb_ss_endpoint_companion_descriptor *d) { (void)d; }
int libusb_get_bos_descriptor(libusb_device_handle *h, struct libusb_bos_descriptor **bos)
{ (void)h; *bos = NULL; return LIBUSB_ERROR_PIPE; } /* USB 2.0 devices have no BOS */
void libusb_free_bos_descriptor(struct libusb_bos_descriptor *bos) { (void)bos; }
int libusb_get_usb_2_0_extension_descriptor(libusb_context *ctx, struct libusb_bos_dev_capability_descriptor *c,
                                            struct libusb_usb_2_0_extension_descriptor **out)
{ (void)ctx; (void)c; *out = NULL; return LIBUSB_ERROR_NOT_FOUND; }
void libusb_free_usb_2_0_extension_descriptor(struct libusb_usb_2_0_extension_descriptor *d) { (void)d; }
int libusb_get_ss_usb_device_capability_descriptor(libusb_context *ctx, struct libusb_bos_dev_capability_descriptor *c,
                                                   struct libusb_ss_usb_device_capability_descriptor **out)
{ (void)ctx; (void)c; *out = NULL; return LIBUSB_ERROR_NOT_FOUND; }
void libusb_free_ss_usb_device_capability_descriptor(struct libusb_ss_usb_device_capability_descriptor *d) { (void)d; }
int libusb_get_container_id_descriptor(libusb_context *ctx, struct libusb_bos_dev_capability_descriptor *c,
                                       struct libusb_container_id_descriptor **out)
{ (void)ctx; (void)c; *out = NULL; return LIBUSB_ERROR_NOT_FOUND; }
void libusb_free_container_id_descriptor(struct libusb_container_id_descriptor *d) { (void)d; }

uint8_t libusb_get_bus_number(libusb_device *dev) { return (uint8_t)dev->bus; }
uint8_t libusb_get_device_address(libusb_device *dev) { return dev->addr; }
uint8_t libusb_get_port_number(libusb_device *dev) { return dev->port; }
libusb_device *libusb_get_parent(libusb_device *dev) { return dev->parent; }
int libusb_get_device_speed(libusb_device *dev) { (void)dev; return LIBUSB_SPEED_HIGH; }

int libusb_get_port_numbers(libusb_device *dev, uint8_t *ports, int len)
{
    int n = 0;
    for (libusb_device *d = dev; d && d->parent; d = d->parent) n++; /* depth below the root hub */
    if (n > len) return LIBUSB_ERROR_OVERFLOW;
    int i = n;
    for (libusb_device *d = dev; d && d->parent; d = d->parent) ports[--i] = d->port;
    return n;
}

int libusb_get_port_path(libusb_context *ctx, libusb_device *dev, uint8_t *path, uint8_t len)
{
    (void)ctx;
    return libusb_get_port_numbers(dev, path, len);
}

static const struct libusb_endpoint_descriptor *find_ep(libusb_device *dev, unsigned char ep)
{
    for (int i = 0; i < dev->cfg.bNumInterfaces && i < RP_MAX_IFACES; i++)
        for (int a = 0; a < dev->ifs[i].num_altsetting; a++)
            for (int e = 0; e < dev->alts[i][a].bNumEndpoints; e++)
                if (dev->eps[i][a][e].bEndpointAddress == ep) return &dev->eps[i][a][e];
    return NULL;
}

int libusb_get_max_packet_size(libusb_device *dev, unsigned char ep)
{
    const struct libusb_endpoint_descriptor *e = find_ep(dev, ep);
    return e ? e->wMaxPacketSize & 0x7ff : LIBUSB_ERROR_NOT_FOUND;
}

int libusb_get_max_iso_packet_size(libusb_device *dev, unsigned char ep)
{
    const struct libusb_endpoint_descriptor *e = find_ep(dev, ep);
    if (!e) return LIBUSB_ERROR_NOT_FOUND;
    int t = e->bmAttributes & 3, size = e->wMaxPacketSize & 0x7ff;
    if (t == LIBUSB_TRANSFER_TYPE_ISOCHRONOUS || t == LIBUSB_TRANSFER_TYPE_INTERRUPT)
        size *= 1 + ((e->wMaxPacketSize >> 11) & 3); /* high-bandwidth transactions per microframe */
    return size;
}

/* ---- handles ---- */

int libusb_open(libusb_device *dev, libusb_device_handle **out)
{
    pthread_mutex_lock(&rp.lock);
    int r = LIBUSB_ERROR_NO_MEM;
    rp_hp_tick(avb_now_ns(), NULL);
    if (dev->gone) r = LIBUSB_ERROR_NO_DEVICE;
    else for (int i = 0; i < RP_MAX_HANDLES; i++)
        if (!rp.handles[i].used) {
            rp.handles[i] = (struct libusb_device_handle){ dev, 1, 0 };
            *out = &rp.handles[i];
            rp_hp_opened(&rp.handles[i]);
            r = 0;
            break;
        }
    pthread_mutex_unlock(&rp.lock);
    return r;
}

libusb_device_handle *libusb_open_device_with_vid_pid(libusb_context *ctx, uint16_t vid, uint16_t pid)
{
    (void)ctx;
    libusb_device_handle *h = NULL;
    for (int i = 0; rp.list[i]; i++)
        if (rp.list[i]->desc.idVendor == vid && rp.list[i]->desc.idProduct == pid) {
            if (libusb_open(rp.list[i], &h) != 0) h = NULL;
            break;
        }
    return h;
}

int libusb_wrap_sys_device(libusb_context *ctx, intptr_t sys_dev, libusb_device_handle **h)
{ (void)ctx; (void)sys_dev; (void)h; return LIBUSB_ERROR_NOT_SUPPORTED; }

void libusb_close(libusb_device_handle *h)
{
    if (!h) return;
    pthread_mutex_lock(&rp.lock);
    if (!rp_hp_stale(h)) h->dev->claimed &= ~h->claimed; /* a dead handle's claims went with the device */
    h->used = 0;
    pthread_mutex_unlock(&rp.lock);
}

libusb_device *libusb_get_device(libusb_device_handle *h) { return h->dev; }

static int iface_ok(libusb_device_handle *h, int iface)
{
    if (h->dev->gone || rp_hp_stale(h)) return LIBUSB_ERROR_NO_DEVICE;
    if (iface < 0 || iface >= h->dev->cfg.bNumInterfaces || iface >= RP_MAX_IFACES) return LIBUSB_ERROR_NOT_FOUND;
    return 0;
}

int libusb_claim_interface(libusb_device_handle *h, int iface)
{
    pthread_mutex_lock(&rp.lock);
    int r = iface_ok(h, iface);
    if (!r && (h->dev->claimed & (1u << iface)) && !(h->claimed & (1u << iface))) r = LIBUSB_ERROR_BUSY;
    if (!r) r = rp_hp_claim_fault(h->dev);
    if (!r) { h->claimed |= 1u << iface; h->dev->claimed |= 1u << iface; }
    pthread_mutex_unlock(&rp.lock);
    return r;
}

int libusb_release_interface(libusb_device_handle *h, int iface)
{
    pthread_mutex_lock(&rp.lock);
    int r = iface_ok(h, iface);
    if (!r && !(h->claimed & (1u << iface))) r = LIBUSB_ERROR_NOT_FOUND;
    if (!r) { h->claimed &= ~(1u << iface); h->dev->claimed &= ~(1u << iface); }
    pthread_mutex_unlock(&rp.lock);
    return r;
}

int libusb_set_interface_alt_setting(libusb_device_handle *h, int iface, int alt)
{
    pthread_mutex_lock(&rp.lock);
    int r = iface_ok(h, iface);
    if (!r && !(h->claimed & (1u << iface))) r = LIBUSB_ERROR_NOT_FOUND;
    if (!r && (alt < 0 || alt >= h->dev->ifs[iface].num_altsetting)) r = LIBUSB_ERROR_NOT_FOUND;
    if (!r) h->dev->alt[iface] = alt;
    pthread_mutex_unlock(&rp.lock);
    return r;
}

static int dev_ok(libusb_device_handle *h)
{
    pthread_mutex_lock(&rp.lock);
    int r = h->dev->gone || rp_hp_stale(h) ? LIBUSB_ERROR_NO_DEVICE : 0;
    pthread_mutex_unlock(&rp.lock);
    return r;
}

int libusb_get_configuration(libusb_device_handle *h, int *config)
{
    int r = dev_ok(h);
    if (!r) *config = h->dev->cfg.bConfigurationValue;
    return r;
}

int libusb_set_configuration(libusb_device_handle *h, int config)
{
    int r = dev_ok(h);
    return r ? r : (config == -1 || config == h->dev->cfg.bConfigurationValue) ? 0 : LIBUSB_ERROR_NOT_FOUND;
}

int libusb_clear_halt(libusb_device_handle *h, unsigned char ep) { (void)ep; return dev_ok(h); }
int libusb_reset_device(libusb_device_handle *h) { return dev_ok(h); }
int libusb_kernel_driver_active(libusb_device_handle *h, int iface) { (void)iface; int r = dev_ok(h); return r ? r : 0; }
int libusb_detach_kernel_driver(libusb_device_handle *h, int iface)
{ (void)iface; int r = dev_ok(h); return r ? r : LIBUSB_ERROR_NOT_FOUND; } /* no kernel driver bound */
int libusb_attach_kernel_driver(libusb_device_handle *h, int iface)
{ (void)iface; int r = dev_ok(h); return r ? r : LIBUSB_ERROR_NOT_FOUND; }
int libusb_set_auto_detach_kernel_driver(libusb_device_handle *h, int enable) { (void)h; (void)enable; return 0; }
int libusb_alloc_streams(libusb_device_handle *h, uint32_t n, unsigned char *eps, int neps)
{ (void)h; (void)n; (void)eps; (void)neps; return LIBUSB_ERROR_NOT_SUPPORTED; }
int libusb_free_streams(libusb_device_handle *h, unsigned char *eps, int neps)
{ (void)h; (void)eps; (void)neps; return LIBUSB_ERROR_NOT_SUPPORTED; }
unsigned char *libusb_dev_mem_alloc(libusb_device_handle *h, size_t len) { (void)h; (void)len; return NULL; }
int libusb_dev_mem_free(libusb_device_handle *h, unsigned char *b, size_t len) { (void)h; (void)b; (void)len; return LIBUSB_ERROR_NOT_SUPPORTED; }
void libusb_transfer_set_stream_id(struct libusb_transfer *t, uint32_t id) { (void)t; (void)id; }
uint32_t libusb_transfer_get_stream_id(struct libusb_transfer *t) { (void)t; return 0; }

/* ---- synchronous transfers ---- */

int libusb_control_transfer(libusb_device_handle *h, uint8_t rt, uint8_t rq, uint16_t value, uint16_t index,
                            unsigned char *data, uint16_t len, unsigned int timeout)
{
    (void)timeout; /* answered at once */
    uint8_t s[8] = { rt, rq, (uint8_t)value, (uint8_t)(value >> 8), (uint8_t)index, (uint8_t)(index >> 8),
                     (uint8_t)len, (uint8_t)(len >> 8) };
    if (!h || !h->used || (len && !data)) return LIBUSB_ERROR_INVALID_PARAM;
    uint8_t none[8] = { 0 };
    pthread_mutex_lock(&rp.lock);
    int r = rp_hp_stale(h) ? LIBUSB_ERROR_NO_DEVICE : rp_answer_control(h->dev, s, data ? data : none);
    pthread_cond_broadcast(&rp.cond);
    pthread_mutex_unlock(&rp.lock);
    return r;
}

static int sync_bulk(libusb_device_handle *h, unsigned char ep, unsigned char *data, int len, int *done)
{
    int tmp = 0;
    pthread_mutex_lock(&rp.lock);
    int r = rp_hp_stale(h) ? LIBUSB_ERROR_NO_DEVICE : rp_answer_bulk(h->dev, ep, data, len, done ? done : &tmp);
    pthread_mutex_unlock(&rp.lock);
    return r;
}

int libusb_bulk_transfer(libusb_device_handle *h, unsigned char ep, unsigned char *data, int len, int *done,
                         unsigned int timeout)
{ (void)timeout; return sync_bulk(h, ep, data, len, done); }

int libusb_interrupt_transfer(libusb_device_handle *h, unsigned char ep, unsigned char *data, int len, int *done,
                              unsigned int timeout)
{ (void)timeout; return sync_bulk(h, ep, data, len, done); }

int libusb_get_string_descriptor_ascii(libusb_device_handle *h, uint8_t index, unsigned char *data, int length)
{
    pthread_mutex_lock(&rp.lock);
    struct libusb_device *d = h->dev;
    int r;
    if (d->gone || rp_hp_stale(h)) r = LIBUSB_ERROR_NO_DEVICE;
    else if (index == 0 || index >= RP_MAX_STRINGS || !d->str[index][0]) r = LIBUSB_ERROR_PIPE; /* stalls */
    else if (length < 1) r = LIBUSB_ERROR_INVALID_PARAM;
    else {
        size_t n = strlen(d->str[index]);
        if (n > (size_t)length - 1) n = (size_t)length - 1;
        memcpy(data, d->str[index], n);
        data[n] = 0;
        r = (int)n;
    }
    pthread_mutex_unlock(&rp.lock);
    return r;
}

/* ---- event-loop locking and polling (one mutex; nothing to poll: handle_events waits itself) ---- */

int libusb_try_lock_events(libusb_context *ctx) { (void)ctx; return 0; }
void libusb_lock_events(libusb_context *ctx) { (void)ctx; }
void libusb_unlock_events(libusb_context *ctx) { (void)ctx; }
int libusb_event_handling_ok(libusb_context *ctx) { (void)ctx; return 1; }
int libusb_event_handler_active(libusb_context *ctx) { (void)ctx; return 0; }
void libusb_lock_event_waiters(libusb_context *ctx) { (void)ctx; }
void libusb_unlock_event_waiters(libusb_context *ctx) { (void)ctx; }
int libusb_wait_for_event(libusb_context *ctx, struct timeval *tv)
{
    struct timeval zero = { 0, 0 }, *t = tv ? tv : &zero;
    return libusb_handle_events_timeout(ctx, t) == 0 ? 0 : 1;
}
/* One pollfd: an eventfd readable while callbacks are pending. Timeouts (the next recorded packet)
 * are not on an fd: poll with libusb_get_next_timeout's value, then call handle_events. */
int libusb_pollfds_handle_timeouts(libusb_context *ctx) { (void)ctx; return 0; }
const struct libusb_pollfd **libusb_get_pollfds(libusb_context *ctx)
{
    (void)ctx;
    static struct libusb_pollfd pfd;
    static const struct libusb_pollfd *one[2] = { &pfd, NULL }, *none[1] = { NULL };
    pthread_mutex_lock(&rp.lock);
    pfd.fd = rp.event_fd;
    pfd.events = POLLIN;
    int ok = rp.loaded && rp.event_fd >= 0;
    pthread_mutex_unlock(&rp.lock);
    return ok ? one : none;
}
void libusb_free_pollfds(const struct libusb_pollfd **pollfds) { (void)pollfds; }
/* The single fd exists from libusb_init to libusb_exit: the notifiers would never fire. */
void libusb_set_pollfd_notifiers(libusb_context *ctx, libusb_pollfd_added_cb a, libusb_pollfd_removed_cb r, void *u)
{ (void)ctx; (void)a; (void)r; (void)u; }

int libusb_hotplug_register_callback(libusb_context *ctx, int events, int flags, int vid, int pid, int cls,
                                     libusb_hotplug_callback_fn cb, void *user, libusb_hotplug_callback_handle *handle)
{
    (void)ctx; (void)events; (void)flags; (void)vid; (void)pid; (void)cls; (void)cb; (void)user;
    if (handle) *handle = 0;
    return LIBUSB_ERROR_NOT_SUPPORTED;
}
void libusb_hotplug_deregister_callback(libusb_context *ctx, libusb_hotplug_callback_handle handle) { (void)ctx; (void)handle; }
void *libusb_hotplug_get_user_data(libusb_context *ctx, libusb_hotplug_callback_handle handle) { (void)ctx; (void)handle; return NULL; }

/* SPDX-License-Identifier: Apache-2.0 */
/* usb.h — the USB seam: everything the Kinect driver needs from a USB stack, nothing more.
 *
 * One backend is linked at build time (ae.c style): drivers/usb/usb_libusb.c for the product (the
 * ONLY file that includes libusb.h; the replay shim replaces libusb underneath it), or a scripted
 * fake in tests (tests/kinect/fake_usb.c). Every function returns 0 (or a byte count where stated)
 * or a negative errno; libusb errors map as NO_DEVICE -> -ENODEV, PIPE/STALL -> -EPIPE,
 * TIMEOUT -> -ETIMEDOUT, BUSY -> -EBUSY, ACCESS -> -EACCES, NOT_FOUND -> -ENOENT, OVERFLOW ->
 * -EOVERFLOW, INTERRUPTED -> -EINTR, NO_MEM -> -ENOMEM, NOT_SUPPORTED -> -EOPNOTSUPP, IO/OTHER ->
 * -EIO; transfer statuses CANCELLED -> -ECONNRESET, ERROR -> -EIO.
 *
 * Isochronous streams are laid out exactly as libfreenect does it (so a replay of its traffic
 * answers ours): n_xfers transfers of n_pkts packets, each packet a fixed slot of slot bytes, packet
 * i at buffer + i*slot. All buffers and transfer objects are made by usb_iso_init() from the
 * caller's arena (once, at init); usb_iso_start() submits them, each completion is split into
 * per-packet callbacks and the transfer is resubmitted from the completion callback. usb_iso_stop()
 * cancels and runs event handling until every transfer has called back (bounded by a timeout).
 * Callbacks run only inside usb_handle_events(), on the calling thread, and never concurrently:
 * event handling is serialised across threads (usb_iso_stop handles events too).
 *
 * The tap (usb_set_tap) sees every control/bulk/iso submit ('S') and completion ('C'/'E') with the
 * fields usbmon would record (usb_event.h), for `avatarbox record`. It is called from whichever
 * thread did the transfer; the iso path passes pointers into the stream buffers (valid during the
 * call only).
 *
 * Limits: USB_MAX_DEVS devices per listing; iso n_pkts <= USB_ISO_MAX_PKTS (usbmon's 128);
 * thread safety is libusb's (control/bulk may run on another thread than event handling). */
#ifndef AVB_USB_H
#define AVB_USB_H
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"
#include "usb/usb_event.h"

#define USB_MAX_DEVS 64
#define USB_ISO_MAX_PKTS 128
#define USB_ISO_MAX_XFERS 32
#define USB_MAX_OPEN 16 /* device handles open at once (a fixed table: usb_open allocates nothing) */

struct usb_ctx;
struct usb_dev;
struct usb_iso;

struct usb_dev_info {
    uint16_t vid, pid, bcd_device;
    uint8_t bus, address;
    uint8_t port;           /* port on the parent hub, 0 = unknown */
    uint8_t i_serial;       /* iSerialNumber string index, 0 = none */
    uint8_t num_interfaces; /* bNumInterfaces of the active configuration, 0 = unknown */
    uint32_t parent_id;     /* (bus << 8 | parent address) + 1, 0 = no parent known */
    int handle;             /* backend's index for usb_open (valid until the next usb_list) */
};

/* The backend and its library's run-time version, e.g. "libusb 1.0.26.11724" (`avatarbox version`).
 * Returns snprintf's count. */
int usb_backend_version(char *buf, size_t len);

/* Context. */
int usb_init(struct usb_ctx **out);
void usb_exit(struct usb_ctx *ctx);
/* Installs (fn != NULL) or removes the tap. */
void usb_set_tap(struct usb_ctx *ctx, usb_tap_fn fn, void *tapctx);
/* Runs completions for up to timeout_ms (0 = poll once without blocking). 0 or -errno. */
int usb_handle_events(struct usb_ctx *ctx, int timeout_ms);

/* Listing: fills up to max entries, returns the number of devices (may exceed max) or -errno. */
int usb_list(struct usb_ctx *ctx, struct usb_dev_info *out, int max);

/* Device handles. */
int usb_open(struct usb_ctx *ctx, const struct usb_dev_info *info, struct usb_dev **out);
void usb_close(struct usb_dev *dev);
const struct usb_dev_info *usb_dev_info(const struct usb_dev *dev);
/* ASCII string descriptor (e.g. the serial number); returns its length or -errno. */
int usb_get_string(struct usb_dev *dev, uint8_t index, char *buf, size_t len);
int usb_claim(struct usb_dev *dev, int iface);
int usb_release(struct usb_dev *dev, int iface);
int usb_set_alt(struct usb_dev *dev, int iface, int alt);
/* Returns 1 when a kernel driver was bound and is now detached, 0 when none was bound. */
int usb_detach_kernel(struct usb_dev *dev, int iface);
int usb_attach_kernel(struct usb_dev *dev, int iface);
int usb_reset(struct usb_dev *dev);
/* Max packet bytes per (micro)frame of an iso endpoint, or -errno. */
int usb_max_iso_packet(struct usb_dev *dev, uint8_t ep);

/* Synchronous transfers. timeout_ms 0 = none. Control returns the bytes transferred; bulk returns
 * 0 and sets *done (also on -ETIMEDOUT, with what arrived). */
int usb_control(struct usb_dev *dev, uint8_t req_type, uint8_t req, uint16_t value, uint16_t index,
                uint8_t *data, uint16_t len, unsigned timeout_ms);
int usb_bulk(struct usb_dev *dev, uint8_t ep, uint8_t *data, int len, int *done, unsigned timeout_ms);

/* Isochronous IN streams. */
typedef void (*usb_iso_packet_fn)(void *ctx, const uint8_t *data, uint32_t len, int status);
/* Once per completed transfer, after its packets: status 0, or -ENODEV (device gone), -ECONNRESET
 * (cancelled), -EIO...; resubmit_err is the resubmission's error (0 = resubmitted or stopping). */
typedef void (*usb_iso_xfer_fn)(void *ctx, int status, int resubmit_err);

struct usb_iso_cfg {
    uint8_t ep;          /* IN endpoint, e.g. 0x82 */
    uint16_t n_xfers;    /* transfers in flight, e.g. 16 */
    uint16_t n_pkts;     /* packets per transfer, e.g. 16 */
    uint32_t slot;       /* bytes per packet slot, e.g. 1920 */
    usb_iso_packet_fn on_packet;
    usb_iso_xfer_fn on_xfer; /* optional */
    void *cb_ctx;
};

/* Bytes usb_iso_init takes from the arena for this configuration. */
size_t usb_iso_arena_bytes(const struct usb_iso_cfg *cfg);
int usb_iso_init(struct usb_dev *dev, const struct usb_iso_cfg *cfg, struct avb_arena *arena,
                 struct usb_iso **out);
int usb_iso_start(struct usb_iso *iso);
/* Cancels every transfer and handles events until all have called back (or timeout_ms passed:
 * -ETIMEDOUT, the stream must then not be restarted). */
int usb_iso_stop(struct usb_iso *iso, int timeout_ms);
/* Moves a stopped stream (nothing in flight, else -EBUSY) onto another handle of its device: the
 * transfers and buffers made by usb_iso_init are kept (a reconnect after the device came back
 * allocates nothing). 0 or -EBUSY. */
int usb_iso_rebind(struct usb_iso *iso, struct usb_dev *dev);
/* Transfers currently submitted (0 after a completed stop). */
int usb_iso_in_flight(const struct usb_iso *iso);
/* Releases backend objects of the stream (arena memory is the caller's). Stops it first. */
void usb_iso_free(struct usb_iso *iso);

/* Reads the descriptors the kernel reads at enumeration (device, configuration header, full
 * configuration, string 0 and the iManufacturer/iProduct/iSerialNumber strings) with standard
 * GET_DESCRIPTOR control reads through usb_control, so that an installed tap records them: a
 * recording made through the tap then carries the enumeration a replay builds its device list from
 * (docs/capture-format.md 3.1). Backend-neutral (usb_enum.c). 0 or -errno. */
int usb_record_descriptors(struct usb_dev *dev);

/* Name of a -errno returned by this API ("ENODEV"...), for messages. */
const char *usb_strerror(int err);
#endif

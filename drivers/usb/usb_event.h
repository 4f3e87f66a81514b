/* SPDX-License-Identifier: Apache-2.0 */
/* usb_event.h — one USB transfer event as usbmon sees it: the shared record of the USB seam's tap
 * (drivers/usb: every control, bulk and isochronous submit/complete can be teed to a tap), the pcap
 * capture writer and reader (drivers/capture) and the replay shim (drivers/replay).
 *
 * Field meanings follow the 64-byte usbmon "mmapped" header (LINKTYPE_USB_LINUX_MMAPPED, 220):
 * see docs/reference/usbmon-pcap.md#the-64-byte-usbmon-header and docs/capture-format.md. */
#ifndef AVB_USB_EVENT_H
#define AVB_USB_EVENT_H
#include <stdint.h>

enum usb_xfer_type { USB_XFER_ISO = 0, USB_XFER_INTERRUPT = 1, USB_XFER_CONTROL = 2, USB_XFER_BULK = 3 };

struct usb_iso_packet {
    int32_t status;  /* 0 or -errno */
    uint32_t offset; /* of this packet's data, relative to the first data byte (usbmon iso_off) */
    uint32_t length; /* 'S': requested, 'C': actual */
};

struct usb_event {
    uint64_t urb_id;       /* pairs an 'S' with its 'C' (usbmon id) */
    char type;             /* 'S' submit, 'C' complete, 'E' submission error */
    uint8_t xfer_type;     /* enum usb_xfer_type */
    uint8_t endpoint;      /* endpoint number, bit 7 set = IN (also for control reads on ep0) */
    uint8_t devnum;        /* device address on the bus */
    uint16_t busnum;
    int32_t status;        /* 'S': -EINPROGRESS; 'C': 0, -EPIPE, -ENOENT, -ESHUTDOWN, -EXDEV, ... */
    uint32_t length;       /* 'S': buffer length; 'C': actual length (iso: sum of packet lengths) */
    int has_setup;         /* control 'S' only */
    uint8_t setup[8];      /* bmRequestType, bRequest, wValue, wIndex, wLength (little-endian) */
    const uint8_t *data;   /* captured bytes (iso: the contiguous buffer the offsets index), or NULL */
    uint32_t data_len;
    uint32_t n_iso;        /* iso packets described below (usbmon ndesc) */
    int32_t iso_error_count;
    int32_t interval;
    int32_t start_frame;
    uint32_t xfer_flags;
    const struct usb_iso_packet *iso;
    int64_t ts_sec;        /* wall clock of the event, as usbmon stamps it */
    int32_t ts_usec;
};

/* Receives every event the seam sees when a tap is installed (recording). Called on the thread that
 * saw the event; must not block for long (the recorder copies into its own buffers). */
typedef void (*usb_tap_fn)(void *ctx, const struct usb_event *ev);
#endif

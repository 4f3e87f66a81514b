/* SPDX-License-Identifier: Apache-2.0 */
/* test_usb_libusb.c — the libusb backend: error/status mapping and a context smoke test (no device
 * is needed; with the replay shim preloaded the listing shows its devices). */
#include <errno.h>

#include "../support/test.h"
#include "core/log.h"
#include "usb/usb.h"

/* Exported by usb_libusb.c for this test (libusb's numeric codes, libusb.h stays out of here). */
int usb_libusb_errno(int code);
int usb_libusb_status_errno(int status);

TEST(error_codes_map_to_errno)
{
    CHECK_EQ_INT(usb_libusb_errno(0), 0);
    CHECK_EQ_INT(usb_libusb_errno(-1), -EIO);        /* LIBUSB_ERROR_IO */
    CHECK_EQ_INT(usb_libusb_errno(-2), -EINVAL);     /* INVALID_PARAM */
    CHECK_EQ_INT(usb_libusb_errno(-3), -EACCES);     /* ACCESS */
    CHECK_EQ_INT(usb_libusb_errno(-4), -ENODEV);     /* NO_DEVICE */
    CHECK_EQ_INT(usb_libusb_errno(-5), -ENOENT);     /* NOT_FOUND */
    CHECK_EQ_INT(usb_libusb_errno(-6), -EBUSY);      /* BUSY */
    CHECK_EQ_INT(usb_libusb_errno(-7), -ETIMEDOUT);  /* TIMEOUT */
    CHECK_EQ_INT(usb_libusb_errno(-8), -EOVERFLOW);  /* OVERFLOW */
    CHECK_EQ_INT(usb_libusb_errno(-9), -EPIPE);      /* PIPE */
    CHECK_EQ_INT(usb_libusb_errno(-10), -EINTR);     /* INTERRUPTED */
    CHECK_EQ_INT(usb_libusb_errno(-11), -ENOMEM);    /* NO_MEM */
    CHECK_EQ_INT(usb_libusb_errno(-12), -EOPNOTSUPP);/* NOT_SUPPORTED */
    CHECK_EQ_INT(usb_libusb_errno(-99), -EIO);       /* OTHER */
    CHECK_EQ_INT(usb_libusb_status_errno(0), 0);           /* COMPLETED */
    CHECK_EQ_INT(usb_libusb_status_errno(1), -EIO);        /* ERROR */
    CHECK_EQ_INT(usb_libusb_status_errno(2), -ETIMEDOUT);  /* TIMED_OUT */
    CHECK_EQ_INT(usb_libusb_status_errno(3), -ECONNRESET); /* CANCELLED */
    CHECK_EQ_INT(usb_libusb_status_errno(4), -EPIPE);      /* STALL */
    CHECK_EQ_INT(usb_libusb_status_errno(5), -ENODEV);     /* NO_DEVICE */
    CHECK_EQ_INT(usb_libusb_status_errno(6), -EOVERFLOW);  /* OVERFLOW */
}

static int taps;
static void tap(void *ctx, const struct usb_event *ev) { (void)ctx; (void)ev; taps++; }

TEST(context_list_and_events)
{
    struct usb_ctx *c;
    int r = usb_init(&c);
    if (r) SKIP("libusb_init failed here (no usbfs)");
    usb_set_tap(c, tap, NULL);
    static struct usb_dev_info d[USB_MAX_DEVS];
    int n = usb_list(c, d, USB_MAX_DEVS);
    CHECK(n >= 0);
    NOTE("%d USB devices listed", n);
    for (int i = 0; i < n && i < USB_MAX_DEVS; i++) CHECK(d[i].handle >= 0 && d[i].bus > 0);
    CHECK_EQ_INT(usb_handle_events(c, 0), 0);
    CHECK_EQ_INT(taps, 0); /* nothing was transferred */
    usb_exit(c);
}

int main(void)
{
    avb_log_set_level(AVB_LOG_ERROR);
    RUN(error_codes_map_to_errno);
    RUN(context_list_and_events);
    return test_summary();
}

# SPDX-License-Identifier: Apache-2.0
# usb: the USB seam (usb.h). The product backend is libusb-1.0 (usb_libusb.c, the only file that
# includes libusb.h); tests link their own backend instead of this module (tests/kinect/fake_usb.c).
MODULES += usb
usb_SRCS := drivers/usb/usb_libusb.c drivers/usb/usb_enum.c
usb_DEPS := core
usb_LDLIBS := $(shell pkg-config --libs libusb-1.0 2>/dev/null || echo -lusb-1.0)

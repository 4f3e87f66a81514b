# SPDX-License-Identifier: Apache-2.0
# kinect: the Kinect v1 driver (kinect.h). Needs a usb.h backend at link time: the product links
# module usb (libusb), tests link tests/kinect/fake_usb.c instead.
MODULES += kinect
kinect_SRCS := $(wildcard drivers/kinect/*.c)
kinect_DEPS := core
kinect_LDLIBS :=

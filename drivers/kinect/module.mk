# SPDX-License-Identifier: Apache-2.0
# kinect: the Kinect v1 driver (kinect.h). Needs a usb.h backend at link time: the product links
# module usb (libusb), tests link tests/kinect/fake_usb.c instead.
MODULES += kinect
kinect_SRCS := $(wildcard drivers/kinect/*.c)
kinect_DEPS := core
kinect_LDLIBS :=
# The decoders' per-pixel loops (the registration scatter above all) run 7 % faster at -O3
# (bench_kinect, preprocess depth per frame: 0.457 -> 0.424 ms); the rest of the driver keeps -O2.
$(B)/obj/drivers/kinect/kin_decode.o: CFLAGS += -O3

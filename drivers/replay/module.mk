# SPDX-License-Identifier: Apache-2.0
# replay: build/libusb-replay.so, a libusb-1.0 that answers from a usbmon capture (docs/replay.md).
# A test tool of the host build (a kiosk build makes it only when asked: make BOARD=... B/libusb-replay.so).
# The libusb API objects go straight into the .so (an archive member nothing references would not
# be pulled in); the pcap reader and the core come from their archives. The version script exports
# libusb_* only. Module replay is the same objects for tests that link the shim directly.
drivers_replay_CFLAGS += $(shell pkg-config --cflags libusb-1.0)
MODULES += replay
replay_SRCS := $(wildcard drivers/replay/*.c)
replay_DEPS := capture core
SHLIBS += libusb-replay
libusb-replay_SRCS := $(replay_SRCS)
libusb-replay_DEPS := capture core
libusb-replay_LDLIBS := -Wl,--version-script=drivers/replay/exports.map -Wl,-z,defs
$(B)/libusb-replay.so: drivers/replay/exports.map

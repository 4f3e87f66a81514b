# SPDX-License-Identifier: Apache-2.0
# Board rpi5: Raspberry Pi 5, arm64 Debian/Raspberry Pi OS, built as the kiosk (the same
# configuration as board/host-kiosk, for aarch64) in build/rpi5. Cross-build on Debian 12:
#   src/tools/ensure-deps.sh aarch64     (as root: dpkg --add-architecture arm64, then
#                                         gcc-aarch64-linux-gnu, libusb-1.0-0-dev:arm64, qemu-user)
#   make BOARD=rpi5          (tests/build/test_kiosk_ldd.sh checks its libraries and symbols;
#                             make test-aarch64 runs the unit tests under qemu-aarch64)
# pkg-config answers for arm64 through PKG_CONFIG_LIBDIR. The canonical face
# table comes from the host build (build/pose/canon68.c, made by a plain `make` on the build machine).
# Data files: board/rpi5/gpio.conf, serial.conf, NOTES.md.
BOARD_NAME := rpi5
KIOSK := 1
B ?= build/rpi5
CC  := aarch64-linux-gnu-gcc
CXX := aarch64-linux-gnu-g++
export PKG_CONFIG_LIBDIR ?= /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig
LDFLAGS += -Wl,--as-needed

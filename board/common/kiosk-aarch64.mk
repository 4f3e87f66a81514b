# SPDX-License-Identifier: Apache-2.0
# The aarch64 kiosk build shared by the Raspberry Pi boards (board/rpi4, board/rpi5): the kiosk
# configuration of board/host-kiosk cross-built in build/$(BOARD_NAME). Cross-build on Debian 12:
#   src/tools/ensure-deps.sh aarch64     (as root: dpkg --add-architecture arm64, then
#                                         gcc-aarch64-linux-gnu, libusb-1.0-0-dev:arm64, qemu-user)
#   make BOARD=rpi4 (or rpi5)   (tests/build/test_kiosk_ldd.sh checks its libraries and symbols;
#                                make test-aarch64 runs the unit tests under qemu-aarch64)
# pkg-config answers for arm64 through PKG_CONFIG_LIBDIR. The canonical face table comes from the
# host build (build/pose/canon68.c, made by a plain `make` on the build machine).
KIOSK := 1
B ?= build/$(BOARD_NAME)
CC  := aarch64-linux-gnu-gcc
CXX := aarch64-linux-gnu-g++
export PKG_CONFIG_LIBDIR ?= /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig
LDFLAGS += -Wl,--as-needed

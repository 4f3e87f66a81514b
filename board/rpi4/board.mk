# Board rpi4: Raspberry Pi 4/5 class, arm64 Debian/Raspberry Pi OS, built as the kiosk (the same
# configuration as board/host-kiosk, for aarch64). Cross-build: make BOARD=rpi4 (gcc-aarch64-linux-gnu,
# libusb-1.0-0-dev:arm64; pkg-config answers for arm64 through PKG_CONFIG_LIBDIR). The canonical face
# table comes from the host build (build/pose/canon68.c, made by a plain `make` on the build machine).
BOARD_NAME := rpi4
KIOSK := 1
B ?= build/rpi4
CC  := aarch64-linux-gnu-gcc
CXX := aarch64-linux-gnu-g++
export PKG_CONFIG_LIBDIR ?= /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig
LDFLAGS += -Wl,--as-needed

# SPDX-License-Identifier: Apache-2.0
# Board host-kiosk: this machine built as the kiosk is (make BOARD=host-kiosk): the kiosk commands
# only (run, record, config, version; src/app/commands.def), no src/host/ code, no OpenCV, in its own
# build directory. Links libc, libm, libpthread and libusb-1.0 (and libgpiod once the GPIO output
# uses it: --as-needed drops a library nothing references). At run time it reads the models and the
# basis from the host build (build/models, build/basis: `make` makes them). Checked by
# tests/build/test_kiosk_ldd.sh.
BOARD_NAME := host-kiosk
KIOSK := 1
B ?= build/host-kiosk
LDFLAGS += -Wl,--as-needed

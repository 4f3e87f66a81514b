# SPDX-License-Identifier: Apache-2.0
# Board rpi4: Raspberry Pi 4, arm64 Debian/Raspberry Pi OS, built as the kiosk for aarch64
# (board/common/kiosk-aarch64.mk). Data files: board/rpi4/gpio.conf, serial.conf, NOTES.md.
BOARD_NAME := rpi4
include board/common/kiosk-aarch64.mk

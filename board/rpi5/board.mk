# SPDX-License-Identifier: Apache-2.0
# Board rpi5: Raspberry Pi 5, arm64 Debian/Raspberry Pi OS, built as the kiosk for aarch64
# (board/common/kiosk-aarch64.mk). Data files: board/rpi5/gpio.conf, serial.conf, NOTES.md.
BOARD_NAME := rpi5
include board/common/kiosk-aarch64.mk

/* SPDX-License-Identifier: Apache-2.0 */
/* board.h — rpi4: Raspberry Pi 4, the kiosk for aarch64. Code refers to these names, never to
 * numbers. The same values are the data files of board/rpi4 (gpio.conf, serial.conf), which the
 * outputs read at run time; tests/runtime/test_board_files.sh checks that both agree. */
#ifndef AVB_BOARD_H
#define AVB_BOARD_H
#define BOARD_NAME            "rpi4"
#define BOARD_DATA_DIR        "board/rpi4"         /* gpio.conf, serial.conf, NOTES.md */
#define BOARD_UART_PATH       "/dev/ttyAMA0"       /* GPIO14/15 as PL011 (dtoverlay=disable-bt; serial.conf) */
#define BOARD_DISPLAY_PATH    "/dev/avatar-display" /* USB-CDC display controller (board/common/52-avatarbox-display.rules) */
#define BOARD_GPIO_CHIP_LABEL "pinctrl-bcm2711"    /* found by label, not number */
/* Output lines by their names on the header chip (header pins 11, 13, 15, 16). */
#define BOARD_GPIO_LINE_FACE      "GPIO17"       /* high while a face is tracked */
#define BOARD_GPIO_LINE_STROBE    "GPIO27"       /* one pulse per processed video frame */
#define BOARD_GPIO_LINE_HEARTBEAT "GPIO22"       /* 1 Hz healthy, 5 Hz on a fault */
#define BOARD_GPIO_LINE_FAULT     "GPIO23"       /* high while unhealthy */
#endif
